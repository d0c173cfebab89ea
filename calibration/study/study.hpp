#pragma once
// A designed study from design to optimum, the statistics of a calibration campaign (sections
// 2.5.3-3.2 of Liu et al., cotton stalk DEM calibration, open access) without its files:
//
//  1. design_runs(): the runs of a design, `replicates` whole passes over it in its run order
//     (replicate-major, so a study stopped half-way holds whole passes), seeds seed, seed + 1, ...
//  2. run_study(): those runs through an Evaluator (calibration/evaluate/evaluator.hpp), its
//     parameters the factors in actual units, and the table of the done runs.
//  3. analyze_study(): the response surface fitted to that table (every replicate a row, as
//     Design-Expert takes them), ANOVA and optional backward elimination (rsm/analysis.hpp), then,
//     with a target, the desirability search for it within the bounds (eq. (11); optimize/
//     optimizer.hpp) with Design-Expert's default limits, the observed extremes widened to the
//     target. The best solution is the optimum that verification runs use.
//
// The campaign of bench/campaign/ keeps its runs in a database and calls 1 and 3 on them; a test
// or a user without a simulation calls all three on an analytic evaluator.
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Dense>

#include "calibration/design/design.hpp"
#include "calibration/evaluate/evaluator.hpp"
#include "calibration/optimize/optimizer.hpp"
#include "calibration/rsm/analysis.hpp"
#include "calibration/table/data_table.hpp"

namespace calbench::calibration {

struct DesignRun {
  int point = 0;      ///< the design row's standard-order number
  int run_order = 0;  ///< 1-based position in the list of runs
  PointType point_type = PointType::factorial;
  int replicate = 1;
  std::vector<double> coded, actual;  ///< one per factor
  std::uint64_t seed = 1;
};

/// The runs of `design` (see 1 above); throws std::invalid_argument for replicates < 1.
std::vector<DesignRun> design_runs(const Design& design, int replicates, std::uint64_t seed);

/// The table the fit reads: one coded column per factor (named by `factor_names`) and the
/// response, one row per run, every number written so that it reads back exactly. `source` names
/// it in errors. Throws std::invalid_argument (naming `source`) when there is no row.
DataTable runs_table(const std::vector<std::string>& factor_names, const std::string& response,
                     const std::vector<std::vector<double>>& coded, const std::vector<double>& responses,
                     const std::string& source);

struct StudyRunOptions {
  int replicates = 1;
  std::uint64_t seed = 1;
  std::string quantity;  ///< the evaluator's quantity that is the response
  std::string response;  ///< its column name in the table; empty: `quantity`
  int jobs = 1;
};

struct StudyRuns {
  std::vector<DesignRun> runs;
  std::vector<Evaluation> evaluations;  ///< one per run
  std::vector<std::size_t> done;        ///< the runs in the table, in its row order
  DataTable table;
};

/// 1 and 2 above. The evaluator's parameters are the design's factors in actual units; throws
/// std::invalid_argument if their number differs or no run is done.
StudyRuns run_study(const Design& design, Evaluator& evaluator, const StudyRunOptions& options);

struct StudyModel {
  std::string source;                      ///< names the data in errors (a campaign folder)
  std::string response;                    ///< the table's response column
  std::vector<Factor> factors;             ///< the coding; names are the table's factor columns
  ModelOrder order = ModelOrder::quadratic;
  bool reduce = false;
  double alpha_out = 0.10;
  std::optional<double> target;
  std::vector<std::pair<double, double>> bounds;  ///< actual, one per factor; empty: the factorial box
  int optimizer_starts = 64;
  std::uint64_t optimizer_seed = 1;
};

struct StudyAnalysis {
  Analysis analysis;
  bool optimized = false;  ///< false without a target
  DesirabilityProblem problem;
  OptimizationResult optimum;
};

/// 3 above, on a table of coded factor columns. Throws std::invalid_argument: what analyze()
/// throws (too few runs for the model, ...), or "SOURCE: the response is constant" with a target.
StudyAnalysis analyze_study(const DataTable& table, const StudyModel& model);

}  // namespace calbench::calibration
