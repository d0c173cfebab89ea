// `calbench reproduce`: the paper end to end on the embedded default data. Stages that calbench
// does not have yet are listed as such, never faked.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "bench/cli/command.hpp"
#include "bench/paper/paper_data.hpp"
#include "bench/reproduce/paper_statistics.hpp"
#include "bench/version.hpp"

namespace calbench::cli {
namespace {

struct Options {
  std::string out = "calbench-reproduce";
  std::string data;
  bool quick = false;
  bool json = false;
  std::uint64_t seed = 1;
};

// What the paper does that calbench cannot do yet.
const char* const missing_stages[] = {
    "chaining the single-particle virtual tests into reproduce: density, restitution, incline and rolling run on "
    "their own (`calbench run NAME`); compression exists as a procedure with the bonded stalk and its calibrated "
    "bond stiffness but not yet as `calbench run compression`",
    "chaining the repose CCD campaign into reproduce: the virtual repose test (`calbench run repose`) and "
    "campaigns with analysis and verification runs (`calbench campaign run|analyze|verify`) exist",
    "the calibration report (HTML/PDF with the paper's tables and figures beside calbench's)",
};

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

  os << "\nNot in calbench yet (the paper's remaining chain; nothing below is simulated or faked):\n";
  for (const char* m : missing_stages) os << "  - " << m << '\n';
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
  auto& comparisons = j["comparisons"] = nlohmann::json::array();
  for (const auto& c : s.comparisons)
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
  j["not_yet_built"] = missing_stages;
  j["reality"]["repose_angle_deg"] = {{"mean", paper.repose_angle.mean}, {"sd", paper.repose_angle.sd}, {"n", paper.repose_angle.n}};
  return j;
}

void run(const Options& opt) {
  const auto start = std::chrono::steady_clock::now();
  std::cerr << "[1/2] reading the paper's data (" << (opt.data.empty() ? "embedded" : opt.data) << ")\n";
  const auto paper = paper::load_paper_data(opt.data);
  std::cerr << "[2/2] analysing Table 3, optimising eq. (11)\n";
  const auto stats = reproduce::paper_statistics(paper, opt.data, opt.seed);
  const auto text = summary_text(paper, stats);
  const auto json = to_json(paper, stats, opt);

  namespace fs = std::filesystem;
  write_file_atomically(fs::path(opt.out) / "summary.txt", text);
  write_file_atomically(fs::path(opt.out) / "paper_statistics.json", json.dump(2) + "\n");
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (opt.json)
    std::cout << json.dump(2) << '\n';
  else
    std::cout << text << "\nWrote " << (fs::path(opt.out) / "summary.txt").string() << " and "
              << (fs::path(opt.out) / "paper_statistics.json").string() << " in " << fixed(seconds, 1) << " s.\n";
}

void add(CLI::App& root) {
  static Options opt;
  auto* cmd = root.add_subcommand(
      "reproduce", "Run the paper end to end on the embedded default data and write a summary (main job)");
  cmd->add_option("--out", opt.out, "Folder for the results")->capture_default_str();
  cmd->add_option("--data", opt.data, "Folder with edited copies of data/cotton_stalk (default: embedded)");
  cmd->add_flag("--quick", opt.quick, "Lowest fidelity, for tests (the statistics stage is the same)");
  cmd->add_flag("--json", opt.json, "Print the results as JSON instead of the summary");
  cmd->add_option("--seed", opt.seed, "Seed of the optimiser's starts")->capture_default_str();
  cmd->callback([] { run(opt); });
}

const CommandRegistration registration{10, add};

}  // namespace
}  // namespace calbench::cli
