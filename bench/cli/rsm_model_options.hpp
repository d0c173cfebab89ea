#pragma once
// The model options that `rsm analyze` and `rsm optimize` share: which columns, how they are coded,
// which model. Declared once so the two commands cannot drift apart.
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "calibration/rsm/analysis.hpp"

namespace calbench::cli {

struct ModelArgs {
  std::string file;
  std::string response;
  std::string factors;
  bool coded = false;
  std::string actual_ranges;
  std::string ranges;
  std::optional<double> alpha_snap;
  std::string model = "quadratic";
  std::string terms;
  bool reduce = false;
  double alpha_out = 0.10;
  bool no_hierarchy = false;
};

/// Adds FILE, --response, --factors, --coded, --actual-ranges, --ranges, --alpha-snap, --model,
/// --terms, --reduce, --alpha-out and --no-hierarchy to `cmd`, bound to `args`.
void add_model_options(CLI::App& cmd, ModelArgs& args);

/// The analysis options these arguments ask for; `table` is the file they apply to (its `# factor`
/// or `# coding` lines are checked against --coded). Throws InputError for contradictions.
calibration::AnalysisOptions analysis_options(const ModelArgs& args, const calibration::DataTable& table);

}  // namespace calbench::cli
