#include "bench/campaign/analysis.hpp"

#include <cstdio>
#include <stdexcept>

#include "bench/io/files.hpp"
#include "bench/io/rsm_json.hpp"

namespace calbench::campaign {
namespace cal = calbench::calibration;
using ojson = nlohmann::ordered_json;

namespace {
std::string exact(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

}  // namespace

cal::DataTable design_table(const CampaignFolder& folder, std::vector<int>* run_ids) {
  const Campaign& c = folder.campaign;
  std::string csv;
  for (const auto& f : c.factors) csv += f.symbol + ",";
  csv += c.response_name + "\n";
  int rows = 0;
  for (const auto& r : folder.db.runs("design")) {
    if (r.status != "done" || !r.response) continue;
    for (double x : r.coded) csv += exact(x) + ",";
    csv += exact(*r.response) + "\n";
    if (run_ids) run_ids->push_back(r.run_id);
    ++rows;
  }
  const auto counts = folder.db.counts("design");
  if (rows == 0)
    throw std::invalid_argument(folder.dir.string() + ": no design run is done yet (" + std::to_string(counts.pending) +
                                " pending, " + std::to_string(counts.failed) + " failed); run `calbench campaign run " +
                                folder.dir.string() + "` first");
  return cal::DataTable::parse(csv, (folder.dir / "campaign.sqlite").string() + " (done design runs)");
}

CampaignAnalysis analyze_campaign(const CampaignFolder& folder) {
  const Campaign& c = folder.campaign;
  CampaignAnalysis out;
  const cal::DataTable table = design_table(folder, &out.run_ids);
  cal::AnalysisOptions o;
  o.response = c.response_name;
  for (const auto& f : c.factors) o.factor_columns.push_back(f.symbol);
  o.order = c.model;
  o.reduce = c.reduce;
  o.alpha_out = c.alpha_out;
  o.coded_input = true;  // the database holds the design's exact coded values: nothing to snap
  o.ranges = c.coding();
  out.analysis = cal::analyze(table, o);
  if (!c.target) return out;

  // Design-Expert's default desirability limits are the observed extremes, widened to the target.
  const auto& an = out.analysis;
  cal::ResponseGoal g;
  g.name = an.response;
  g.goal = cal::Goal::target;
  g.target = *c.target;
  g.lower = std::min(an.y.minCoeff(), *c.target);
  g.upper = std::max(an.y.maxCoeff(), *c.target);
  if (!(g.lower < g.upper)) throw std::invalid_argument(folder.dir.string() + ": the response is constant");
  auto& p = out.problem;
  p.factors = an.factors;
  p.set_factorial_box();
  if (!c.bounds.empty()) {
    std::vector<cal::Factor> bounds;
    for (std::size_t i = 0; i < c.factors.size(); ++i)
      bounds.push_back({c.factors[i].symbol, c.bounds[i].first, c.bounds[i].second});
    p.set_actual_bounds(bounds);
  }
  p.responses = {cal::coded_response(an.coded_model)};
  p.goals = {g};
  cal::OptimizerOptions oo;
  oo.starts = c.optimizer_starts;
  oo.seed = c.optimizer_seed;
  out.optimum = cal::optimize_desirability(p, oo);
  out.optimized = true;
  return out;
}

ojson analysis_json(const CampaignFolder& folder, const CampaignAnalysis& ca) {
  ojson j = io::analysis_to_json(ca.analysis, (folder.dir / "campaign.sqlite").string());
  j["folder"] = folder.dir.string();
  j["campaign"] = folder.campaign.name;
  j["run_ids"] = ca.run_ids;
  if (!ca.optimized) return j;
  const auto& p = ca.problem;
  const auto& r = ca.optimum;
  ojson bounds = ojson::object();
  for (std::size_t i = 0; i < p.factors.size(); ++i) {
    const auto ii = static_cast<Eigen::Index>(i);
    bounds[p.factors[i].name] = {{"low", p.factors[i].to_actual(p.lower(ii))},
                                 {"high", p.factors[i].to_actual(p.upper(ii))}};
  }
  const auto sols = io::solutions_to_json(p.factors, r.solutions, 10);
  ojson ranges = ojson::object();
  for (std::size_t i = 0; i < p.factors.size(); ++i) {
    const auto ii = static_cast<Eigen::Index>(i);
    ranges[p.factors[i].name] = {{"low", r.optimal_set.actual_min(ii)}, {"high", r.optimal_set.actual_max(ii)}};
  }
  j["optimization"] = {{"target", p.goals[0].target},
                       {"goal", {{"lower", p.goals[0].lower}, {"upper", p.goals[0].upper}}},
                       {"bounds", bounds},
                       {"starts", r.starts},
                       {"seed", folder.campaign.optimizer_seed},
                       {"solutions", sols},
                       {"surface",
                        {{"is_surface", r.optimal_set.is_surface},
                         {"dimension", r.optimal_set.dimension},
                         {"factor_ranges", ranges}}}};
  const auto& best = r.solutions.front();
  j["optimum"] = {{"factors", io::named_values(p.factors, best.actual)},
                  {"coded", io::named_values(p.factors, best.coded)},
                  {"predicted", best.predicted(0)},
                  {"desirability", best.desirability}};
  return j;
}

StoredAnalysis store_analysis(CampaignFolder& folder) {
  StoredAnalysis out{analyze_campaign(folder), {}};
  out.json = analysis_json(folder, out.analysis);
  folder.db.set_analysis_json(out.json.dump());
  io::write_file_atomically(folder.dir / "analysis.json", out.json.dump(2) + "\n");
  return out;
}

std::vector<RunRow> verification_rows(const Campaign& c, const Eigen::VectorXd& coded) {
  std::vector<RunRow> rows;
  for (int i = 0; i < c.verification_runs; ++i) {
    RunRow r;
    r.kind = "verification";
    r.point = 0;
    r.std_order = 0;
    r.run_order = i + 1;
    r.point_type = "verification";
    r.replicate = i + 1;
    for (std::size_t f = 0; f < c.factors.size(); ++f) {
      const double x = coded(static_cast<Eigen::Index>(f));
      r.coded.push_back(x);
      r.actual.push_back(cal::Factor{c.factors[f].symbol, c.factors[f].low, c.factors[f].high}.to_actual(x));
    }
    r.seed = c.verification_seed + static_cast<std::uint64_t>(i);
    rows.push_back(std::move(r));
  }
  return rows;
}

}  // namespace calbench::campaign
