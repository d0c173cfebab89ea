#pragma once
// The statistics of a campaign, sections 2.5.3-3.2 of Liu et al. (cotton stalk DEM calibration,
// open access): the response surface fitted to the done design runs (every replicate is a row, as
// Design-Expert takes them), ANOVA and optional backward elimination (calibration/rsm/analysis.hpp),
// the equation in coded and actual units, then the desirability search for the target within the
// bounds (eq. (11); calibration/optimize/optimizer.hpp), whose best solution is the optimum the
// verification runs use. Through the libraries only: nothing here runs a simulation.
#include <vector>

#include "bench/campaign/runner.hpp"
#include "calibration/optimize/optimizer.hpp"
#include "calibration/rsm/analysis.hpp"

namespace calbench::campaign {

struct CampaignAnalysis {
  calibration::Analysis analysis;
  bool optimized = false;  ///< false when the campaign has no target
  calibration::DesirabilityProblem problem;
  calibration::OptimizationResult optimum;
  std::vector<int> run_ids;  ///< the database rows the fit used, in its row order
};

/// Throws std::invalid_argument naming the folder when too few design runs are done for the model.
CampaignAnalysis analyze_campaign(const CampaignFolder& folder);

/// The table the fit reads: coded factor columns and the response, one row per done design run.
calibration::DataTable design_table(const CampaignFolder& folder, std::vector<int>* run_ids = nullptr);

/// Verification rows at `coded` (one per run, seeds from the campaign's verification seed).
std::vector<RunRow> verification_rows(const Campaign& campaign, const Eigen::VectorXd& coded);

}  // namespace calbench::campaign
