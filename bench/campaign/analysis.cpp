#include "bench/campaign/analysis.hpp"

#include <stdexcept>

#include "bench/io/files.hpp"
#include "bench/io/rsm_json.hpp"

namespace calbench::campaign {
namespace cal = calbench::calibration;
using ojson = nlohmann::ordered_json;

cal::DataTable design_table(const CampaignFolder& folder, std::vector<int>* run_ids) {
  const Campaign& c = folder.campaign;
  std::vector<std::string> symbols;
  for (const auto& f : c.factors) symbols.push_back(f.symbol);
  std::vector<std::vector<double>> coded;
  std::vector<double> responses;
  for (const auto& r : folder.db.runs("design")) {
    if (r.status != "done" || !r.response) continue;
    coded.push_back(r.coded);
    responses.push_back(*r.response);
    if (run_ids) run_ids->push_back(r.run_id);
  }
  const auto counts = folder.db.counts("design");
  if (coded.empty())
    throw std::invalid_argument(folder.dir.string() + ": no design run is done yet (" + std::to_string(counts.pending) +
                                " pending, " + std::to_string(counts.failed) + " failed); run `calbench campaign run " +
                                folder.dir.string() + "` first");
  return cal::runs_table(symbols, c.response_name, coded, responses,
                         (folder.dir / "campaign.sqlite").string() + " (done design runs)");
}

cal::StudyModel study_model(const CampaignFolder& folder) {
  const Campaign& c = folder.campaign;
  cal::StudyModel m;
  m.source = folder.dir.string();
  m.response = c.response_name;
  m.factors = c.coding();
  m.order = c.model;
  m.reduce = c.reduce;
  m.alpha_out = c.alpha_out;
  m.target = c.target;
  m.bounds = c.bounds;
  m.optimizer_starts = c.optimizer_starts;
  m.optimizer_seed = c.optimizer_seed;
  return m;
}

CampaignAnalysis analyze_campaign(const CampaignFolder& folder) {
  CampaignAnalysis out;
  const cal::DataTable table = design_table(folder, &out.run_ids);
  auto study = cal::analyze_study(table, study_model(folder));
  out.analysis = std::move(study.analysis);
  out.optimized = study.optimized;
  out.problem = std::move(study.problem);
  out.optimum = std::move(study.optimum);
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
