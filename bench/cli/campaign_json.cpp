#include "bench/cli/campaign_json.hpp"

#include <cmath>
#include <numeric>
#include <vector>

namespace calbench::cli {

namespace cp = calbench::campaign;
using ojson = nlohmann::ordered_json;

ojson counts_json(const cp::StatusCounts& c) {
  return {{"pending", c.pending}, {"running", c.running}, {"done", c.done}, {"failed", c.failed}, {"total", c.total()}};
}

ojson verification_json(const cp::CampaignFolder& folder, const ojson& analysis) {
  const double target = *folder.campaign.target;
  ojson runs = ojson::array();
  std::vector<double> y;
  int failed = 0;
  for (const auto& r : folder.db.runs("verification")) {
    ojson row{{"run_id", r.run_id}, {"seed", r.seed}, {"status", r.status}};
    if (r.response) {
      y.push_back(*r.response);
      row["response"] = *r.response;
      row["relative_error"] = (*r.response - target) / target;
    } else {
      row["response"] = nullptr;
      row["relative_error"] = nullptr;
      failed += r.status == "failed";
    }
    runs.push_back(row);
  }
  ojson j{{"target", target}};
  j["optimum"] = {{"factors", analysis["optimum"]["factors"]},
                  {"coded", analysis["optimum"]["coded"]},
                  {"predicted", analysis["optimum"]["predicted"]}};
  j["runs"] = runs;
  j["done"] = y.size();
  j["failed"] = failed;
  if (!y.empty()) {
    const double mean = std::accumulate(y.begin(), y.end(), 0.0) / static_cast<double>(y.size());
    double ss = 0, abs_rel = 0;
    for (double v : y) {
      ss += (v - mean) * (v - mean);
      abs_rel += std::abs(v - target) / target;
    }
    j["mean"] = mean;
    j["sd"] = y.size() > 1 ? ojson(std::sqrt(ss / static_cast<double>(y.size() - 1))) : ojson(nullptr);
    j["relative_error_of_mean"] = (mean - target) / target;
    j["mean_absolute_relative_error"] = abs_rel / static_cast<double>(y.size());
  }
  return j;
}

}  // namespace calbench::cli
