// `calbench rsm analyze FILE.csv --response COLUMN`: fit a polynomial response surface to a table
// of runs and print it as Design-Expert does (ANOVA with partial sums of squares, lack of fit, fit
// statistics, coefficients, the model in coded and actual units), or as JSON (--json; keys in
// bench/cli/rsm_json.hpp). How the factor columns and their coding are found is documented in
// calibration/rsm/analysis.hpp; a design file of `calbench rsm design` carries its coding.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <optional>
#include <sstream>

#include "bench/cli/command.hpp"
#include "bench/cli/rsm_json.hpp"
#include "calibration/rsm/analysis.hpp"
#include "calibration/rsm/response_curves.hpp"

namespace calbench::cli {
namespace {

namespace cal = calbench::calibration;

struct AnalyzeArgs {
  std::string file;
  std::string response;
  std::string factors;
  bool coded = false;
  std::string actual_ranges;
  std::string ranges;
  std::optional<double> alpha_snap;
  std::string model = "quadratic";
  std::string terms;
  bool reduce = false;
  double alpha_out = 0.10;
  bool no_hierarchy = false;
  int curves = 0;
  bool json = false;
};

std::vector<std::string> split_names(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  for (std::string item; std::getline(ss, item, ',');)
    if (!item.empty()) out.push_back(item);
  if (out.empty()) throw InputError("--factors: empty; expected column names such as X1,X2,X3");
  return out;
}

cal::AnalysisOptions options_from(const AnalyzeArgs& a, const cal::DataTable& table) {
  cal::AnalysisOptions o;
  o.response = a.response;
  if (!a.factors.empty()) o.factor_columns = split_names(a.factors);
  o.order = cal::parse_model_order(a.model);
  o.terms = a.terms;
  o.reduce = a.reduce;
  o.alpha_out = a.alpha_out;
  o.hierarchical = !a.no_hierarchy;
  o.snap_alpha = a.alpha_snap;
  if (!a.actual_ranges.empty()) {
    o.ranges = cal::parse_factors(a.actual_ranges);
    o.coded_input = false;
  } else {
    if (!a.ranges.empty()) o.ranges = cal::parse_factors(a.ranges);
    o.coded_input = true;
    const auto file_coding = cal::coding_from_comments(table);
    if (a.coded && !file_coding.factors.empty() && !file_coding.columns_coded)
      throw InputError(table.source() + ": --coded, but the file's '# factor' lines say its columns are in actual units");
  }
  return o;
}

std::string fmt(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

std::string value(double v) { return std::isfinite(v) ? fmt("%.6g", v) : "n/a"; }
std::string fixed(const char* format, double v) { return std::isfinite(v) ? fmt(format, v) : "n/a"; }
std::string value(const std::optional<double>& v) { return v ? value(*v) : ""; }

std::string p_value(const std::optional<double>& p) {
  if (!p) return "";
  return *p < 0.0001 ? "< 0.0001" : fmt("%.4f", *p);
}

std::string pad(const std::string& s, std::size_t width, bool left = false) {
  if (s.size() >= width) return s;
  return left ? s + std::string(width - s.size(), ' ') : std::string(width - s.size(), ' ') + s;
}

void print_report(const cal::Analysis& a, const std::string& file, std::ostream& os) {
  std::string names;
  for (const auto& f : a.factors) names += (names.empty() ? "" : ", ") + f.name;
  os << "Response " << a.response << " from " << file << ": " << a.fit.runs << " runs, factors " << names << " ("
     << (a.input_was_coded ? "coded" : "actual, coded by their ranges") << ")";
  if (a.snapped_values > 0) os << ", " << a.snapped_values << " axial values snapped";
  os << "\n\nANOVA, partial (Type III) sums of squares\n";
  os << pad("Source", 14, true) << pad("Sum of Squares", 16) << pad("df", 5) << pad("Mean Square", 14)
     << pad("F Value", 11) << pad("p-value", 11) << '\n';
  for (const auto& r : a.anova) {
    std::string note;
    if ((r.source == "Model" || r.source == "Lack of Fit") && r.p)
      note = *r.p < 0.05 ? "  significant" : "  not significant";
    os << pad(r.source, 14, true) << pad(value(r.ss), 16) << pad(std::to_string(r.df), 5) << pad(value(r.ms), 14)
       << pad(value(r.f), 11) << pad(p_value(r.p), 11) << note << '\n';
  }
  const auto& s = a.fit;
  os << '\n'
     << pad("Std. Dev.", 16, true) << pad(value(s.std_dev), 12) << "    " << pad("R-Squared", 16, true)
     << fixed("%.4f", s.r2) << '\n'
     << pad("Mean", 16, true) << pad(value(s.mean), 12) << "    " << pad("Adj R-Squared", 16, true)
     << fixed("%.4f", s.r2_adj) << '\n'
     << pad("C.V. %", 16, true) << pad(fixed("%.2f", s.cv_percent), 12) << "    " << pad("Pred R-Squared", 16, true)
     << fixed("%.4f", s.r2_pred) << '\n'
     << pad("PRESS", 16, true) << pad(value(s.press), 12) << "    " << pad("Adeq Precision", 16, true)
     << fixed("%.3f", s.adeq_precision) << '\n';

  os << "\nCoefficients (coded factors)\n"
     << pad("Term", 14, true) << pad("Estimate", 13) << pad("df", 4) << pad("Std. Error", 13) << pad("95% CI Low", 13)
     << pad("95% CI High", 13) << pad("VIF", 9) << '\n';
  for (const auto& c : a.coefficients)
    os << pad(c.term, 14, true) << pad(value(c.estimate), 13) << pad(std::to_string(c.df), 4)
       << pad(value(c.std_error), 13) << pad(value(c.ci_low), 13) << pad(value(c.ci_high), 13)
       << pad(std::isfinite(c.vif) ? fmt("%.2f", c.vif) : "", 9) << '\n';

  os << "\nFinal equation in coded factors:\n  " << a.coded_model.equation(a.response, 6) << '\n';
  os << "Final equation in actual factors";
  if (std::all_of(a.factors.begin(), a.factors.end(), [](const cal::Factor& f) { return f.low == -1 && f.high == 1; }))
    os << " (no ranges given: the same as coded)";
  os << ":\n  " << a.actual_model.equation(a.response, 6) << '\n';
  if (!a.eliminated.empty()) {
    os << "\nEliminated (backward, p > alpha out):";
    for (const auto& e : a.eliminated) os << ' ' << e;
    os << '\n';
  }
  const auto& c = a.canonical;
  os << "\nCanonical analysis: ";
  if (!c.available) {
    os << "not available: " << c.reason << '\n';
  } else {
    os << c.nature << " at coded (";
    for (Eigen::Index f = 0; f < c.stationary_coded.size(); ++f) os << (f ? ", " : "") << value(c.stationary_coded(f));
    os << "), actual (";
    for (Eigen::Index f = 0; f < c.stationary_actual.size(); ++f) os << (f ? ", " : "") << value(c.stationary_actual(f));
    os << "), " << a.response << " = " << value(c.stationary_response) << "; eigenvalues";
    for (Eigen::Index f = 0; f < c.eigenvalues.size(); ++f) os << ' ' << value(c.eigenvalues(f));
    os << '\n';
  }
}

void add(CLI::App& root) {
  auto& rsm = group(root, "rsm", "Response-surface designs, analysis and optimisation");
  static AnalyzeArgs args;
  auto* cmd = rsm.add_subcommand("analyze", "Fit a response surface to a CSV of runs: ANOVA, fit statistics, model");
  cmd->add_option("FILE", args.file, "CSV with a header row ('#' lines are comments; `# factor` lines give the coding)")
      ->required();
  cmd->add_option("--response", args.response, "Column of the response")->required();
  cmd->add_option("--factors", args.factors,
                  "Factor columns, e.g. X1,X2,X3 (default: the file's `# factor` lines, else every column but the "
                  "response, run/std_order/run_order/point_type/block and RESPONSE_* columns)");
  auto* coded = cmd->add_flag("--coded", args.coded, "The factor columns hold coded values (the default without ranges)");
  auto* actual = cmd->add_option("--actual-ranges", args.actual_ranges,
                                 "The factor columns hold actual values, coded with these ranges: \"X1=0.16:0.48,...\"");
  auto* ranges = cmd->add_option("--ranges", args.ranges,
                                 "Actual ranges of coded columns (for the actual-units equation): \"X1=0.16:0.48,...\"");
  actual->excludes(coded);
  actual->excludes(ranges);
  cmd->add_option("--alpha-snap", args.alpha_snap,
                  "Replace coded values that print as this to 2 decimals (e.g. 1.68) by +-it exactly (e.g. 1.68179)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--model", args.model, "linear | 2fi | quadratic | cubic")
      ->capture_default_str()
      ->check(CLI::IsMember({"linear", "2fi", "quadratic", "cubic"}));
  cmd->add_option("--terms", args.terms, "Explicit term list instead of --model, e.g. \"X1,X2,X1X2,X1^2\"");
  cmd->add_flag("--reduce", args.reduce, "Backward elimination of terms with p > --alpha-out");
  cmd->add_option("--alpha-out", args.alpha_out, "p-value above which --reduce removes a term")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_flag("--no-hierarchy", args.no_hierarchy, "Let --reduce remove a term contained in a remaining one");
  cmd->add_option("--curves", args.curves,
                  "With --json: add single-factor curves and two-factor grids (others at centre) with N points")
      ->check(CLI::Range(2, 1001));
  cmd->add_flag("--json", args.json, "Write JSON instead of the report");
  cmd->callback([] {
    const cal::DataTable table = cal::DataTable::read(args.file);
    const cal::Analysis a = cal::analyze(table, options_from(args, table));
    if (!args.json) {
      print_report(a, args.file, std::cout);
      return;
    }
    auto j = analysis_to_json(a, args.file);
    if (args.curves > 0) {
      // Over the design's own coded extent, as the paper's Figures 9 and 10 span +-alpha.
      const double extent = a.coded_settings.cwiseAbs().maxCoeff();
      const int k = static_cast<int>(a.factors.size());
      auto curves = nlohmann::ordered_json::array();
      auto grids = nlohmann::ordered_json::array();
      for (int f = 0; f < k; ++f)
        curves.push_back(curve_to_json(cal::single_factor_curve(a.coded_model, a.factors, f, -extent, extent, args.curves)));
      for (int f = 0; f < k; ++f)
        for (int g = f + 1; g < k; ++g)
          grids.push_back(grid_to_json(cal::two_factor_grid(a.coded_model, a.factors, f, g, -extent, extent, args.curves)));
      j["curves"] = curves;
      j["grids"] = grids;
    }
    std::cout << j.dump(2) << '\n';
  });
}

const CommandRegistration registration{30, add};

}  // namespace
}  // namespace calbench::cli
