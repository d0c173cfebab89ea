#include "bench/reproduce/pipeline.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <numeric>
#include <stdexcept>

#include "bench/campaign/analysis.hpp"
#include "bench/campaign/runner.hpp"
#include "bench/gap/diagnose.hpp"
#include "bench/gap/measurements.hpp"
#include "bench/gap/where.hpp"
#include "bench/io/files.hpp"
#include "bench/lab/lab_test.hpp"
#include "bench/report/report.hpp"
#include "calibration/rsm/polynomial.hpp"

namespace calbench::reproduce {
namespace {

namespace fs = std::filesystem;
namespace cp = calbench::campaign;
using nlohmann::json;

json counts_json(const cp::StatusCounts& c) {
  return {{"pending", c.pending}, {"running", c.running}, {"done", c.done}, {"failed", c.failed}, {"total", c.total()}};
}

json number_or_null(const json& j, const char* key) {
  return j.contains(key) && j[key].is_number() ? j[key] : json(nullptr);
}

cp::CampaignFolder open_or_create(const PipelineOptions& o) {
  const fs::path dir = o.out / "campaign";
  return cp::create_campaign_folder(campaign_file(o), dir);
}

}  // namespace

std::vector<std::string> lab_test_names(const std::optional<std::vector<std::string>>& requested,
                                        const std::string& campaign_test) {
  std::vector<std::string> names;
  if (requested) {
    for (const auto& n : *requested) names.push_back(lab::find_lab_test(n).name);
    return names;
  }
  for (const auto& t : lab::lab_tests())
    if (t.name != campaign_test) names.push_back(t.name);
  return names;
}

std::string campaign_file(const PipelineOptions& o) {
  if (!o.campaign_file.empty()) return o.campaign_file;
  return o.quick ? quick_campaign : default_campaign;
}

json run_lab_stage(const PipelineOptions& o, const std::vector<std::string>& tests) {
  json list = json::array();
  int done = 0, kept = 0, failed = 0;
  for (std::size_t i = 0; i < tests.size(); ++i) {
    const auto& name = tests[i];
    const fs::path dir = o.out / "lab" / name;
    json row{{"name", name}, {"dir", dir.string()}, {"error", ""}};
    json result;
    // A finished result at the same fidelity is kept; another fidelity's is replaced.
    if (fs::exists(dir / "result.json")) {
      try {
        const auto old = json::parse(io::read_file(dir / "result.json"));
        if (old.value("quick", !o.quick) == o.quick) result = old;
      } catch (const json::exception&) {
      }
    }
    if (!result.is_null()) {
      row["status"] = "kept";
      ++kept;
      o.log("lab " + std::to_string(i + 1) + "/" + std::to_string(tests.size()) + ": " + name + " kept (" +
            (dir / "result.json").string() + " exists)");
    } else {
      o.log("lab " + std::to_string(i + 1) + "/" + std::to_string(tests.size()) + ": running " + name +
            (o.quick ? " --quick" : "") + " into " + dir.string());
      lab::LabRunOptions ro;
      ro.out = dir;
      ro.seed = o.seed;
      ro.quick = o.quick;
      ro.threads = o.threads;
      ro.show_progress = o.show_progress;
      try {
        result = lab::run_lab_test(name, ro);
        row["status"] = "done";
        ++done;
      } catch (const std::exception& e) {
        row["status"] = "failed";
        row["error"] = e.what();
        ++failed;
        o.log("lab: " + name + " failed: " + e.what());
      }
    }
    if (!result.is_null()) {
      for (const char* k : {"quantity", "symbol", "unit"}) row[k] = result.value(k, "");
      for (const char* k : {"mean", "sd", "input", "difference", "wall_seconds"}) row[k] = number_or_null(result, k);
      row["n"] = result.value("n", 0);
    }
    list.push_back(row);
  }
  return {{"tests", list}, {"done", done}, {"kept", kept}, {"failed", failed}};
}

json run_campaign_stage(const PipelineOptions& o) {
  json j{{"folder", (o.out / "campaign").string()}, {"file", campaign_file(o)}, {"error", ""}};
  try {
    auto folder = open_or_create(o);
    j["test"] = folder.campaign.test;
    j["quick"] = folder.campaign.quick;
    const auto before = folder.db.counts("design");
    o.log("campaign " + folder.campaign.name + " (" + folder.campaign.test + (folder.campaign.quick ? ", quick" : "") +
          "): " + std::to_string(before.done) + "/" + std::to_string(before.total()) + " design runs done, running the rest in " +
          folder.dir.string());
    cp::CampaignLock lock(folder.dir);
    cp::RunnerOptions ro;
    ro.jobs = o.jobs;
    ro.show_progress = o.show_progress;
    const auto r = cp::run_pending(folder, ro);
    j["launched"] = r.launched;
    j["done"] = r.done;
    j["failed"] = r.failed;
    j["reset_running"] = r.reset_running;
    j["wall_seconds"] = r.wall_seconds;
    j["counts"] = counts_json(folder.db.counts("design"));
    o.log("campaign: " + std::to_string(r.counts.done) + "/" + std::to_string(r.counts.total()) + " runs done, " +
          std::to_string(r.counts.failed) + " failed; this session ran " + std::to_string(r.launched) + " in " +
          std::to_string(static_cast<int>(std::lround(r.wall_seconds))) + " s");
  } catch (const std::exception& e) {
    j["error"] = e.what();
    o.log(std::string("campaign failed: ") + e.what());
  }
  return j;
}

json run_verification_stage(const PipelineOptions& o) {
  json j{{"analysed", false}, {"error", ""}};
  try {
    auto folder = cp::open_campaign_folder(o.out / "campaign");
    const auto& c = folder.campaign;
    cp::CampaignLock lock(folder.dir);
    // Stored as `campaign analyze` stores it, so `campaign verify` and `report` work on the folder directly.
    const auto ca = cp::store_analysis(folder).analysis;
    const auto& an = ca.analysis;
    j["analysed"] = true;
    j["r2"] = an.fit.r2;
    j["r2_adj"] = an.fit.r2_adj;
    j["r2_pred"] = an.fit.r2_pred;
    j["model"] = an.coded_model.equation(an.response, 5);
    if (!ca.optimized) throw std::invalid_argument(folder.dir.string() + ": the campaign has no [target] to verify against");
    const auto& best = ca.optimum.solutions.front();
    json factors, coded;
    for (std::size_t i = 0; i < c.factors.size(); ++i) {
      factors[c.factors[i].symbol] = best.actual(static_cast<Eigen::Index>(i));
      coded[c.factors[i].symbol] = best.coded(static_cast<Eigen::Index>(i));
    }
    j["optimum"] = {{"factors", factors}, {"coded", coded}, {"predicted", best.predicted(0)}, {"desirability", best.desirability}};
    const double target = *c.target;
    j["target"] = target;

    const auto existing = folder.db.runs("verification");
    if (existing.empty()) {
      folder.db.insert_runs(cp::verification_rows(c, best.coded));
    } else {
      // As `campaign verify`: runs from an earlier invocation are reused only at the same optimum.
      for (std::size_t i = 0; i < c.factors.size(); ++i)
        if (std::abs(existing.front().coded[i] - best.coded(static_cast<Eigen::Index>(i))) > 1e-9)
          throw std::invalid_argument(folder.dir.string() + ": the verification runs in the database are at another "
                                      "optimum than the analysis of the runs now done; use a new --out folder");
    }
    o.log("verification: " + std::to_string(c.verification_runs) + " runs at the optimum (predicted " +
          std::to_string(best.predicted(0)) + " for the target " + std::to_string(target) + ")");
    cp::RunnerOptions ro;
    ro.jobs = o.jobs;
    ro.show_progress = o.show_progress;
    const auto r = cp::run_pending(folder, ro);
    j["launched"] = r.launched;

    json runs = json::array();
    std::vector<double> y;
    int failed = 0;
    for (const auto& row : folder.db.runs("verification")) {
      json v{{"run_id", row.run_id}, {"seed", row.seed}, {"status", row.status}};
      v["response"] = row.response ? json(*row.response) : json(nullptr);
      v["relative_error"] = row.response ? json((*row.response - target) / target) : json(nullptr);
      if (row.response) y.push_back(*row.response);
      failed += row.status == "failed";
      runs.push_back(v);
    }
    j["runs"] = runs;
    j["done"] = y.size();
    j["failed"] = failed;
    if (!y.empty()) {
      const double n = static_cast<double>(y.size());
      const double mean = std::accumulate(y.begin(), y.end(), 0.0) / n;
      double ss = 0, abs_rel = 0;
      for (double v : y) {
        ss += (v - mean) * (v - mean);
        abs_rel += std::abs(v - target) / target / n;
      }
      j["mean"] = mean;
      j["sd"] = y.size() > 1 ? json(std::sqrt(ss / (n - 1))) : json(nullptr);
      j["relative_error_of_mean"] = (mean - target) / target;
      j["mean_absolute_relative_error"] = abs_rel;
    }
  } catch (const std::exception& e) {
    j["error"] = e.what();
    o.log(std::string("verification failed: ") + e.what());
  }
  return j;
}

json run_gap_stage(const PipelineOptions& o) {
  const fs::path file = o.out / "campaign" / report::gap_diagnosis_file;
  const fs::path results = o.out / "lab";
  json j{{"file", file.string()}, {"results", results.string()}, {"error", ""}};
  try {
    const auto measured = gap::paper_measurements();
    j["measurements"] = measured.source;
    gap::DiagnoseOptions d;
    d.seed = o.seed;
    d.quick = o.quick;
    d.threads = o.threads;
    d.runs = o.out / "campaign" / "gap" / "runs";
    d.show_progress = o.show_progress;
    d.log = [&](const std::string& line) { o.log("gap: " + line); };
    for (const auto& m : measured.measurements) {
      const fs::path r = results / m.test / "result.json";
      if (!d.baseline.count(m.test) && fs::exists(r)) d.baseline[m.test] = json::parse(io::read_file(r));
    }
    // The campaign's test at its calibrated point: the merged verification runs (bench/gap/diagnose.hpp).
    try {
      const auto b = gap::campaign_baseline(o.out / "campaign");
      d.sets[b.test] = b.sets;
      d.calibrated.insert(b.calibrated.begin(), b.calibrated.end());
      if (!b.config_file.empty()) d.config_files[b.test] = b.config_file;
      if (b.verification) d.baseline[b.test] = *b.verification;
      j["campaign"] = b.summary;
    } catch (const std::invalid_argument& e) {
      j["campaign"] = std::string("not used: ") + e.what();
    }
    // Only the tests simulated here: the stage runs no baseline of its own, only the effects' signatures.
    for (const auto& entry : d.baseline) d.tests.push_back(entry.first);
    const bool where_only = d.tests.empty() || (o.gap_effects && o.gap_effects->empty());
    if (o.gap_effects) d.effects = *o.gap_effects;
    o.log("gap: the paper's measurements (" + measured.source + ") against " + std::to_string(d.baseline.size()) +
          " simulated tests" + (where_only ? " (where only)" : ", with " + (d.effects.empty() ? std::string("every effect of the catalogue") : std::to_string(d.effects.size()) + " candidate effects")));
    json diagnosis;
    gap::WhereReport where;
    if (where_only) {
      where = gap::locate_gap(measured, d.baseline);
      diagnosis = gap::where_json(where);
      if (const auto r = d.baseline.find("repose"); r != d.baseline.end())
        diagnosis["consistency"] = gap::consistency_json(gap::check_parameters(r->second, d.calibrated, measured, where));
    } else {
      const auto result = gap::diagnose(measured, d);
      where = result.where;
      diagnosis = gap::diagnosis_json(result);
    }
    if (!where_only) {
      // The diagnosis compares only the tests given; the measured ones this reproduce did not simulate
      // are said to be missing, as the where part alone says it.
      for (const auto& m : measured.measurements)
        if (std::find(d.tests.begin(), d.tests.end(), m.test) == d.tests.end()) {
          const std::string line = m.test + "." + m.observable + ": not simulated by this reproduce (no " +
                                   (results / m.test / "result.json").string() + ", and not the campaign's test)";
          diagnosis["missing"].push_back(line);
          where.missing.push_back(line);
        }
    }
    diagnosis["measurements"] = measured.source;
    diagnosis["results"] = results.string();
    diagnosis["campaign"] = j["campaign"];
    fs::create_directories(file.parent_path());
    io::write_file_atomically(file, diagnosis.dump(2) + "\n");

    json tests = json::array(), implausible = json::array();
    int compared = 0;
    bool determined = false;
    for (const auto& t : where.tests) {
      tests.push_back({{"test", t.test},
                       {"implausibility", t.implausibility ? json(*t.implausibility) : json(nullptr)},
                       {"implausible", t.implausible()},
                       {"worst", t.worst}});
      if (t.implausible()) implausible.push_back(t.test);
      compared += static_cast<int>(t.residuals.size());
      determined = determined || t.implausibility.has_value();
    }
    j["tests"] = tests;
    j["implausible"] = implausible;
    j["compared"] = compared;
    j["missing"] = where.missing.size();
    json ranking = json::array();
    for (const auto& r : diagnosis.value("ranking", json::array()))
      if (ranking.size() < 3)
        ranking.push_back({{"effect", r.value("effect", "")}, {"score", r.value("score", 0.0)}, {"significant", r.value("significant", false)}});
    j["ranking"] = where_only ? json(nullptr) : ranking;
    j["verdict"] = diagnosis.contains("verdict") ? diagnosis["verdict"].get<std::string>()
                   : !implausible.empty()        ? "significant gap in " + implausible.dump()
                   : determined                  ? std::string("no significant gap")
                                                 : std::string("undetermined (no measured sd has a simulated twin)");
    o.log("gap: " + std::to_string(compared) + " observables compared; " + j["verdict"].get<std::string>() + "; wrote " +
          file.string());
  } catch (const std::exception& e) {
    j["error"] = e.what();
    o.log(std::string("gap failed: ") + e.what());
  }
  return j;
}

json run_report_stage(const PipelineOptions& o, const std::vector<fs::path>& lab_dirs) {
  json j{{"html", (o.out / "report.html").string()}, {"pdf", nullptr}, {"pdf_skipped", ""}, {"error", ""}};
  try {
    report::ReportInputs in;
    in.campaign_dir = o.out / "campaign";
    in.lab_dirs = lab_dirs;
    in.html = o.out / "report.html";
    if (o.pdf) in.pdf = o.out / "report.pdf";
    in.paper_data = o.paper_data;
    in.title = std::string("calbench reproduce") + (o.quick ? " --quick" : "") + ": chopped cotton stalk";
    o.log("report: writing " + in.html.string() + (o.pdf ? " and report.pdf" : ""));
    const auto r = report::write_report(in);
    j["pdf"] = r.pdf ? json(r.pdf->string()) : json(nullptr);
    j["pdf_skipped"] = r.pdf_skipped;
    j["images"] = r.images;
    j["bytes"] = r.bytes;
    j["sections"] = r.sections;
    j["notes"] = r.notes;
    if (!r.pdf && o.pdf) o.log("report: PDF skipped: " + r.pdf_skipped);
  } catch (const std::exception& e) {
    j["error"] = e.what();
    o.log(std::string("report failed: ") + e.what());
  }
  return j;
}

}  // namespace calbench::reproduce
