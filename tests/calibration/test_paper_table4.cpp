// Table 4 and equation (10) of the paper (data/cotton_stalk/paper.toml names the source),
// reproduced from Table 3 by calbench's own regression: every printed number is read from the data
// files and compared to its printed digits, i.e. |computed - printed| <= half a unit of the last
// printed decimal.
#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <stdexcept>
#include <sstream>
#include <string>
#include <toml++/toml.h>

#include "calibration/rsm/analysis.hpp"
#include "calibration/rsm/response_curves.hpp"

using namespace calbench::calibration;

namespace {

const std::string data_dir = std::string(CALBENCH_SOURCE_DIR) + "/data/cotton_stalk/";

int printed_decimals(const std::string& text) {
  const auto dot = text.find('.');
  return dot == std::string::npos ? 0 : static_cast<int>(text.size() - dot - 1);
}

// True if `value` rounds to the printed text.
bool matches_printed(double value, const std::string& printed) {
  double p = 0;
  REQUIRE(parse_number(printed, p));
  return std::abs(value - p) <= 0.5 * std::pow(10.0, -printed_decimals(printed)) * (1 + 1e-9);
}

// The raw text of a TOML value, to know how many digits were printed (2.60 has two).
std::string toml_text(const toml::node& node, const std::vector<std::string>& lines) {
  const auto& region = node.source();
  REQUIRE(region.begin.line == region.end.line);
  const std::string& line = lines.at(region.begin.line - 1);
  return line.substr(region.begin.column - 1, region.end.column - region.begin.column);
}

std::vector<std::string> file_lines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

Analysis paper_analysis() {
  AnalysisOptions options;
  options.response = "Y";
  options.ranges = parse_factors("X1=0.16:0.48,X2=0.45:0.65,X3=0.10:0.20");
  options.coded_input = true;
  options.snap_alpha = std::pow(8.0, 0.25);
  return analyze(DataTable::read(data_dir + "table3_ccd.csv"), options);
}

const AnovaRow& row_named(const Analysis& a, const std::string& source) {
  for (const auto& r : a.anova)
    if (r.source == source) return r;
  FAIL("no ANOVA row " << source);
  throw std::logic_error("unreachable");
}

}  // namespace

TEST_CASE("the full quadratic of Table 3 reproduces every number of Table 4", "[statistics]") {
  const Analysis a = paper_analysis();
  CHECK(a.snapped_values == 6);
  REQUIRE(a.factors.size() == 3);
  CHECK(a.factors[0].name == "X1");

  const DataTable table4 = DataTable::read(data_dir + "table4_anova.csv");
  REQUIRE(table4.rows() == a.anova.size());
  for (std::size_t r = 0; r < table4.rows(); ++r) {
    const std::string source = table4.cell(r, table4.column_index("source"));
    INFO("Table 4 row " << source);
    const AnovaRow& row = row_named(a, source);
    CHECK(a.anova[r].source == source);  // Design-Expert's row order
    CHECK(matches_printed(row.ss, table4.cell(r, table4.column_index("ss"))));
    CHECK(std::to_string(row.df) == table4.cell(r, table4.column_index("df")));
    const std::string ms = table4.cell(r, table4.column_index("ms"));
    const std::string f = table4.cell(r, table4.column_index("f"));
    const std::string p = table4.cell(r, table4.column_index("p"));
    const std::string p_printed = table4.cell(r, table4.column_index("p_printed"));
    if (ms.empty()) {
      CHECK_FALSE(row.ms);
    } else {
      REQUIRE(row.ms);
      CHECK(matches_printed(*row.ms, ms));
    }
    if (f.empty()) {
      CHECK_FALSE(row.f);
    } else {
      REQUIRE(row.f);
      CHECK(matches_printed(*row.f, f));
    }
    if (!p.empty()) {
      REQUIRE(row.p);
      CHECK(matches_printed(*row.p, p));
    } else if (p_printed.rfind("<", 0) == 0) {
      REQUIRE(row.p);
      double bound = 0;
      REQUIRE(parse_number(p_printed.substr(1), bound));
      CHECK(*row.p < bound);
    } else {
      CHECK_FALSE(row.p);
    }
  }
}

TEST_CASE("the fit statistics under Table 4 are reproduced to their printed digits", "[statistics]") {
  const Analysis a = paper_analysis();
  const std::string path = data_dir + "paper.toml";
  const auto lines = file_lines(path);
  const toml::table paper = toml::parse_file(path);
  const toml::table& fit = *paper["table4_fit"].as_table();
  const std::vector<std::pair<std::string, double>> computed{{"r2", a.fit.r2},
                                                            {"r2_adj", a.fit.r2_adj},
                                                            {"r2_pred", a.fit.r2_pred},
                                                            {"cv_percent", a.fit.cv_percent},
                                                            {"adeq_precision", a.fit.adeq_precision}};
  REQUIRE(fit.size() == computed.size());
  for (const auto& [key, value] : computed) {
    INFO(key << " computed " << value);
    REQUIRE(fit.contains(key));
    CHECK(matches_printed(value, toml_text(*fit.get(key), lines)));
  }
}

TEST_CASE("equation (10) is the coded model expanded into actual units", "[statistics]") {
  const Analysis a = paper_analysis();
  const std::string path = data_dir + "paper.toml";
  const auto lines = file_lines(path);
  const toml::table paper = toml::parse_file(path);
  const toml::table& eq10 = *paper["eq10"].as_table();
  REQUIRE(eq10.size() == a.actual_model.terms.size());
  for (std::size_t t = 0; t < a.actual_model.terms.size(); ++t) {
    std::string key = term_name(a.actual_model.terms[t], a.actual_model.factor_names);
    if (key == "Intercept") key = "intercept";
    if (key.size() > 2 && key.substr(key.size() - 2) == "^2") key = key.substr(0, key.size() - 2) + "sq";
    INFO("term " << key << " computed " << a.actual_model.coefficients(static_cast<Eigen::Index>(t)));
    REQUIRE(eq10.contains(key));
    CHECK(matches_printed(a.actual_model.coefficients(static_cast<Eigen::Index>(t)), toml_text(*eq10.get(key), lines)));
  }
}

TEST_CASE("the model predicts 26.46 deg at the paper's optimum, within 0.01 of the 26.45 target", "[statistics]") {
  const Analysis a = paper_analysis();
  const toml::table paper = toml::parse_file(data_dir + "paper.toml");
  const Eigen::Vector3d optimum(paper["optimum"]["X1"].value<double>().value(),
                                paper["optimum"]["X2"].value<double>().value(),
                                paper["optimum"]["X3"].value<double>().value());
  const double y = a.actual_model.predict(Eigen::VectorXd(optimum));
  CHECK(y == Approx(26.46).margin(0.005));  // the lead's independent numpy evaluation of the fitted model
  CHECK(std::abs(y - paper["eq11"]["target_deg"].value<double>().value()) < 0.015);
  // The same point through the coded model: both forms are one function.
  Eigen::VectorXd coded(3);
  for (int f = 0; f < 3; ++f) coded(f) = a.factors[static_cast<std::size_t>(f)].to_coded(optimum(f));
  CHECK(a.coded_model.predict(coded) == Approx(y).epsilon(1e-12));
}

// Finding: the paper puts the minimum of the X1 curve at coded -0.899; the fitted model (and the
// printed eq. (10) alike: dY/dX1 = 0 at X1 = 0.1781, coded -0.887) has it at -0.888. The curve is
// so flat there (b11 = 0.54) that the two differ by 7e-5 deg, below the printed 24.94, so the
// paper most likely read a plotted grid. The test pins our analytic minimum, and checks the
// paper's location and value against the curve rather than widening a tolerance.
TEST_CASE("the single-factor X1 curve of Figure 9 has the paper's minimum value, near the paper's location",
          "[statistics]") {
  const Analysis a = paper_analysis();
  const toml::table paper = toml::parse_file(data_dir + "paper.toml");
  const double x_paper = paper["figure9"]["X1_coded_at_minimum"].value<double>().value();
  const double y_paper = paper["figure9"]["minimum_deg"].value<double>().value();
  const ResponseCurve curve = single_factor_curve(a.coded_model, a.factors, 0, -1.68, 1.68, 3361);  // step 0.001
  Eigen::Index at = 0;
  const double lowest = curve.response.minCoeff(&at);
  const double b1 = a.coded_model.coefficients(1), b11 = a.coded_model.coefficients(7);
  REQUIRE(term_name(a.coded_model.terms[7], a.coded_model.factor_names) == "X1^2");
  CHECK(curve.coded(at) == Approx(-b1 / (2 * b11)).margin(0.0005));
  CHECK(lowest == Approx(y_paper).margin(0.005));
  CHECK(std::abs(curve.coded(at) - x_paper) < 0.02);
  Eigen::VectorXd at_paper = Eigen::VectorXd::Zero(3);
  at_paper(0) = x_paper;
  CHECK(a.coded_model.predict(at_paper) - lowest < 1e-3);
  CHECK(curve.actual(0) == Approx(0.32 - 1.68 * 0.16));
  CHECK(curve.response(0) == Approx(a.coded_model.predict(Eigen::VectorXd(Eigen::Vector3d(-1.68, 0, 0)))));
}

TEST_CASE("canonical analysis of the paper's model agrees with its Hessian at the stationary point", "[statistics]") {
  const Analysis a = paper_analysis();
  REQUIRE(a.canonical.available);
  // At the stationary point the gradient vanishes and the response is the stated one.
  CHECK(a.coded_model.gradient(a.canonical.stationary_coded).norm() < 1e-9);
  CHECK(a.coded_model.predict(a.canonical.stationary_coded) == Approx(a.canonical.stationary_response));
  // The eigenvalues are those of half the Hessian.
  const Eigen::MatrixXd half_hessian = 0.5 * a.coded_model.hessian(a.canonical.stationary_coded);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(half_hessian);
  CHECK((eigen.eigenvalues() - a.canonical.eigenvalues).norm() < 1e-9);
  const bool all_positive = a.canonical.eigenvalues.minCoeff() > 0;
  CHECK(a.canonical.nature == (all_positive ? "minimum" : "saddle"));
}

namespace {
// True if the sequence falls to an interior minimum and rises after it.
bool falls_then_rises(const Eigen::VectorXd& v) {
  Eigen::Index at = 0;
  v.minCoeff(&at);
  if (at == 0 || at == v.size() - 1) return false;
  for (Eigen::Index i = 1; i <= at; ++i)
    if (v(i) >= v(i - 1)) return false;
  for (Eigen::Index i = at + 1; i < v.size(); ++i)
    if (v(i) <= v(i - 1)) return false;
  return true;
}
bool rises(const Eigen::VectorXd& v) {
  for (Eigen::Index i = 1; i < v.size(); ++i)
    if (v(i) <= v(i - 1)) return false;
  return true;
}
}  // namespace

// Section 3.1.2 describes Figures 9 and 10 in words; each statement is checked on the model's
// curves over the printed axial range -1.68..1.68.
// Finding: the paper says the X3 curve "gradually increases"; the model's has a shallow minimum at
// coded -1.46, 0.04 deg below its value at -1.68, too little to see on the figure.
TEST_CASE("the single-factor curves and two-factor surfaces have the shapes section 3.1.2 describes",
          "[statistics]") {
  const Analysis a = paper_analysis();
  const int points = 337;  // step 0.01
  CHECK(falls_then_rises(single_factor_curve(a.coded_model, a.factors, 0, -1.68, 1.68, points).response));
  CHECK(falls_then_rises(single_factor_curve(a.coded_model, a.factors, 1, -1.68, 1.68, points).response));
  const ResponseCurve x3 = single_factor_curve(a.coded_model, a.factors, 2, -1.68, 1.68, points);
  Eigen::Index at = 0;
  const double lowest = x3.response.minCoeff(&at);
  CHECK(x3.coded(at) == Approx(-2.26981 / (2 * 0.779066)).margin(0.006));
  CHECK(x3.response(0) - lowest < 0.05);
  CHECK(rises(x3.response.tail(points - at)));

  // Figure 10a (X3 at centre) and 10b (X2 at centre): along the second factor, at X1 = -1.68 the
  // angle falls then rises; at X1 = +1.68 it rises throughout ("sharply").
  for (int second : {1, 2}) {
    INFO("X1 with X" << second + 1);
    const ResponseGrid grid = two_factor_grid(a.coded_model, a.factors, 0, second, -1.68, 1.68, points);
    CHECK(grid.x_coded(0) == -1.68);
    CHECK(falls_then_rises(grid.response.row(0).transpose()));
    CHECK(rises(grid.response.row(points - 1).transpose()));
    // "Sharply": steeper than the same factor's single-factor curve (X1 at its centre).
    const ResponseCurve alone = single_factor_curve(a.coded_model, a.factors, second, -1.68, 1.68, points);
    const double rise_at_high_x1 = grid.response(points - 1, points - 1) - grid.response(points - 1, 0);
    CHECK(rise_at_high_x1 > alone.response(points - 1) - alone.response(0));
    // The grid is the model with the remaining factor at its centre.
    Eigen::VectorXd x = Eigen::VectorXd::Zero(3);
    x(0) = grid.x_coded(10);
    x(second) = grid.y_coded(20);
    CHECK(grid.response(10, 20) == Approx(a.coded_model.predict(x)).epsilon(1e-13));
    CHECK(grid.y_actual(0) == Approx(a.factors[static_cast<std::size_t>(second)].to_actual(-1.68)));
  }
}

// paper.toml [[notes]]: the text says insignificant terms were eliminated, yet eq. (10) keeps X2X3.
TEST_CASE("backward elimination of the paper's model removes X2X3 alone, the term eq. (10) keeps", "[statistics]") {
  AnalysisOptions options;
  options.response = "Y";
  options.snap_alpha = std::pow(8.0, 0.25);
  options.reduce = true;
  const Analysis reduced = analyze(DataTable::read(data_dir + "table3_ccd.csv"), options);
  CHECK(reduced.eliminated == std::vector<std::string>{"X2X3"});
  for (const auto& c : reduced.coefficients)
    if (c.term != "Intercept") CHECK(c.p < options.alpha_out);
  // Removing an orthogonal column leaves the others' estimates unchanged.
  const Analysis full = paper_analysis();
  CHECK(reduced.coded_model.coefficients(1) == Approx(full.coded_model.coefficients(1)).epsilon(1e-12));
}
