#include "bench/campaign/distributed.hpp"

#include <chrono>
#include <cmath>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "bench/campaign/analysis.hpp"

namespace calbench::campaign {

namespace {

double now_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// As `calbench campaign verify`: the optimum's coded settings as stored, the rows added once.
void add_verification_runs(CampaignFolder& folder, const std::string& analysis_json) {
  const Campaign& c = folder.campaign;
  const auto analysis = nlohmann::json::parse(analysis_json);
  if (!analysis.contains("optimum"))
    throw std::invalid_argument(folder.dir.string() + ": the stored analysis has no optimum");
  Eigen::VectorXd coded(static_cast<Eigen::Index>(c.factors.size()));
  for (std::size_t i = 0; i < c.factors.size(); ++i)
    coded(static_cast<Eigen::Index>(i)) = analysis["optimum"]["coded"].at(c.factors[i].symbol).get<double>();
  const auto existing = folder.db.runs("verification");
  if (existing.empty()) {
    folder.db.insert_runs(verification_rows(c, coded));
    return;
  }
  for (std::size_t i = 0; i < c.factors.size(); ++i)
    if (std::abs(existing.front().coded[i] - coded(static_cast<Eigen::Index>(i))) > 1e-9)
      throw std::invalid_argument(folder.dir.string() +
                                  ": the verification runs in the database are at another optimum than the analysis "
                                  "of its design runs; start a new campaign folder to verify the new one");
}

}  // namespace

CalibrationReport calibrate(CampaignFolder& folder, const RunnerOptions& options, const PendingRunner& run) {
  const double start = now_seconds();
  CalibrationReport report;
  // Only the design runs first: verification rows of an earlier invocation wait for the analysis,
  // which decides whether they still belong to this campaign's optimum.
  const bool has_verification_rows = folder.db.counts("verification").total() > 0;
  if (!has_verification_rows) {
    report.design = run(folder, options);
  } else {
    if (options.retry_failed)
      throw std::invalid_argument(folder.dir.string() +
                                  ": its verification runs have started, so --retry-failed would move the optimum "
                                  "they are at; start a new campaign folder instead");
    const auto design = folder.db.counts("design");
    if (design.pending + design.running > 0)
      throw std::invalid_argument(folder.dir.string() + ": it has verification runs while " +
                                  std::to_string(design.pending + design.running) + " design runs are unfinished");
    report.design.counts = folder.db.counts();
  }
  // In this process: the analysis is pure statistics, and the function `campaign analyze` stores with.
  report.analysis_json = store_analysis(folder).json.dump();
  if (folder.campaign.target) {
    add_verification_runs(folder, report.analysis_json);
    RunnerOptions verify = options;
    verify.retry_failed = false;  // a failed verification run is a finding, as in `campaign verify`
    report.verification = run(folder, verify);
  }
  report.wall_seconds = now_seconds() - start;
  return report;
}

}  // namespace calbench::campaign
