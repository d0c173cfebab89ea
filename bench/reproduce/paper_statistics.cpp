#include "bench/reproduce/paper_statistics.hpp"

#include <cmath>
#include <stdexcept>

#include "calibration/table/data_table.hpp"

namespace calbench::reproduce {

int PaperStatistics::agreeing() const {
  int n = 0;
  for (const auto& c : comparisons) n += c.agrees ? 1 : 0;
  return n;
}

bool agrees_to_printed_digits(const std::string& printed, double computed) {
  if (printed.empty()) return false;
  if (printed[0] == '<') return computed < std::stod(printed.substr(1));
  const auto dot = printed.find('.');
  const int decimals = dot == std::string::npos ? 0 : static_cast<int>(printed.size() - dot - 1);
  const double scale = std::pow(10.0, decimals);
  // Round half away from zero, as printed tables do; compare in units of the last printed digit.
  return std::llround(computed * scale) == std::llround(std::stod(printed) * scale);
}

namespace {
std::string printed_number(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}
}  // namespace

PaperStatistics paper_statistics(const paper::PaperData& paper, const std::string& folder, std::uint64_t seed) {
  PaperStatistics out;
  const auto t3 = paper::paper_file("table3_ccd.csv", folder);
  const auto table3 = calibration::DataTable::parse(t3.text, t3.name);

  calibration::AnalysisOptions opt;
  opt.response = "Y";
  opt.factor_columns = {"X1", "X2", "X3"};
  opt.coded_input = true;
  opt.ranges = paper.factors;
  opt.snap_alpha = paper.alpha_exact;
  out.analysis = calibration::analyze(table3, opt);
  opt.reduce = true;
  out.reduced = calibration::analyze(table3, opt);

  // Table 4, row by row, as printed.
  const auto t4 = paper::paper_file("table4_anova.csv", folder);
  const auto table4 = calibration::DataTable::parse(t4.text, t4.name);
  const auto src = table4.column_index("source");
  for (std::size_t r = 0; r < table4.rows(); ++r) {
    const std::string source = table4.cell(r, src);
    const calibration::AnovaRow* row = nullptr;
    for (const auto& a : out.analysis.anova)
      if (a.source == source) row = &a;
    if (!row) throw std::runtime_error(t4.name + ": row '" + source + "' has no counterpart in calbench's ANOVA");
    auto compare = [&](const char* column, std::optional<double> value) {
      const std::string printed = table4.cell(r, table4.column_index(column));
      if (printed.empty() || !value) return;
      out.comparisons.push_back({"Table 4", source + " " + column, printed, *value,
                                 agrees_to_printed_digits(printed, *value)});
    };
    compare("ss", row->ss);
    compare("ms", row->ms);
    compare("f", row->f);
    compare("p_printed", row->p);
    compare("df", static_cast<double>(row->df));
  }
  for (auto& c : out.comparisons)
    if (c.item.size() > 10 && c.item.substr(c.item.size() - 10) == " p_printed") c.item.replace(c.item.size() - 10, 10, " p");

  const auto& fit = out.analysis.fit;
  auto fit_row = [&](const char* item, double printed, int decimals, double computed) {
    const auto text = printed_number(printed, decimals);
    out.comparisons.push_back({"Table 4 fit", item, text, computed, agrees_to_printed_digits(text, computed)});
  };
  fit_row("R2", paper.table4_fit.r2, 4, fit.r2);
  fit_row("R2 adjusted", paper.table4_fit.r2_adj, 4, fit.r2_adj);
  fit_row("R2 predicted", paper.table4_fit.r2_pred, 4, fit.r2_pred);
  fit_row("C.V. %", paper.table4_fit.cv_percent, 2, fit.cv_percent);
  fit_row("Adeq Precision", paper.table4_fit.adeq_precision, 2, fit.adeq_precision);

  // eq. (10): the full quadratic in actual units, term by term.
  const auto& actual = out.analysis.actual_model;
  for (std::size_t t = 0; t < paper.eq10.terms.size(); ++t) {
    const auto& term = paper.eq10.terms[t];
    double computed = std::nan("");
    for (std::size_t u = 0; u < actual.terms.size(); ++u)
      if (actual.terms[u] == term) computed = actual.coefficients(static_cast<Eigen::Index>(u));
    const auto text = printed_number(paper.eq10.coefficients(static_cast<Eigen::Index>(t)), 2);
    out.comparisons.push_back({"eq. (10)", calibration::term_name(term, paper.eq10.factor_names), text, computed,
                               agrees_to_printed_digits(text, computed)});
  }

  // Figure 9: the X1 curve (X2 = X3 = 0) is b0 + b1 x + b11 x^2; its minimum is at -b1 / (2 b11).
  {
    const auto& m = out.analysis.coded_model;
    double b0 = 0, b1 = 0, b11 = 0;
    for (std::size_t t = 0; t < m.terms.size(); ++t) {
      const auto& p = m.terms[t].powers;
      const double c = m.coefficients(static_cast<Eigen::Index>(t));
      if (m.terms[t].is_intercept()) b0 = c;
      else if (p[0] == 1 && m.terms[t].order() == 1) b1 = c;
      else if (p[0] == 2 && m.terms[t].order() == 2) b11 = c;
    }
    out.x1_minimum_coded = -b1 / (2 * b11);
    out.x1_minimum_deg = b0 + b1 * out.x1_minimum_coded + b11 * out.x1_minimum_coded * out.x1_minimum_coded;
    out.comparisons.push_back({"Figure 9", "X1 level at the minimum", "-0.899", out.x1_minimum_coded,
                               agrees_to_printed_digits("-0.899", out.x1_minimum_coded)});
    out.comparisons.push_back({"Figure 9", "minimum repose angle", "24.94", out.x1_minimum_deg,
                               agrees_to_printed_digits("24.94", out.x1_minimum_deg)});
  }

  // Section 3.2: the paper's optimum on calbench's model, and eq. (11) solved anew.
  {
    Eigen::VectorXd x(3);
    x << paper.optimum[0], paper.optimum[1], paper.optimum[2];
    out.paper_optimum_prediction = actual.predict(x);
    // The paper prints its optimum to two decimals, so it meets the target only to within what
    // rounding each factor by up to 0.005 can move the prediction (first order).
    const double rounding = 0.005 * actual.gradient(x).cwiseAbs().sum();
    out.comparisons.push_back({"section 3.2", "Y at (0.45, 0.47, 0.16) against the target",
                               printed_number(paper.target_deg, 2), out.paper_optimum_prediction,
                               std::abs(out.paper_optimum_prediction - paper.target_deg) <= rounding});

    calibration::DesirabilityProblem problem;
    problem.factors = out.analysis.factors;
    problem.set_actual_bounds(paper.bounds);
    problem.responses = {calibration::coded_response(out.analysis.coded_model)};
    calibration::ResponseGoal goal;
    goal.name = "Y";
    goal.goal = calibration::Goal::target;
    goal.target = paper.target_deg;
    goal.lower = out.analysis.y.minCoeff();
    goal.upper = out.analysis.y.maxCoeff();
    problem.goals = {goal};
    calibration::OptimizerOptions oo;
    oo.seed = seed;
    out.optimization = calibration::optimize_desirability(problem, oo);
  }
  return out;
}

}  // namespace calbench::reproduce
