// ANOVA, backward elimination, diagnostics, actual units and canonical analysis, each checked
// against a closed form or an independent computation (refitting without a run).
#include <catch2/catch.hpp>

#include <cmath>
#include <sstream>

#include "calibration/rsm/actual_units.hpp"
#include "calibration/rsm/analysis.hpp"
#include "calibration/rsm/canonical.hpp"

using namespace calbench::calibration;

namespace {

// Montgomery, Design and Analysis of Experiments (8th ed.), Example 6.1, Table 6.1: reactant
// concentration (A) and catalyst amount (B), 2^2 with n = 3 replicates; treatment totals
// (1) = 80, a = 100, b = 60, ab = 90. The closed forms (eq. 6.3-6.5) give
// SS_A = (a + ab - b - (1))^2 / 4n = 2500/12, SS_B = 900/12, SS_AB = 100/12, SS_T = 323 and
// SS_E = 323 - 3500/12 = 31 1/3. (Montgomery prints F = 53.15, 19.13, 2.13 from MS_E rounded to
// 3.92; with the exact MS_E = 3.9167 they are 53.19, 19.15, 2.13.)
const char* montgomery_6_1 =
    "# Montgomery Example 6.1\n"
    "run,A,B,yield\n"
    "1,-1,-1,28\n2,1,-1,36\n3,-1,1,18\n4,1,1,31\n"
    "5,-1,-1,25\n6,1,-1,32\n7,-1,1,19\n8,1,1,30\n"
    "9,-1,-1,27\n10,1,-1,32\n11,-1,1,23\n12,1,1,29\n";

const AnovaRow& row(const Analysis& a, const std::string& source) {
  for (const auto& r : a.anova)
    if (r.source == source) return r;
  FAIL("no ANOVA row " << source);
  throw std::logic_error("unreachable");
}

bool has_row(const Analysis& a, const std::string& source) {
  for (const auto& r : a.anova)
    if (r.source == source) return true;
  return false;
}

Analysis analyze_text(const std::string& csv, AnalysisOptions o) { return analyze(DataTable::parse(csv, "test.csv"), o); }

AnalysisOptions options_for(const std::string& response, ModelOrder order) {
  AnalysisOptions o;
  o.response = response;
  o.order = order;
  return o;
}

}  // namespace

TEST_CASE("the ANOVA of Montgomery's replicated 2^2 has the closed-form sums of squares", "[statistics]") {
  const Analysis a = analyze_text(montgomery_6_1, options_for("yield", ModelOrder::two_factor_interaction));
  const double ms_e = (323.0 - 3500.0 / 12) / 8;
  CHECK(row(a, "Model").ss == Approx(3500.0 / 12));
  CHECK(row(a, "Model").df == 3);
  CHECK(row(a, "A").ss == Approx(2500.0 / 12));
  CHECK(row(a, "B").ss == Approx(900.0 / 12));
  CHECK(row(a, "AB").ss == Approx(100.0 / 12));
  CHECK(*row(a, "A").f == Approx(2500.0 / 12 / ms_e));
  CHECK(*row(a, "A").f == Approx(53.19).margin(0.005));
  CHECK(*row(a, "B").f == Approx(19.15).margin(0.005));
  CHECK(*row(a, "AB").f == Approx(2.13).margin(0.005));
  CHECK(row(a, "Residual").ss == Approx(31.0 + 1.0 / 3));
  CHECK(row(a, "Residual").df == 8);
  CHECK(*row(a, "Residual").ms == Approx(ms_e));
  CHECK_FALSE(row(a, "Residual").f);
  CHECK(row(a, "Cor Total").ss == Approx(323.0));
  CHECK(row(a, "Cor Total").df == 11);
  CHECK_FALSE(row(a, "Cor Total").ms);
  // The model saturates the four design points: the residual is all pure error, no lack of fit to test.
  CHECK_FALSE(has_row(a, "Lack of Fit"));
  CHECK_FALSE(has_row(a, "Pure Error"));
  // A coded coefficient is half of Montgomery's effect A = (a + ab - b - (1)) / 2n = 50/6.
  CHECK(a.coded_model.coefficients(1) == Approx(50.0 / 12));
  CHECK(a.fit.r2 == Approx(3500.0 / 12 / 323));
  CHECK(a.fit.mean == Approx(27.5));
  CHECK(a.fit.cv_percent == Approx(100 * std::sqrt(ms_e) / 27.5));
}

TEST_CASE("a main-effects model of the replicated 2^2 puts the interaction into Lack of Fit", "[statistics]") {
  const Analysis a = analyze_text(montgomery_6_1, options_for("yield", ModelOrder::linear));
  const double ss_pe = 31.0 + 1.0 / 3, ss_lof = 100.0 / 12;
  CHECK(row(a, "Residual").ss == Approx(ss_pe + ss_lof));
  CHECK(row(a, "Residual").df == 9);
  CHECK(row(a, "Lack of Fit").ss == Approx(ss_lof));
  CHECK(row(a, "Lack of Fit").df == 1);
  CHECK(row(a, "Pure Error").ss == Approx(ss_pe));
  CHECK(row(a, "Pure Error").df == 8);
  CHECK(*row(a, "Lack of Fit").f == Approx(ss_lof / (ss_pe / 8)));
  CHECK_FALSE(row(a, "Pure Error").f);
  // F with 2 numerator df has the closed-form tail Q = (1 + 2F/d)^(-d/2).
  const AnovaRow& model = row(a, "Model");
  REQUIRE(model.df == 2);
  CHECK(*model.p == Approx(std::pow(1 + 2 * *model.f / 9, -4.5)).epsilon(1e-9));
  // Rows in Design-Expert's order.
  std::vector<std::string> order;
  for (const auto& r : a.anova) order.push_back(r.source);
  CHECK(order == std::vector<std::string>{"Model", "A", "B", "Residual", "Lack of Fit", "Pure Error", "Cor Total"});
}

TEST_CASE("fit statistics follow their definitions: adjusted R2, PRESS from leverages, adequate precision",
          "[statistics]") {
  const Analysis a = analyze_text(montgomery_6_1, options_for("yield", ModelOrder::linear));
  const auto& d = a.diagnostics;
  const double sst = 323.0, sse = row(a, "Residual").ss;
  CHECK(a.fit.r2_adj == Approx(1 - (sse / 9) / (sst / 11)));
  double press = 0;
  for (Eigen::Index i = 0; i < d.residual.size(); ++i) press += std::pow(d.residual(i) / (1 - d.leverage(i)), 2);
  CHECK(a.fit.press == Approx(press));
  CHECK(a.fit.r2_pred == Approx(1 - press / sst));
  const double range = d.predicted.maxCoeff() - d.predicted.minCoeff();
  CHECK(a.fit.adeq_precision == Approx(range / std::sqrt(3 * (sse / 9) / 12)));
  CHECK(a.fit.std_dev == Approx(std::sqrt(sse / 9)));
}

TEST_CASE("backward elimination removes the insignificant interaction of Montgomery's example", "[statistics]") {
  AnalysisOptions o = options_for("yield", ModelOrder::two_factor_interaction);
  o.reduce = true;
  const Analysis a = analyze_text(montgomery_6_1, o);
  CHECK(a.eliminated == std::vector<std::string>{"AB"});  // p = 0.18 > 0.10
  REQUIRE(a.coded_model.terms.size() == 3);
  CHECK(has_row(a, "Lack of Fit"));
  o.alpha_out = 0.2;  // p(AB) = 0.183 < 0.2: stays
  CHECK(analyze_text(montgomery_6_1, o).eliminated.empty());
}

TEST_CASE("backward elimination keeps a main effect under its interaction only when hierarchy is kept",
          "[statistics]") {
  // y = 10 + 0.02 A + 2 B + 3 AB + noise: A alone is noise (p ~ 0.9) but AB is strong.
  std::ostringstream csv;
  csv << "A,B,y\n";
  const double noise[] = {0.3, -0.2, -0.3, 0.25, -0.3, 0.2, 0.35, -0.25};
  for (int i = 0; i < 8; ++i) {
    const int A = (i % 2) ? 1 : -1, B = (i % 4) >= 2 ? 1 : -1;
    csv << A << ',' << B << ',' << 10 + 0.02 * A + 2 * B + 3 * A * B + noise[i] << '\n';
  }
  AnalysisOptions o = options_for("y", ModelOrder::two_factor_interaction);
  o.reduce = true;
  o.hierarchical = true;
  const Analysis kept = analyze_text(csv.str(), o);
  CHECK(kept.eliminated.empty());
  CHECK(kept.coefficients[1].p > 0.5);  // A is insignificant, yet stays under AB
  o.hierarchical = false;
  const Analysis dropped = analyze_text(csv.str(), o);
  CHECK(dropped.eliminated == std::vector<std::string>{"A"});
  REQUIRE(dropped.coded_model.terms.size() == 3);
  CHECK(term_name(dropped.coded_model.terms[2], dropped.coded_model.factor_names) == "AB");
}

TEST_CASE("Cook's distance, studentized residuals and PRESS agree with refitting without each run",
          "[statistics]") {
  const char* csv =
      "x1,x2,y\n-1,-1,3.1\n1,-1,5.2\n-1,1,4.4\n1,1,8.9\n0,0,5.0\n0,0,5.6\n1.41,0,7.9\n-1.41,0,3.0\n0,1.41,6.8\n0,-1.41,3.9\n";
  const Analysis a = analyze_text(csv, options_for("y", ModelOrder::two_factor_interaction));
  const auto& d = a.diagnostics;
  const Eigen::MatrixXd x = model_matrix(a.coded_model.terms, a.coded_settings);
  const int n = static_cast<int>(x.rows()), p = static_cast<int>(x.cols());
  CHECK(d.leverage.sum() == Approx(p));
  const double sigma2 = row(a, "Residual").ss / (n - p);
  for (int i = 0; i < n; ++i) {
    INFO("run " << i);
    Eigen::MatrixXd xi(n - 1, p);
    Eigen::VectorXd yi(n - 1);
    for (int r = 0, k = 0; r < n; ++r)
      if (r != i) {
        xi.row(k) = x.row(r);
        yi(k++) = a.y(r);
      }
    const LeastSquaresFit without = least_squares(xi, yi, std::vector<std::string>(static_cast<std::size_t>(p), "t"));
    const Eigen::VectorXd db = a.coded_model.coefficients - without.coefficients;
    const double cook = db.dot(x.transpose() * x * db) / (p * sigma2);
    CHECK(d.cooks_distance(i) == Approx(cook).epsilon(1e-8));
    const double deleted_residual = a.y(i) - x.row(i).dot(without.coefficients);
    CHECK(d.residual(i) / (1 - d.leverage(i)) == Approx(deleted_residual).epsilon(1e-9));
    CHECK(d.studentized_external(i) ==
          Approx(d.residual(i) / std::sqrt(without.residual_variance() * (1 - d.leverage(i)))).epsilon(1e-9));
    CHECK(d.studentized_internal(i) == Approx(d.residual(i) / std::sqrt(sigma2 * (1 - d.leverage(i)))));
  }
  // Normal plot: ascending residuals at 100 (i - 0.5) / n.
  for (int k = 0; k < n; ++k) {
    CHECK(d.normal_plot_probability_percent(k) == Approx(100 * (k + 0.5) / n));
    if (k > 0) CHECK(d.normal_plot_residual(k) >= d.normal_plot_residual(k - 1));
    CHECK(d.normal_plot_residual(k) == d.studentized_external(d.normal_plot_run[static_cast<std::size_t>(k)]));
  }
  CHECK(d.normal_plot_z(0) == Approx(-d.normal_plot_z(n - 1)));
  CHECK(d.normal_plot_z(n / 2) > 0);
}

TEST_CASE("the actual-units model is the coded model rewritten, for any term list", "[statistics]") {
  const std::vector<Factor> factors{{"A", 0.16, 0.48}, {"B", 0.45, 0.65}, {"C", 10, 30}};
  PolynomialModel coded;
  coded.factor_names = {"A", "B", "C"};
  // Not hierarchical on purpose: B^2 C and A^3 without their parents.
  coded.terms = parse_terms("A,B^2C,A^3,AC", coded.factor_names);
  coded.coefficients = Eigen::Vector<double, 5>(1.5, -2.0, 0.7, 3.1, -0.4);
  const PolynomialModel actual = to_actual_units(coded, factors);
  CHECK(actual.terms.size() > coded.terms.size());  // the expansion creates the missing lower terms
  for (std::size_t t = 0; t < coded.terms.size(); ++t) CHECK(actual.terms[t] == coded.terms[t]);
  Eigen::MatrixXd points(20, 3);
  points.setRandom();
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    Eigen::VectorXd xc = 1.7 * points.row(i).transpose();
    Eigen::VectorXd xa(3);
    for (int f = 0; f < 3; ++f) xa(f) = factors[static_cast<std::size_t>(f)].to_actual(xc(f));
    CHECK(actual.predict(xa) == Approx(coded.predict(xc)).epsilon(1e-11));
  }
  // A pure linear term maps to slope / half_range and a shifted intercept.
  PolynomialModel line{{"A"}, parse_terms("A", {"A"}), Eigen::Vector2d(2.0, 0.8)};
  const PolynomialModel line_actual = to_actual_units(line, {factors[0]});
  CHECK(line_actual.coefficients(1) == Approx(0.8 / 0.16));
  CHECK(line_actual.coefficients(0) == Approx(2.0 - 0.8 * 0.32 / 0.16));
}

TEST_CASE("canonical analysis finds the stationary point and nature of a known quadratic", "[statistics]") {
  // y = 5 + (x - s)' M (x - s) with M = diag(2, -1) rotated by 30 degrees: a saddle at s.
  const double c = std::cos(M_PI / 6), s = std::sin(M_PI / 6);
  Eigen::Matrix2d rotation;
  rotation << c, -s, s, c;
  const Eigen::Matrix2d m = rotation * Eigen::Vector2d(2, -1).asDiagonal() * rotation.transpose();
  const Eigen::Vector2d centre(0.3, -0.7);
  const Eigen::Vector2d b = -2 * m * centre;
  PolynomialModel model{{"A", "B"}, standard_terms(2, ModelOrder::quadratic), Eigen::VectorXd(6)};
  model.coefficients << 5 + centre.dot(m * centre), b(0), b(1), 2 * m(0, 1), m(0, 0), m(1, 1);
  const std::vector<Factor> factors{{"A", 0, 10}, {"B", 1, 2}};
  CanonicalAnalysis can = canonical_analysis(model, factors);
  REQUIRE(can.available);
  CHECK((can.stationary_coded - centre).norm() < 1e-12);
  CHECK(can.stationary_response == Approx(5.0));
  CHECK(can.eigenvalues(0) == Approx(-1.0));
  CHECK(can.eigenvalues(1) == Approx(2.0));
  CHECK(std::abs(can.eigenvectors.col(1).dot(rotation.col(0))) == Approx(1.0));
  CHECK(can.nature == "saddle");
  CHECK(can.stationary_actual(0) == Approx(5 + 0.3 * 5));
  model.coefficients.tail(3) << 0, 2, 1;  // B = diag(2, 1)
  CHECK(canonical_analysis(model, factors).nature == "minimum");
  model.coefficients.tail(3) *= -1;
  CHECK(canonical_analysis(model, factors).nature == "maximum");
  model.coefficients(4) = 0;
  CHECK_FALSE(canonical_analysis(model, factors).available);  // a ridge along A
  PolynomialModel cubic{{"A", "B"}, standard_terms(2, ModelOrder::cubic), Eigen::VectorXd::Ones(10)};
  CHECK_FALSE(canonical_analysis(cubic, factors).available);
}
