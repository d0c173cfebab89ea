// `calbench rsm design KIND --factors ...`: a designed experiment as CSV, one run per row in run
// order, factor columns in actual units (or coded with --coded). The header comments carry how the
// design was built and the factor coding, which `calbench rsm analyze` reads back:
//
//   # calbench rsm design ccd k=3 core=8 (full) alpha=1.681792831 (rotatable) center=6 runs=20 seed=none values=actual
//   # factor X1 low=0.16 high=0.48
//   run_order,std_order,point_type,X1,X2,X3
//
// In a --coded file the coding lines read `# coding NAME low=L high=H` instead: a `# factor` line
// tells the reader that the columns are in actual units.
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <numeric>
#include <optional>
#include <sstream>

#include "bench/cli/command.hpp"
#include "calibration/design/box_behnken.hpp"
#include "calibration/design/central_composite.hpp"
#include "calibration/design/factorial.hpp"
#include "calibration/design/plackett_burman.hpp"
#include "calibration/design/space_filling.hpp"

namespace calbench::cli {
namespace {

namespace cal = calbench::calibration;

struct DesignArgs {
  std::string kind;
  std::string factors;
  std::string alpha = "rotatable";
  std::optional<int> center;
  std::optional<std::uint64_t> seed;
  std::optional<int> runs;
  std::string generators;
  std::string levels = "2";
  bool foldover = false;
  int restarts = 1;
  int skip = 0;
  bool coded = false;
  std::string out;
};

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.12g", v);
  return buf;
}

std::vector<int> parse_levels(const std::string& text) {
  std::vector<int> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    std::size_t used = 0;
    int v = 0;
    try {
      v = std::stoi(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != item.size())
      throw InputError("--levels: '" + item + "' is not a whole number; expected e.g. 3 or 3,3,2");
    out.push_back(v);
  }
  if (out.empty()) throw InputError("--levels: empty; expected e.g. 3 or 3,3,2");
  return out;
}

cal::Design build(const DesignArgs& a) {
  const auto factors = cal::parse_factors(a.factors);
  const auto need_runs = [&](const char* what) {
    if (!a.runs) throw InputError(std::string(what) + " needs --runs N (the number of points)");
    return *a.runs;
  };
  if (a.kind == "ccd")
    return cal::central_composite(factors, {cal::AlphaRule::parse(a.alpha), a.center.value_or(6), a.generators});
  if (a.kind == "bbd") return cal::box_behnken(factors, a.center.value_or(5));
  if (a.kind == "factorial") return cal::full_factorial(factors, parse_levels(a.levels), a.center.value_or(0));
  if (a.kind == "fractional") return cal::fractional_factorial(factors, a.generators, a.center.value_or(0));
  if (a.kind == "pb") return cal::plackett_burman(factors, a.runs.value_or(0), a.foldover, a.center.value_or(0));
  if (a.kind == "lhs") {
    if (!a.seed) throw InputError("lhs needs --seed N: the points are random, and the seed makes them reproducible");
    return cal::latin_hypercube(factors, {need_runs("lhs"), *a.seed, a.restarts});
  }
  if (a.kind == "sobol") return cal::sobol(factors, need_runs("sobol"), a.skip);
  throw InputError("design '" + a.kind + "': expected ccd, bbd, factorial, fractional, pb, lhs or sobol");
}

std::string to_csv(const cal::Design& d, const DesignArgs& a) {
  std::ostringstream os;
  os << "# calbench rsm design " << d.summary;
  // For lhs the seed made the points; the run order of a space-filling design is not randomised.
  const bool shuffled = a.seed && d.kind != "lhs" && d.kind != "sobol";
  os << " run_order_seed=" << (shuffled ? std::to_string(*a.seed) : std::string("none"))
     << " values=" << (a.coded ? "coded" : "actual") << '\n';
  for (const auto& word : d.defining_relation) os << "# defining relation " << word << '\n';
  for (const auto& f : d.factors)
    os << "# " << (a.coded ? "coding " : "factor ") << f.name << " low=" << number(f.low) << " high=" << number(f.high)
       << '\n';
  os << "run_order,std_order,point_type";
  for (const auto& f : d.factors) os << ',' << f.name;
  os << '\n';
  const Eigen::MatrixXd values = a.coded ? d.coded : d.actual();
  std::vector<std::size_t> rows(static_cast<std::size_t>(d.runs()));
  std::iota(rows.begin(), rows.end(), 0);
  std::sort(rows.begin(), rows.end(), [&](auto x, auto y) { return d.run_order[x] < d.run_order[y]; });
  for (auto r : rows) {
    os << d.run_order[r] << ',' << d.std_order[r] << ',' << cal::point_type_name(d.point_types[r]);
    for (Eigen::Index j = 0; j < values.cols(); ++j) os << ',' << number(values(static_cast<Eigen::Index>(r), j));
    os << '\n';
  }
  return os.str();
}

void add(CLI::App& root) {
  auto& rsm = group(root, "rsm", "Response-surface designs, analysis and optimisation");
  static DesignArgs args;
  auto* cmd = rsm.add_subcommand("design", "Write a designed experiment as CSV (run order, actual units)");
  cmd->add_option("KIND", args.kind, "ccd | bbd | factorial | fractional | pb | lhs | sobol")
      ->required()
      ->check(CLI::IsMember({"ccd", "bbd", "factorial", "fractional", "pb", "lhs", "sobol"}));
  cmd->add_option("--factors", args.factors, "Factors and their ranges, e.g. \"X1=0.16:0.48,X2=0.45:0.65\"")
      ->required();
  cmd->add_option("--alpha", args.alpha,
                  "ccd axial distance: rotatable | face | spherical | orthogonal | practical | NUMBER")
      ->capture_default_str();
  cmd->add_option("--center", args.center, "Centre points (default: ccd 6, bbd 5, others 0)");
  cmd->add_option("--seed", args.seed, "Randomise the run order with this seed (lhs: draws the points)");
  cmd->add_option("--runs", args.runs, "pb: 8, 12, 16, 20 or 24 (default: smallest that fits); lhs, sobol: points");
  cmd->add_option("--generators", args.generators, "fractional (required), ccd core (optional): e.g. \"D=ABC\"");
  cmd->add_option("--levels", args.levels, "factorial: levels per factor, one for all or one each (3 or 3,3,2)")
      ->capture_default_str();
  cmd->add_flag("--foldover", args.foldover, "pb: append the sign-reversed runs");
  cmd->add_option("--restarts", args.restarts, "lhs: keep the maximin of this many candidates")->capture_default_str();
  cmd->add_option("--skip", args.skip, "sobol: discard this many points first")->capture_default_str();
  cmd->add_flag("--coded", args.coded, "Write coded values instead of actual ones");
  cmd->add_option("--out", args.out, "Output CSV (written atomically); stdout if omitted");
  // An option that the chosen kind does not use is an error, not silently ignored.
  static const std::vector<std::pair<std::string, std::vector<std::string>>> applies{
      {"--alpha", {"ccd"}},        {"--generators", {"ccd", "fractional"}}, {"--levels", {"factorial"}},
      {"--foldover", {"pb"}},      {"--restarts", {"lhs"}},                 {"--skip", {"sobol"}},
      {"--runs", {"pb", "lhs", "sobol"}}};
  cmd->callback([cmd] {
    for (const auto& [name, kinds] : applies)
      if (cmd->get_option(name)->count() > 0 && std::find(kinds.begin(), kinds.end(), args.kind) == kinds.end()) {
        std::string list;
        for (const auto& k : kinds) list += (list.empty() ? "" : ", ") + k;
        throw InputError(name + " does not apply to a " + args.kind + " design (it is for " + list + ")");
      }
    cal::Design d = build(args);
    if (args.seed && d.kind != "lhs" && d.kind != "sobol") cal::randomize_run_order(d, *args.seed);
    const std::string csv = to_csv(d, args);
    if (args.out.empty()) {
      std::cout << csv;
    } else {
      write_file_atomically(args.out, csv);
      std::cerr << "wrote " << d.runs() << " runs to " << args.out << '\n';
    }
  });
}

const CommandRegistration registration{20, add};

}  // namespace
}  // namespace calbench::cli
