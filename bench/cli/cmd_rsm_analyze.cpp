// `calbench rsm analyze FILE.csv --response COLUMN`: fit a polynomial response surface to a table
// of runs and print it as Design-Expert does (ANOVA with partial sums of squares, lack of fit, fit
// statistics, coefficients, the model in coded and actual units), or as JSON (--json; keys in
// bench/io/rsm_json.hpp). How the factor columns and their coding are found is documented in
// calibration/rsm/analysis.hpp; a design file of `calbench rsm design` carries its coding.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <optional>
#include <sstream>

#include "bench/cli/command.hpp"
#include "bench/io/rsm_json.hpp"
#include "bench/cli/rsm_model_options.hpp"
#include "calibration/rsm/analysis.hpp"
#include "calibration/rsm/response_curves.hpp"
#include "common/number_text.hpp"

namespace calbench::cli {
namespace {

namespace cal = calbench::calibration;
using io::analysis_to_json;
using io::curve_to_json;
using io::grid_to_json;

struct AnalyzeArgs : ModelArgs {
  int curves = 0;
  bool json = false;
};

std::string fmt(const char* format, double v) { return common::printf_text(format, v); }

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
  add_model_options(*cmd, args);
  cmd->add_option("--curves", args.curves,
                  "With --json: add single-factor curves and two-factor grids (others at centre) with N points")
      ->check(CLI::Range(2, 1001));
  cmd->add_flag("--json", args.json, "Write JSON instead of the report");
  cmd->callback([] {
    const cal::DataTable table = cal::DataTable::read(args.file);
    const cal::Analysis a = cal::analyze(table, analysis_options(args, table));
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
