#pragma once
// JSON of a campaign's verification runs, shared by `campaign verify` and `calibrate` (their --json
// keys are a public interface): target, optimum {factors, coded, predicted}, runs [{run_id, seed,
// status, response, relative_error}], done, failed, and when any run is done mean, sd (null for one
// run), relative_error_of_mean, mean_absolute_relative_error; relative errors are (Y - target) / target.
#include <nlohmann/json.hpp>

#include "bench/campaign/runner.hpp"

namespace calbench::cli {

/// A campaign's run counts as both `campaign` and `calibrate` print them: pending, running, done,
/// failed, total.
nlohmann::ordered_json counts_json(const campaign::StatusCounts& c);

/// From the database's verification rows and the stored analysis JSON (its "optimum"); the campaign
/// must have a target.
nlohmann::ordered_json verification_json(const campaign::CampaignFolder& folder, const nlohmann::ordered_json& analysis);

}  // namespace calbench::cli
