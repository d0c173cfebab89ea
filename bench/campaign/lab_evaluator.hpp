#pragma once
// The virtual lab tests as a calibration::Evaluator (calibration/evaluate/evaluator.hpp): a point is
// one CHILD PROCESS of this program,
//
//   calbench run TEST --json --out ARTEFACTS --seed S --threads T [--quick] [--config FILE]
//                --set SET ... --set KEY_1=VALUE_1 ... --set KEY_k=VALUE_k
//
// (fork/exec of /proc/self/exe, or of `program`), with the point's values at the parameters'
// config keys, its seed and its artefact folder (required; emptied first: it may hold a
// half-written run). The child's stdout and stderr go to ARTEFACTS/stdout.json and stderr.log, and
// it gets SIGKILL when its parent dies, so it outlives a killed runner by no more than an instant;
// a crash of one run touches nothing else. The evaluation is read from ARTEFACTS/result.json:
// record = its text, one quantity per response (the number at a dotted key such as "mean" or
// "details.geometric.mean"; where that object also has "sd", "n" and "samples", as the lab tests'
// summaries do, those too; otherwise n = 1 and the one sample is the number). How it ends:
//   exit 0 and every response a number         done
//   exit 0 but a response missing              failed: "result.json has no number at 'KEY'"
//   exit status 2 (its input was rejected)     rejected: "exit status 2: <stderr tail>"
//   any other exit or a signal                 failed: "exit status N: ..." / "killed by signal N: ..."
// (Lab tests also exit with 2 for a measurement they cannot make; bench/campaign/runner.hpp says
// when a campaign takes it for a rejected input.)
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "calibration/evaluate/evaluator.hpp"

namespace calbench::campaign {

struct LabResponse {
  std::string name;  ///< the quantity's name in the evaluation
  std::string key;   ///< the dotted key of result.json
};

struct LabTestSettings {
  std::filesystem::path program;  ///< the calbench executable; empty: this process's own
  std::string test;
  std::string config_file;        ///< layered over the test's default; empty for none
  std::vector<std::string> sets;  ///< "key=value", before the parameters'
  bool quick = false;
  int threads = 1;
  std::vector<std::string> keys;  ///< the config key of each parameter, in the points' order
  std::vector<LabResponse> responses;
};

/// The settings as JSON and back (the MPI master sends them to its workers).
nlohmann::json settings_json(const LabTestSettings& settings);
LabTestSettings settings_from_json(const nlohmann::json& j);

class LabTestEvaluator : public calibration::Evaluator {
 public:
  explicit LabTestEvaluator(LabTestSettings settings);
  std::vector<std::string> parameters() const override { return settings_.keys; }
  std::vector<std::string> quantities() const override;
  /// Throws std::invalid_argument for a point without an artefact folder or of the wrong size,
  /// std::runtime_error if the child cannot be started.
  calibration::Evaluation evaluate(const calibration::Point& point) override;
  /// Up to `jobs` children at once (at least 1).
  void evaluate_batch(const std::vector<calibration::Point>& points, int jobs,
                      const calibration::BatchHooks& hooks) override;
  /// The child's arguments after the program path (see the header comment).
  std::vector<std::string> arguments(const calibration::Point& point) const;
  const LabTestSettings& settings() const { return settings_; }

 private:
  LabTestSettings settings_;
  std::filesystem::path program_;
  pid_t start(const calibration::Point& point) const;
  calibration::Evaluation finish(int wait_status, const calibration::Point& point, double wall_seconds) const;
};

/// The value at a dotted key of a result JSON ("mean", "details.geometric.mean"), if it is a number.
std::optional<double> response_value(const std::string& result_json, const std::string& dotted_key);

}  // namespace calbench::campaign
