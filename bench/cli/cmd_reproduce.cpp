// `calbench reproduce`: the paper end to end on the embedded default data (Liu et al., cotton
// stalk DEM calibration, open access). Stages, each printed as it starts:
//   statistics    the paper's Table 3 through calbench's RSM engine, every printed number compared
//   lab           every registered single-particle lab test but repose, into OUT/lab/NAME
//   campaign      the repose CCD campaign into OUT/campaign (resumable)
//   verification  analysis, optimum (eq. (11)) and the verification runs at it
//   gap           the sim-to-real gap diagnosis of the paper's measurements against the lab results
//                 and the calibrated campaign (OUT/campaign/gap/diagnosis.json, read by the report)
//   report        OUT/report.html and OUT/report.pdf
// (bench/reproduce/pipeline.hpp). A second run with the same --out continues where the first
// stopped. Stages calbench does not have are listed as such, never faked.
//
// --json keys (a public interface): version, data, seed, quick, comparisons [{where, item, printed,
// computed, agrees}], agreeing, compared, eliminated, paper_optimum_prediction_deg, optimization
// {solutions, surface}, not_yet_built, reality, stages (the stages run), and one key per simulation
// stage, null when it was not run: lab, campaign, verification, gap, report (keys in pipeline.hpp),
// wall_seconds.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "bench/campaign/campaign.hpp"
#include "bench/cli/command.hpp"
#include "bench/lab/lab_test.hpp"
#include "bench/paper/paper_data.hpp"
#include "bench/reproduce/paper_statistics.hpp"
#include "bench/report/report.hpp"
#include "bench/reproduce/pipeline.hpp"
#include "bench/version.hpp"
#include "data/embedded.hpp"

namespace calbench::cli {
namespace {

namespace fs = std::filesystem;

const char* const stage_names[] = {"statistics", "lab", "campaign", "verification", "gap", "report"};

struct Options {
  std::string out = "calbench-reproduce";
  std::string data;
  bool quick = false;
  bool json = false;
  std::uint64_t seed = 1;
  std::vector<std::string> stages;  ///< empty: all
  std::string campaign;
  std::vector<std::string> lab_tests;
  bool lab_tests_given = false;
  std::vector<std::string> gap_effects;
  bool gap_effects_given = false;
  int jobs = 0;
  int threads = 1;
  bool no_pdf = false;
  bool no_progress = false;
};

// What the paper does that calbench cannot do yet: only what the registry lacks.
std::vector<std::string> missing_stages() {
  std::vector<std::string> missing;
  bool compression = false;
  for (const auto& t : lab::lab_tests()) compression = compression || t.name == "compression";
  if (!compression)
    missing.push_back("the compression test (2.3.2) as a lab test: the procedure and the bond calibration exist "
                      "(bench/lab/compression.hpp) but `calbench run compression` is not registered, so reproduce "
                      "cannot run it");
  return missing;
}

std::string fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

std::string summary_text(const paper::PaperData& paper, const reproduce::PaperStatistics& s) {
  std::ostringstream os;
  os << "calbench " << version << " reproduce: chopped cotton stalk (embedded paper data)\n\n"
     << "Stage 1. The paper's Table 3 (EDEM repose angles) through calbench's response-surface engine\n"
     << "         (full quadratic, axial points at the rotatable alpha " << fixed(paper.alpha_exact, 5)
     << " that the paper prints as 1.68)\n\n";
  char line[256];
  std::snprintf(line, sizeof line, "  %-12s %-44s %12s %14s  %s\n", "where", "quantity", "paper", "calbench", "agrees");
  os << line;
  for (const auto& c : s.comparisons) {
    std::snprintf(line, sizeof line, "  %-12s %-44s %12s %14.6g  %s\n", c.table.c_str(), c.item.c_str(),
                  c.printed.c_str(), c.computed, c.agrees ? "yes" : "NO");
    os << line;
  }
  os << "\n  " << s.agreeing() << " of " << s.comparisons.size()
     << " printed numbers reproduced to the paper's digits.\n";
  for (const auto& c : s.comparisons)
    if (!c.agrees)
      os << "  Differs: " << c.table << ", " << c.item << ": the paper prints " << c.printed << ", calbench finds "
         << fixed(c.computed, 4) << ".\n";

  os << "\n  Model in coded units:  " << s.analysis.coded_model.equation("Y", 5) << '\n'
     << "  Model in actual units: " << s.analysis.actual_model.equation("Y", 5) << '\n';
  os << "  Backward elimination (p > 0.10 leaves, hierarchy kept) removes:";
  if (s.reduced.eliminated.empty()) os << " nothing";
  for (const auto& t : s.reduced.eliminated) os << ' ' << t;
  os << "\n  Reduced model, actual units: " << s.reduced.actual_model.equation("Y", 5) << '\n'
     << "  (the paper's eq. (10) keeps X2X3 although its text says insignificant terms were removed)\n";

  const auto& o = s.optimization;
  os << "\nStage 2. Eq. (11): Y = " << fixed(paper.target_deg, 2) << " deg within";
  for (const auto& b : paper.bounds) os << ' ' << fixed(b.low, 2) << " <= " << b.name << " <= " << fixed(b.high, 2);
  os << "\n  " << o.solutions.size() << " distinct solutions; the best five:\n";
  for (std::size_t i = 0; i < o.solutions.size() && i < 5; ++i) {
    const auto& sol = o.solutions[i];
    std::snprintf(line, sizeof line, "    X1 = %.4f  X2 = %.4f  X3 = %.4f   Y = %.4f   D = %.4f\n", sol.actual(0),
                  sol.actual(1), sol.actual(2), sol.predicted(0), sol.desirability);
    os << line;
  }
  if (o.optimal_set.is_surface) {
    os << "  The solutions form a " << o.optimal_set.dimension
       << "-D surface, not a point: any one optimum is an arbitrary point of it. Over D >= "
       << fixed(o.optimal_set.threshold, 3) << " it spans\n";
    for (std::size_t f = 0; f < s.analysis.factors.size(); ++f)
      os << "    " << s.analysis.factors[f].name << " from " << fixed(o.optimal_set.actual_min(f), 4) << " to "
         << fixed(o.optimal_set.actual_max(f), 4) << '\n';
  }
  os << "  The paper's optimum (" << fixed(paper.optimum[0], 2) << ", " << fixed(paper.optimum[1], 2) << ", "
     << fixed(paper.optimum[2], 2) << ") predicts " << fixed(s.paper_optimum_prediction, 2)
     << " deg on calbench's fit of Table 3.\n";

  return os.str();
}

std::string stage_value(const nlohmann::json& j, const char* key, int significant) {
  if (!j.contains(key) || !j[key].is_number()) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", significant, j[key].get<double>());
  return buf;
}

std::string stages_text(const paper::PaperData& paper, const nlohmann::json& j) {
  std::ostringstream os;
  char line[320];
  if (!j["lab"].is_null()) {
    os << "\nStage 3. Single-particle lab tests (section 2.3), each beside the input it was given\n";
    std::snprintf(line, sizeof line, "  %-12s %-8s %-34s %12s %10s %4s %10s %12s  %s\n", "test", "status", "quantity",
                  "mean", "sd", "n", "input", "difference", "folder");
    os << line;
    for (const auto& t : j["lab"]["tests"]) {
      std::snprintf(line, sizeof line, "  %-12s %-8s %-34s %12s %10s %4d %10s %12s  %s\n",
                    t["name"].get<std::string>().c_str(), t["status"].get<std::string>().c_str(),
                    (t.value("quantity", std::string()) + " " + t.value("symbol", std::string())).substr(0, 34).c_str(),
                    stage_value(t, "mean", 4).c_str(), stage_value(t, "sd", 4).c_str(), t.value("n", 0),
                    stage_value(t, "input", 4).c_str(), stage_value(t, "difference", 4).c_str(),
                    t["dir"].get<std::string>().c_str());
      os << line;
      if (!t["error"].get<std::string>().empty()) os << "    error: " << t["error"].get<std::string>() << '\n';
    }
  }
  if (!j["campaign"].is_null()) {
    const auto& c = j["campaign"];
    os << "\nStage 4. The repose CCD campaign (section 2.5, Table 3) in " << c["folder"].get<std::string>() << '\n';
    if (!c["error"].get<std::string>().empty())
      os << "  error: " << c["error"].get<std::string>() << '\n';
    else
      os << "  " << c["counts"]["done"].get<int>() << "/" << c["counts"]["total"].get<int>() << " design runs done, "
         << c["counts"]["failed"].get<int>() << " failed; this session ran " << c["launched"].get<int>() << " in "
         << fixed(c["wall_seconds"].get<double>(), 0) << " s" << (c["quick"].get<bool>() ? " (quick fidelity)" : "")
         << '\n';
  }
  if (!j["verification"].is_null()) {
    const auto& v = j["verification"];
    os << "\nStage 5. Analysis, optimum to " << fixed(paper.target_deg, 2) << " deg (eq. (11)) and verification (section 3.2)\n";
    if (v["analysed"].get<bool>())
      os << "  " << v["model"].get<std::string>() << "\n  R^2 " << stage_value(v, "r2", 4) << ", adjusted "
         << stage_value(v, "r2_adj", 4) << ", predicted " << stage_value(v, "r2_pred", 4) << " (the paper: "
         << fixed(paper.table4_fit.r2, 4) << ", " << fixed(paper.table4_fit.r2_adj, 4) << ", "
         << fixed(paper.table4_fit.r2_pred, 4) << ")\n";
    if (v.contains("optimum")) {
      os << "  optimum:";
      for (auto it = v["optimum"]["factors"].begin(); it != v["optimum"]["factors"].end(); ++it)
        os << ' ' << it.key() << " = " << fixed(it.value().get<double>(), 4);
      os << ", predicted " << fixed(v["optimum"]["predicted"].get<double>(), 2) << " deg (the paper: "
         << fixed(paper.optimum[0], 2) << ", " << fixed(paper.optimum[1], 2) << ", " << fixed(paper.optimum[2], 2) << ")\n";
    }
    if (v.contains("runs")) {
      os << "  verification runs:";
      for (const auto& r : v["runs"])
        os << ' ' << (r["response"].is_null() ? r["status"].get<std::string>() : fixed(r["response"].get<double>(), 2));
      os << '\n';
    }
    if (v.contains("mean"))
      os << "  mean " << fixed(v["mean"].get<double>(), 2) << " deg, relative error of the mean "
         << fixed(100 * v["relative_error_of_mean"].get<double>(), 2) << " % (EDEM: " << fixed(paper.verification_mean_deg, 2)
         << " deg, " << fixed(100 * (paper.verification_mean_deg - paper.target_deg) / paper.target_deg, 2) << " %)\n";
    if (!v["error"].get<std::string>().empty()) os << "  error: " << v["error"].get<std::string>() << '\n';
  }
  if (!j["gap"].is_null()) {
    const auto& g = j["gap"];
    os << "\nStage 6. Sim-to-real gap: the paper's measurements against these simulations (beyond the paper)\n";
    if (!g["error"].get<std::string>().empty()) {
      os << "  error: " << g["error"].get<std::string>() << '\n';
    } else {
      for (const auto& t : g["tests"])
        os << "  " << t["test"].get<std::string>() << ": implausibility "
           << (t["implausibility"].is_null() ? std::string("undetermined") : fixed(t["implausibility"].get<double>(), 2))
           << (t["implausible"].get<bool>() ? " IMPLAUSIBLE (worst: " + t["worst"].get<std::string>() + ")" : std::string())
           << '\n';
      if (g["ranking"].is_array())
        for (const auto& r : g["ranking"])
          os << "  effect " << r["effect"].get<std::string>() << ": score " << fixed(r["score"].get<double>(), 1)
             << (r["significant"].get<bool>() ? " (significant)" : "") << '\n';
      os << "  verdict: " << g["verdict"].get<std::string>() << "; " << g["missing"].get<int>()
         << " measured observables not compared; " << g["file"].get<std::string>() << '\n';
    }
  }
  if (!j["report"].is_null()) {
    const auto& r = j["report"];
    os << "\nStage 7. The report\n";
    if (!r["error"].get<std::string>().empty()) {
      os << "  error: " << r["error"].get<std::string>() << '\n';
    } else {
      os << "  " << r["html"].get<std::string>() << " (" << r["images"].get<int>() << " images)\n";
      if (!r["pdf"].is_null())
        os << "  " << r["pdf"].get<std::string>() << '\n';
      else if (!r["pdf_skipped"].get<std::string>().empty())
        os << "  PDF skipped: " << r["pdf_skipped"].get<std::string>() << '\n';
    }
  }
  const auto& missing = j["not_yet_built"];
  if (!missing.empty()) {
    os << "\nNot in calbench yet (nothing below is simulated or faked):\n";
    for (const auto& m : missing) os << "  - " << m.get<std::string>() << '\n';
  }
  os << "\nReality, for comparison: the physical repose angle is " << fixed(paper.repose_angle.mean, 2) << " +- "
     << fixed(paper.repose_angle.sd, 2) << " deg (n = " << paper.repose_angle.n
     << "); EDEM's five verification runs at the optimum average " << fixed(paper.verification_mean_deg, 2)
     << " deg.\n";
  return os.str();
}

nlohmann::json to_json(const paper::PaperData& paper, const reproduce::PaperStatistics& s, const Options& opt) {
  nlohmann::json j;
  j["version"] = version;
  j["data"] = opt.data.empty() ? "embedded" : opt.data;
  j["seed"] = opt.seed;
  j["quick"] = opt.quick;
  auto& comparisons = j["comparisons"] = nlohmann::json::array();  for (const auto& c : s.comparisons)
    comparisons.push_back({{"where", c.table}, {"item", c.item}, {"printed", c.printed}, {"computed", c.computed},
                           {"agrees", c.agrees}});
  j["agreeing"] = s.agreeing();
  j["compared"] = s.comparisons.size();
  j["eliminated"] = s.reduced.eliminated;
  j["paper_optimum_prediction_deg"] = s.paper_optimum_prediction;
  auto& sols = j["optimization"]["solutions"] = nlohmann::json::array();
  for (const auto& sol : s.optimization.solutions) {
    nlohmann::json f;
    for (std::size_t k = 0; k < s.analysis.factors.size(); ++k) f[s.analysis.factors[k].name] = sol.actual(k);
    sols.push_back({{"factors", f}, {"predicted", sol.predicted(0)}, {"desirability", sol.desirability}});
  }
  const auto& set = s.optimization.optimal_set;
  nlohmann::json ranges;
  for (std::size_t k = 0; k < s.analysis.factors.size(); ++k)
    ranges[s.analysis.factors[k].name] = {set.actual_min(k), set.actual_max(k)};
  j["optimization"]["surface"] = {{"is_surface", set.is_surface}, {"dimension", set.dimension}, {"factor_ranges", ranges}};
  j["not_yet_built"] = missing_stages();
  j["reality"]["repose_angle_deg"] = {{"mean", paper.repose_angle.mean}, {"sd", paper.repose_angle.sd}, {"n", paper.repose_angle.n}};
  return j;
}

std::string campaign_test(const std::string& file) {
  if (fs::exists(file)) return campaign::read_campaign(file).test;
  const auto text = data::embedded_file(file);
  if (!text) throw InputError("--campaign " + file + ": no such file (and no embedded campaign of that name)");
  return campaign::parse_campaign(std::string(*text), "embedded:" + file, ".").test;
}

void run(const Options& opt) {
  const auto start = std::chrono::steady_clock::now();
  std::set<std::string> stages(opt.stages.begin(), opt.stages.end());
  if (stages.empty()) stages.insert(std::begin(stage_names), std::end(stage_names));
  stages.insert("statistics");  // what every reproduce prints first
  const auto has = [&](const char* s) { return stages.count(s) > 0; };
  const int total = static_cast<int>(stages.size()) + 1;
  int step = 0;
  auto announce = [&](const std::string& what) { std::cerr << "[" << ++step << "/" << total << "] " << what << '\n'; };

  announce("reading the paper's data (" + (opt.data.empty() ? std::string("embedded") : opt.data) + ")");
  const auto paper = paper::load_paper_data(opt.data);

  reproduce::PipelineOptions po;
  po.out = opt.out;
  po.quick = opt.quick;
  po.seed = opt.seed;
  po.campaign_file = opt.campaign;
  if (opt.lab_tests_given) {
    std::vector<std::string> names;
    for (const auto& n : opt.lab_tests)
      if (n != "none") names.push_back(n);
    po.lab_tests = names;
  }
  // By default the gap stage only says where the gap lies (no simulation): ranking the whole
  // catalogue at default fidelity costs two repose signatures of 5 piles per effect, hours on 2 cores.
  po.gap_effects = std::vector<std::string>{};
  if (opt.gap_effects_given) {
    std::vector<std::string> names;
    for (const auto& n : opt.gap_effects)
      if (n != "none" && n != "all") names.push_back(n);
    const bool all = std::find(opt.gap_effects.begin(), opt.gap_effects.end(), "all") != opt.gap_effects.end();
    if (all) po.gap_effects.reset();
    else po.gap_effects = names;
  }
  po.jobs = opt.jobs;
  po.threads = opt.threads;
  po.pdf = !opt.no_pdf;
  po.paper_data = opt.data;
  po.show_progress = !opt.no_progress;
  po.log = [](const std::string& line) { std::cerr << "      " << line << '\n'; };
  // Names are checked before minutes of simulation.
  const auto lab_names = reproduce::lab_test_names(po.lab_tests, campaign_test(reproduce::campaign_file(po)));

  announce("statistics: the paper's Table 3 through calbench's response-surface engine, eq. (11)");
  const auto stats = reproduce::paper_statistics(paper, opt.data, opt.seed);
  auto json = to_json(paper, stats, opt);
  json["stages"] = nlohmann::json::array();
  for (const char* s : stage_names)
    if (has(s)) json["stages"].push_back(s);
  for (const char* k : {"lab", "campaign", "verification", "gap", "report"}) json[k] = nullptr;
  write_file_atomically(fs::path(opt.out) / "paper_statistics.json", json.dump(2) + "\n");

  std::vector<fs::path> lab_dirs;
  if (has("lab")) {
    announce("lab: " + std::to_string(lab_names.size()) + " single-particle tests" + (opt.quick ? " at --quick" : ""));
    json["lab"] = reproduce::run_lab_stage(po, lab_names);
  }
  // The report shows every lab result there is, also from an earlier reproduce.
  for (const auto& n : lab_names)
    if (fs::exists(fs::path(opt.out) / "lab" / n / "result.json")) lab_dirs.push_back(fs::path(opt.out) / "lab" / n);
  if (has("campaign")) {
    announce("campaign: " + reproduce::campaign_file(po) + " into " + (fs::path(opt.out) / "campaign").string());
    json["campaign"] = reproduce::run_campaign_stage(po);
  }
  if (has("verification")) {
    announce("verification: analysis, optimum and verification runs");
    json["verification"] = reproduce::run_verification_stage(po);
  }
  if (has("gap")) {
    announce("gap: the paper's measurements against the lab results, into " +
             (fs::path(opt.out) / "campaign" / report::gap_diagnosis_file).string());
    json["gap"] = reproduce::run_gap_stage(po);
  }
  if (has("report")) {
    announce("report: " + (fs::path(opt.out) / "report.html").string());
    json["report"] = reproduce::run_report_stage(po, lab_dirs);
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  json["wall_seconds"] = seconds;

  const auto text = summary_text(paper, stats) + stages_text(paper, json);
  write_file_atomically(fs::path(opt.out) / "summary.txt", text);
  write_file_atomically(fs::path(opt.out) / "reproduce.json", json.dump(2) + "\n");
  if (opt.json)
    std::cout << json.dump(2) << '\n';
  else
    std::cout << text << "\nWrote " << (fs::path(opt.out) / "summary.txt").string() << " and "
              << (fs::path(opt.out) / "reproduce.json").string() << " in " << fixed(seconds, 1) << " s.\n";
  if (!json["report"].is_null() && json["report"]["error"].get<std::string>().empty())
    std::cerr << "The report is " << json["report"]["html"].get<std::string>()
              << (json["report"]["pdf"].is_null() ? std::string() : " and " + json["report"]["pdf"].get<std::string>())
              << '\n';

  // A stage that failed is an error of the whole command, once everything that could be written is.
  std::string failed;
  for (const char* k : {"campaign", "verification", "gap", "report"})
    if (!json[k].is_null() && !json[k]["error"].get<std::string>().empty()) failed += std::string(failed.empty() ? "" : ", ") + k;
  if (!json["lab"].is_null() && json["lab"]["failed"].get<int>() > 0)
    failed += std::string(failed.empty() ? "" : ", ") + "lab (" + std::to_string(json["lab"]["failed"].get<int>()) + " tests)";
  if (!failed.empty())
    throw std::runtime_error("reproduce: stages failed: " + failed + "; see " + (fs::path(opt.out) / "summary.txt").string() +
                             ". Run the same command again to continue.");
}

void add(CLI::App& root) {
  static Options opt;
  auto* cmd = root.add_subcommand(
      "reproduce", "Run the paper end to end on the embedded default data: statistics, lab tests, the repose "
                   "campaign, verification, the sim-to-real gap and the report (main job)");
  cmd->add_option("--out", opt.out, "Folder for the results (a second run continues in it)")->capture_default_str();
  cmd->add_option("--data", opt.data, "Folder with edited copies of data/cotton_stalk (default: embedded)");
  cmd->add_flag("--quick", opt.quick, "Lowest fidelity: lab tests at --quick, the campaign's _quick variant (minutes)");
  cmd->add_flag("--json", opt.json, "Print the results as JSON instead of the summary");
  cmd->add_option("--seed", opt.seed, "Seed of the optimiser's starts and the lab tests' base seed")->capture_default_str();
  cmd->add_option("--stages", opt.stages, "Only these stages (statistics always runs): statistics, lab, campaign, "
                                          "verification, gap, report")
      ->delimiter(',')
      ->check(CLI::IsMember({"statistics", "lab", "campaign", "verification", "gap", "report"}));
  cmd->add_option("--campaign", opt.campaign, "Campaign file instead of the embedded " +
                                                  std::string(reproduce::default_campaign) + " (or " +
                                                  reproduce::quick_campaign + " with --quick)");
  cmd->add_option("--lab-tests", opt.lab_tests, "Lab tests to run (default: every registered test but the campaign's; "
                                                "`none` for none)")
      ->delimiter(',')
      ->each([](const std::string&) { opt.lab_tests_given = true; });
  cmd->add_option("--gap-effects", opt.gap_effects, "Candidate effects the gap stage ranks (`calbench gap effects`; "
                                                    "`all`: the whole catalogue; default `none`: only where the gap lies)")
      ->delimiter(',')
      ->each([](const std::string&) { opt.gap_effects_given = true; });
  cmd->add_option("--jobs", opt.jobs, "Campaign runs at once (default: cores / threads per run)")->check(CLI::Range(1, 256));
  cmd->add_option("--threads", opt.threads, "OpenMP threads of each lab test")->capture_default_str()->check(CLI::Range(1, 256));
  cmd->add_flag("--no-pdf", opt.no_pdf, "No PDF of the report");
  cmd->add_flag("--no-progress", opt.no_progress, "No progress lines of the lab tests and the campaign runner");
  cmd->callback([] { run(opt); });
}

const CommandRegistration registration{10, add};

}  // namespace
}  // namespace calbench::cli
