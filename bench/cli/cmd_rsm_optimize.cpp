// `calbench rsm optimize FILE.csv --response COLUMN --target T`: fit the response surface exactly
// as `calbench rsm analyze` does (same model options), then search the bounds for the settings of
// highest desirability (calibration/optimize/optimizer.hpp). Prints the ranked distinct solutions
// and, when the optimum is not a point (one target on several factors), the dimension and width of
// the optimal set. With --json the keys below are a public interface:
//   solutions  [{rank, factors: {NAME: actual}, coded: {NAME: coded}, predicted, desirability, starts}]
//   surface    {is_surface, dimension, threshold, near_optimal_starts, near_optimal_solutions,
//               factor_ranges: {NAME: {low, high}} (actual), coded_ranges: {NAME: {low, high}}}
//   plus file, response, goal {type, target, lower, upper, weight_lower, weight_upper, importance},
//   bounds {NAME: {low, high}} (actual), starts, seed, model {order, terms, coded, actual},
//   extrapolation (a bound lies beyond the runs' coded extent).
#include <cmath>
#include <cstdio>
#include <iostream>
#include <optional>
#include <sstream>

#include <nlohmann/json.hpp>

#include "bench/cli/command.hpp"
#include "bench/cli/rsm_model_options.hpp"
#include "bench/io/rsm_json.hpp"
#include "calibration/optimize/optimizer.hpp"
#include "calibration/rsm/analysis.hpp"
#include "common/number_text.hpp"

namespace calbench::cli {
namespace {

namespace cal = calbench::calibration;

struct OptimizeArgs : ModelArgs {
  // The goal and the search.
  std::optional<double> target;
  bool minimize = false;
  bool maximize = false;
  std::optional<double> lower;
  std::optional<double> upper;
  double weight = 1;
  std::optional<double> weight_upper;
  int importance = 3;
  std::string bounds;
  int starts = 64;
  std::uint64_t seed = 1;
  int solutions = 10;
  bool json = false;
};

// Design-Expert's default limits are the smallest and largest observed response; a target outside
// them widens them to include it.
cal::ResponseGoal response_goal(const OptimizeArgs& a, const cal::Analysis& an) {
  const int goals = (a.target ? 1 : 0) + (a.minimize ? 1 : 0) + (a.maximize ? 1 : 0);
  if (goals != 1) throw InputError("give exactly one of --target VALUE, --minimize, --maximize");
  cal::ResponseGoal g;
  g.name = an.response;
  g.goal = a.target ? cal::Goal::target : a.minimize ? cal::Goal::minimize : cal::Goal::maximize;
  const double ymin = an.y.minCoeff(), ymax = an.y.maxCoeff();
  g.lower = a.lower.value_or(a.target ? std::min(ymin, *a.target) : ymin);
  g.upper = a.upper.value_or(a.target ? std::max(ymax, *a.target) : ymax);
  g.target = a.target.value_or(0);
  g.lower_weight = a.weight;
  g.upper_weight = a.weight_upper.value_or(a.weight);
  g.importance = a.importance;
  g.validate();
  return g;
}

std::string fmt(double v, const char* format = "%.6g") { return common::printf_text(format, v); }

std::string pad(const std::string& s, std::size_t width) {
  return s.size() >= width ? s : std::string(width - s.size(), ' ') + s;
}

nlohmann::ordered_json ranges(const std::vector<cal::Factor>& factors, const Eigen::VectorXd& lo,
                              const Eigen::VectorXd& hi) {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  for (std::size_t i = 0; i < factors.size(); ++i) {
    const auto ii = static_cast<Eigen::Index>(i);
    j[factors[i].name] = {{"low", lo(ii)}, {"high", hi(ii)}};
  }
  return j;
}

void run(const OptimizeArgs& a) {
  if (a.starts < 1) throw InputError("--starts " + std::to_string(a.starts) + ": expected 1 or more");
  const cal::DataTable table = cal::DataTable::read(a.file);
  const cal::Analysis an = cal::analyze(table, analysis_options(a, table));

  cal::DesirabilityProblem p;
  p.factors = an.factors;
  p.set_factorial_box();
  if (!a.bounds.empty()) p.set_actual_bounds(cal::parse_factors(a.bounds));
  p.responses = {cal::coded_response(an.coded_model)};
  p.goals = {response_goal(a, an)};
  cal::OptimizerOptions o;
  o.starts = a.starts;
  o.seed = a.seed;
  const cal::OptimizationResult r = cal::optimize_desirability(p, o);

  const auto k = static_cast<Eigen::Index>(p.factors.size());
  Eigen::VectorXd bound_lo(k), bound_hi(k);
  bool extrapolation = false;
  for (Eigen::Index i = 0; i < k; ++i) {
    const auto& f = p.factors[static_cast<std::size_t>(i)];
    bound_lo(i) = f.to_actual(p.lower(i));
    bound_hi(i) = f.to_actual(p.upper(i));
    const double extent = an.coded_settings.col(i).cwiseAbs().maxCoeff();
    extrapolation |= std::max(std::abs(p.lower(i)), std::abs(p.upper(i))) > extent + 1e-9;
  }
  const auto shown = std::min<std::size_t>(r.solutions.size(), static_cast<std::size_t>(std::max(a.solutions, 1)));
  const auto& g = p.goals[0];
  const auto& set = r.optimal_set;

  if (a.json) {
    nlohmann::ordered_json j;
    j["file"] = a.file;
    j["response"] = an.response;
    j["goal"] = {{"type", cal::goal_name(g.goal)},
                 {"target", g.goal == cal::Goal::target ? nlohmann::ordered_json(g.target) : nullptr},
                 {"lower", g.lower},
                 {"upper", g.upper},
                 {"weight_lower", g.lower_weight},
                 {"weight_upper", g.upper_weight},
                 {"importance", g.importance}};
    j["bounds"] = ranges(p.factors, bound_lo, bound_hi);
    j["extrapolation"] = extrapolation;
    j["starts"] = r.starts;
    j["seed"] = a.seed;
    j["model"] = {{"order", a.model},
                  {"terms", an.coded_model.terms.size()},
                  {"coded", an.coded_model.equation(an.response, 6)},
                  {"actual", an.actual_model.equation(an.response, 6)}};
    j["solutions"] = io::solutions_to_json(p.factors, r.solutions, shown);
    j["distinct_solutions"] = r.solutions.size();
    j["surface"] = {{"is_surface", set.is_surface},
                    {"dimension", set.dimension},
                    {"threshold", set.threshold},
                    {"near_optimal_starts", set.near_optimal_starts},
                    {"near_optimal_solutions", set.near_optimal_solutions},
                    {"factor_ranges", ranges(p.factors, set.actual_min, set.actual_max)},
                    {"coded_ranges", ranges(p.factors, set.coded_min, set.coded_max)}};
    std::cout << j.dump(2) << '\n';
    return;
  }

  std::ostream& os = std::cout;
  os << "Response " << an.response << " from " << a.file << ", " << a.model << " model ("
     << an.coded_model.terms.size() << " terms)\n";
  os << "Goal: " << cal::goal_name(g.goal);
  if (g.goal == cal::Goal::target) os << ' ' << fmt(g.target);
  os << ", limits [" << fmt(g.lower) << ", " << fmt(g.upper) << "], importance " << g.importance << '\n';
  os << "Search:";
  for (Eigen::Index i = 0; i < k; ++i)
    os << ' ' << p.factors[static_cast<std::size_t>(i)].name << " in [" << fmt(bound_lo(i)) << ", " << fmt(bound_hi(i))
       << "]" << (i + 1 < k ? "," : "");
  os << "; " << r.starts << " starts, seed " << a.seed << '\n';
  if (extrapolation) os << "Note: the bounds reach beyond the runs of the file; the model extrapolates there.\n";
  os << '\n' << r.solutions.size() << " distinct solutions, best " << shown << " shown:\n" << pad("#", 4);
  for (const auto& f : p.factors) os << pad(f.name, 12);
  os << pad(an.response, 12) << pad("D", 10) << pad("starts", 8) << '\n';
  for (std::size_t s = 0; s < shown; ++s) {
    const auto& sol = r.solutions[s];
    os << pad(std::to_string(s + 1), 4);
    for (Eigen::Index i = 0; i < k; ++i) os << pad(fmt(sol.actual(i)), 12);
    os << pad(fmt(sol.predicted(0)), 12) << pad(fmt(sol.desirability, "%.4f"), 10) << pad(std::to_string(sol.starts), 8)
       << '\n';
  }
  os << '\n';
  if (r.solutions.front().desirability <= 0) {
    os << "No setting inside the bounds gives D > 0: some response stays outside its limits everywhere; the\n"
          "solutions listed are those closest to the limits. Widen --lower/--upper or --bounds.\n";
  } else if (set.is_surface) {
    os << "The optimum is not a point: the solutions with D >= " << fmt(set.threshold, "%.4f") << " form a "
       << set.dimension << "-D set (" << set.near_optimal_solutions << " distinct near-optimal solutions from "
       << set.near_optimal_starts << " starts); any one of them is an arbitrary choice. Its extent:\n";
    for (Eigen::Index i = 0; i < k; ++i)
      os << "  " << p.factors[static_cast<std::size_t>(i)].name << " from " << fmt(set.actual_min(i)) << " to "
         << fmt(set.actual_max(i)) << " (coded " << fmt(set.coded_min(i), "%.3f") << " to "
         << fmt(set.coded_max(i), "%.3f") << ")\n";
  } else {
    os << "The optimum is a point: the near-optimal starts (D >= " << fmt(set.threshold, "%.4f")
       << ") all ended at solution 1.\n";
  }
}

void add(CLI::App& root) {
  auto& rsm = group(root, "rsm", "Response-surface designs, analysis and optimisation");
  static OptimizeArgs args;
  auto* cmd = rsm.add_subcommand(
      "optimize", "Fit a response surface (as rsm analyze) and find the settings of highest desirability");
  add_model_options(*cmd, args);

  auto* target = cmd->add_option("--target", args.target, "Goal: reach this response value");
  auto* minimize = cmd->add_flag("--minimize", args.minimize, "Goal: the smallest response");
  auto* maximize = cmd->add_flag("--maximize", args.maximize, "Goal: the largest response");
  target->excludes(minimize)->excludes(maximize);
  minimize->excludes(maximize);
  cmd->add_option("--lower", args.lower, "Lower limit of the desirability (default: smallest observed response)");
  cmd->add_option("--upper", args.upper, "Upper limit of the desirability (default: largest observed response)");
  cmd->add_option("--weight", args.weight, "Desirability shape exponent (target: below the target)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--weight-upper", args.weight_upper, "Target: shape exponent above the target (default --weight)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--importance", args.importance, "Importance 1..5")->capture_default_str()->check(CLI::Range(1, 5));
  cmd->add_option("--bounds", args.bounds,
                  "Search bounds in actual units, e.g. \"X1=0.16:0.48,...\" (default: the factorial +-1 box)");
  cmd->add_option("--starts", args.starts, "Multi-start searches")->capture_default_str()->check(CLI::Range(1, 100000));
  cmd->add_option("--seed", args.seed, "Seed of the start points")->capture_default_str();
  cmd->add_option("--solutions", args.solutions, "Distinct solutions to show")->capture_default_str()->check(CLI::Range(1, 100000));
  cmd->add_flag("--json", args.json, "Write JSON instead of the report");
  cmd->callback([] { run(args); });
}

const CommandRegistration registration{40, add};

}  // namespace
}  // namespace calbench::cli
