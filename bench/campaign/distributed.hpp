#pragma once
// A whole calibration campaign in one go, as `calbench calibrate` runs it: the design runs, the fit
// and optimum to the target, the verification runs at the optimum (sections 2.5-3.2 of Liu et al.,
// cotton stalk DEM calibration, open access; the steps of `calbench campaign run`, `analyze` and
// `verify`). Who runs the pending runs is a parameter, so one sequence serves the serial runner
// (run_pending: child processes on this machine) and the MPI master (bench/campaign/mpi/: child
// processes on the worker ranks), and both leave the same database.
//
// Resumable at any step: a folder whose design runs are done is analysed again (the same done runs
// give the same fit and optimum), verification runs already in the database are resumed if they are
// at that optimum, and an optimum moved by an earlier `campaign analyze` on other runs is an error,
// as in `campaign verify`.
#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include "bench/campaign/runner.hpp"

namespace calbench::campaign {

/// Runs every pending run of the folder and reports, like run_pending.
using PendingRunner = std::function<RunnerReport(CampaignFolder&, const RunnerOptions&)>;

struct CalibrationReport {
  RunnerReport design;
  /// The stored analysis (campaign.analysis_json, the JSON of `campaign analyze --json`).
  std::string analysis_json;
  /// Set when the campaign has a [target]: the verification runs' session.
  std::optional<RunnerReport> verification;
  double wall_seconds = 0;
};

/// The design runs, then the analysis, then (with a target) the verification runs, each batch of
/// runs through `run`. The analysis is store_analysis (bench/campaign/analysis.hpp), the function
/// `calbench campaign analyze` stores with, so the fit, optimum and stored JSON are the command's.
/// Throws std::invalid_argument naming the folder when the analysis rejects the done runs (too few
/// for the model, a constant response), or when the verification runs in the database belong to
/// another optimum.
CalibrationReport calibrate(CampaignFolder& folder, const RunnerOptions& options, const PendingRunner& run);

}  // namespace calbench::campaign
