#pragma once
// The statistics of a campaign, sections 2.5.3-3.2 of Liu et al. (cotton stalk DEM calibration,
// open access): the response surface fitted to the done design runs (every replicate is a row, as
// Design-Expert takes them), ANOVA and optional backward elimination (calibration/rsm/analysis.hpp),
// the equation in coded and actual units, then the desirability search for the target within the
// bounds (eq. (11); calibration/optimize/optimizer.hpp), whose best solution is the optimum the
// verification runs use. The statistics are calibration/study/study.hpp's (analyze_study); this
// file reads the done runs from the database and writes the JSON. Nothing here runs a simulation.
//
// The analysis JSON (a public interface: what `calbench campaign analyze --json` prints, what the
// database keeps in campaign.analysis_json and DIR/analysis.json holds; `campaign verify`,
// `calibrate` and `reproduce` read its optimum from the database): everything of `rsm analyze
// --json` (bench/io/rsm_json.hpp), plus folder, campaign, run_ids (the rows fitted), and with a
// target: optimization {target, goal {lower, upper}, bounds {SYMBOL: {low, high}}, starts, seed,
// solutions [{rank, factors, coded, predicted, desirability, starts}] (the best 10), surface
// {is_surface, dimension, factor_ranges}} and optimum {factors, coded, predicted, desirability}
// (solution 1). One function builds it and one stores it, so every command that analyses a
// campaign leaves the same bytes.
#include <vector>

#include <nlohmann/json.hpp>

#include "bench/campaign/runner.hpp"
#include "calibration/optimize/optimizer.hpp"
#include "calibration/rsm/analysis.hpp"
#include "calibration/study/study.hpp"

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

/// The analysis JSON of `analysis` (described above), keys in a fixed order.
nlohmann::ordered_json analysis_json(const CampaignFolder& folder, const CampaignAnalysis& analysis);

struct StoredAnalysis {
  CampaignAnalysis analysis;
  nlohmann::ordered_json json;
};

/// analyze_campaign, then the JSON written to the database (json.dump()) and to DIR/analysis.json
/// (json.dump(2) and a newline, atomically). The caller holds the folder's lock if others may run it.
StoredAnalysis store_analysis(CampaignFolder& folder);

/// The table the fit reads: coded factor columns and the response, one row per done design run.
calibration::DataTable design_table(const CampaignFolder& folder, std::vector<int>* run_ids = nullptr);

/// What analyze_study needs of the campaign: its coding, model, target, bounds and optimiser.
calibration::StudyModel study_model(const CampaignFolder& folder);

/// Verification rows at `coded` (one per run, seeds from the campaign's verification seed).
std::vector<RunRow> verification_rows(const Campaign& campaign, const Eigen::VectorXd& coded);

}  // namespace calbench::campaign
