#include <catch2/catch.hpp>

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "calibration/optimize/optimizer.hpp"
#include "calibration/table/data_table.hpp"
#include "data/embedded.hpp"

using namespace calbench::calibration;

namespace {
ResponseGoal make_goal(Goal g, double lower, double upper, double target = 0) {
  ResponseGoal out;
  out.name = "Y";
  out.goal = g;
  out.lower = lower;
  out.upper = upper;
  out.target = target;
  return out;
}

std::vector<Factor> unit_factors(int k) {
  std::vector<Factor> f;
  for (int i = 0; i < k; ++i) f.push_back({"X" + std::to_string(i + 1), -1, 1});
  return f;
}

DesirabilityProblem plain(int k, ResponseFunction f, ResponseGoal g) {
  DesirabilityProblem p;
  p.factors = unit_factors(k);
  p.set_factorial_box();
  p.responses = {std::move(f)};
  p.goals = {std::move(g)};
  return p;
}

// The paper's eq. (10) in actual units, read from data/cotton_stalk/paper.toml [eq10].
struct Paper {
  PolynomialModel eq10;
  std::vector<Factor> coding;  ///< Table 1 ranges (the factorial levels of Table 2)
  std::vector<Factor> bounds;  ///< eq. (11)
  double target = 0;
  Eigen::Vector3d optimum;     ///< section 3.2
};

Paper read_paper() {
  const toml::table t = toml::parse(std::string(calbench::data::require_embedded_file("cotton_stalk/paper.toml")));
  Paper p;
  p.eq10.factor_names = {"X1", "X2", "X3"};
  p.eq10.terms = standard_terms(3, ModelOrder::quadratic);
  const char* keys[] = {"intercept", "X1", "X2", "X3", "X1X2", "X1X3", "X2X3", "X1sq", "X2sq", "X3sq"};
  p.eq10.coefficients.resize(10);
  for (int i = 0; i < 10; ++i) {
    const auto v = t["eq10"][keys[i]].value<double>();
    REQUIRE(v);
    p.eq10.coefficients(i) = *v;
  }
  // standard_terms' order must be the keys' order for the coefficients above to mean anything.
  REQUIRE(term_name(p.eq10.terms[4], p.eq10.factor_names) == "X1X2");
  REQUIRE(term_name(p.eq10.terms[9], p.eq10.factor_names) == "X3^2");
  const char* ranges[] = {"stalk_stalk_restitution_range", "stalk_stalk_static_friction_range",
                          "stalk_stalk_rolling_friction_range"};
  for (int i = 0; i < 3; ++i) {
    const std::string name = "X" + std::to_string(i + 1);
    const auto* range = t["table1"][ranges[i]].as_array();
    const auto* bound = t["eq11"][name + "_bounds"].as_array();
    REQUIRE(range);
    REQUIRE(bound);
    p.coding.push_back({name, *range->get(0)->value<double>(), *range->get(1)->value<double>()});
    p.bounds.push_back({name, *bound->get(0)->value<double>(), *bound->get(1)->value<double>()});
    p.optimum(i) = *t["optimum"][name].value<double>();
  }
  p.target = *t["eq11"]["target_deg"].value<double>();
  return p;
}

// Design-Expert's default limits for a target: the smallest and largest observed response.
std::pair<double, double> table3_range() {
  const auto table = DataTable::parse(calbench::data::require_embedded_file("cotton_stalk/table3_ccd.csv"),
                                      "cotton_stalk/table3_ccd.csv");
  const Eigen::VectorXd y = table.numeric_column("Y");
  return {y.minCoeff(), y.maxCoeff()};
}

DesirabilityProblem paper_problem(const Paper& paper) {
  const auto [low, high] = table3_range();
  DesirabilityProblem p;
  p.factors = paper.coding;
  p.set_actual_bounds(paper.bounds);
  p.responses = {actual_response(paper.eq10, paper.coding)};
  ResponseGoal g = make_goal(Goal::target, low, high, paper.target);
  g.name = "repose_angle_deg";
  p.goals = {g};
  return p;
}
}  // namespace

TEST_CASE("a unique interior maximum is found as one solution, not a surface", "[unit]") {
  const auto f = [](const Eigen::VectorXd& x) {
    return 10 - std::pow(x(0) - 0.3, 2) - 2 * std::pow(x(1) + 0.2, 2);
  };
  const auto p = plain(2, f, make_goal(Goal::maximize, 0, 10));
  const auto r = optimize_desirability(p, {});
  REQUIRE(!r.solutions.empty());
  CHECK(r.solutions[0].coded(0) == Approx(0.3).margin(1e-4));
  CHECK(r.solutions[0].coded(1) == Approx(-0.2).margin(1e-4));
  CHECK(r.solutions[0].desirability == Approx(1.0).margin(1e-7));
  CHECK(r.solutions[0].starts == r.starts);
  CHECK(r.solutions.size() == 1);
  CHECK_FALSE(r.optimal_set.is_surface);
  CHECK(r.optimal_set.dimension == 0);
}

TEST_CASE("two separate optima of a target are returned as two ranked distinct solutions", "[unit]") {
  // y = x^2 meets the target 0.25 at x = -0.5 and x = +0.5: two points, not one, and no surface.
  const auto f = [](const Eigen::VectorXd& x) { return x(0) * x(0); };
  const auto p = plain(1, f, make_goal(Goal::target, 0, 1, 0.25));
  const auto r = optimize_desirability(p, {16, 3});
  REQUIRE(r.solutions.size() == 2);
  for (const auto& s : r.solutions) {
    CHECK(std::abs(s.coded(0)) == Approx(0.5).margin(1e-5));
    CHECK(s.desirability > 0.9999);
  }
  CHECK(r.solutions[0].coded(0) * r.solutions[1].coded(0) < 0);
  CHECK(r.solutions[0].starts + r.solutions[1].starts == 16);
  CHECK_FALSE(r.optimal_set.is_surface);
  CHECK(r.optimal_set.dimension == 0);
  CHECK(r.optimal_set.near_optimal_solutions == 2);
}

TEST_CASE("the search stays inside the bounds and stops on the active ones", "[unit]") {
  const auto f = [](const Eigen::VectorXd& x) { return x(0) + x(1); };
  auto p = plain(2, f, make_goal(Goal::maximize, -2, 5));
  p.upper = Eigen::Vector2d(0.7, 0.4);
  p.lower = Eigen::Vector2d(-0.5, -1.0);
  const auto r = optimize_desirability(p, {});
  CHECK(r.solutions[0].coded(0) == Approx(0.7).margin(1e-6));
  CHECK(r.solutions[0].coded(1) == Approx(0.4).margin(1e-6));
  CHECK(r.solutions[0].desirability == Approx((1.1 + 2) / 7).margin(1e-6));
  CHECK(r.optimal_set.dimension == 0);
  CHECK_FALSE(r.optimal_set.is_surface);
}

TEST_CASE("starts where every response is outside its limits still reach the feasible region", "[unit]") {
  // D = 0 except for 0.85 < x1 < 0.95: the penalty on the limits leads the simplex there. The
  // optimum is the line x1 = 0.9 across the whole x2 range: a 1-D set.
  const auto f = [](const Eigen::VectorXd& x) { return x(0); };
  const auto p = plain(2, f, make_goal(Goal::target, 0.85, 0.95, 0.9));
  const auto r = optimize_desirability(p, {32, 5});
  CHECK(r.solutions[0].desirability > 0.9999);
  CHECK(r.solutions[0].coded(0) == Approx(0.9).margin(1e-4));
  CHECK(r.optimal_set.is_surface);
  CHECK(r.optimal_set.dimension == 1);
  CHECK(r.optimal_set.coded_min(1) < -0.999);
  CHECK(r.optimal_set.coded_max(1) > 0.999);
  CHECK(r.optimal_set.coded_min(0) > 0.85);
  CHECK(r.optimal_set.coded_max(0) < 0.95);
}

TEST_CASE("the same seed gives the same solutions and another seed other end points", "[unit]") {
  const Paper paper = read_paper();
  const auto p = paper_problem(paper);
  const auto a = optimize_desirability(p, {24, 11});
  const auto b = optimize_desirability(p, {24, 11});
  const auto c = optimize_desirability(p, {24, 12});
  REQUIRE(a.solutions.size() == b.solutions.size());
  for (std::size_t i = 0; i < a.solutions.size(); ++i) CHECK(a.solutions[i].coded == b.solutions[i].coded);
  CHECK(a.solutions[0].coded != c.solutions[0].coded);
}

TEST_CASE("eq. (10) meets the paper's 26.45 deg on a 2-D surface inside the bounds of eq. (11)", "[physics]") {
  const Paper paper = read_paper();
  const auto p = paper_problem(paper);
  const auto r = optimize_desirability(p, {64, 2026});

  // Several distinct solutions, each predicting the target, each inside the bounds.
  REQUIRE(r.solutions.size() >= 10);
  int at_target = 0;
  for (const auto& s : r.solutions) {
    for (int i = 0; i < 3; ++i) {
      CHECK(s.actual(i) >= paper.bounds[i].low - 1e-12);
      CHECK(s.actual(i) <= paper.bounds[i].high + 1e-12);
    }
    if (s.desirability > 0.999) {
      ++at_target;
      CHECK(s.predicted(0) == Approx(paper.target).margin(0.01));
    }
  }
  CHECK(at_target >= 10);
  for (std::size_t a = 0; a < r.solutions.size(); ++a)
    for (std::size_t b = a + 1; b < r.solutions.size(); ++b)
      CHECK((r.solutions[a].coded - r.solutions[b].coded).norm() > 0.02);

  // One target, three factors: a surface of dimension 2.
  const auto& set = r.optimal_set;
  CHECK(set.is_surface);
  CHECK(set.dimension == 2);
  CHECK(set.threshold == Approx(0.99 * r.solutions[0].desirability));

  // Its width, against the exact surface: for each grid point of the other two factors, solve
  // eq. (10) = 26.45 (a quadratic) for the third and keep the roots inside the bounds.
  const auto& c = paper.eq10.coefficients;
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3, l = (i + 2) % 3;
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    const int n = 200;
    for (int a = 0; a <= n; ++a)
      for (int b = 0; b <= n; ++b) {
        Eigen::Vector3d x;
        x(j) = paper.bounds[j].low + a * (paper.bounds[j].high - paper.bounds[j].low) / n;
        x(l) = paper.bounds[l].low + b * (paper.bounds[l].high - paper.bounds[l].low) / n;
        // y as a quadratic in x_i: A x_i^2 + B x_i + C, read from the model by three evaluations.
        auto y_at = [&](double xi) {
          Eigen::Vector3d z = x;
          z(i) = xi;
          return paper.eq10.predict(Eigen::VectorXd(z)) - paper.target;
        };
        const double y0 = y_at(0), y1 = y_at(1), ym = y_at(-1);
        const double A = (y1 + ym) / 2 - y0, B = (y1 - ym) / 2, C = y0;
        const double disc = B * B - 4 * A * C;
        if (disc < 0) continue;
        for (double root : {(-B + std::sqrt(disc)) / (2 * A), (-B - std::sqrt(disc)) / (2 * A)})
          if (root >= paper.bounds[i].low && root <= paper.bounds[i].high) {
            lo = std::min(lo, root);
            hi = std::max(hi, root);
          }
      }
    (void)c;
    const double width = paper.bounds[i].high - paper.bounds[i].low;
    INFO("factor X" << i + 1 << ": exact surface spans [" << lo << ", " << hi << "], reported ["
                    << set.actual_min(i) << ", " << set.actual_max(i) << "]");
    CHECK(set.actual_min(i) >= paper.bounds[i].low - 1e-12);
    CHECK(set.actual_max(i) <= paper.bounds[i].high + 1e-12);
    // The reported D >= 0.99 range covers the exact surface's range (to 1 % of the width) and
    // exceeds it by no more than the thin D >= 0.99 band around the surface allows (3 %).
    CHECK(set.actual_min(i) <= lo + 0.01 * width);
    CHECK(set.actual_max(i) >= hi - 0.01 * width);
    CHECK(set.actual_min(i) >= lo - 0.03 * width);
    CHECK(set.actual_max(i) <= hi + 0.03 * width);
    // A real surface: it spans a good part of each factor's range, not a point.
    CHECK(hi - lo > 0.3 * width);
  }

  // The reported lower end of X3 is the lowest X3 of the D >= 0.99 band itself: by bisection on X3,
  // with the range of eq. (10) over a 301 x 301 grid of (X1, X2) at each X3 (a continuous function
  // on a connected set takes every value between its extremes, so the band is reached iff the
  // range overlaps it).
  {
    const auto& g = p.goals[0];
    const double band_low = g.target - 0.01 * (g.target - g.lower), band_high = g.target + 0.01 * (g.upper - g.target);
    auto reaches_band = [&](double x3) {
      double lo = std::numeric_limits<double>::infinity(), hi = -lo;
      for (int a = 0; a <= 300; ++a)
        for (int b = 0; b <= 300; ++b) {
          const double y = paper.eq10.predict(Eigen::VectorXd(
              Eigen::Vector3d(0.16 + 0.32 * a / 300, 0.45 + 0.20 * b / 300, x3)));
          lo = std::min(lo, y);
          hi = std::max(hi, y);
        }
      return hi >= band_low && lo <= band_high;
    };
    double below = paper.bounds[2].low, above = paper.bounds[2].high;
    REQUIRE_FALSE(reaches_band(below));
    REQUIRE(reaches_band(above));
    for (int it = 0; it < 14; ++it) {
      const double mid = 0.5 * (below + above);
      (reaches_band(mid) ? above : below) = mid;
    }
    CHECK(set.actual_min(2) == Approx(above).margin(2e-4));
  }

  // The paper's calibrated point lies on (in the D >= 0.99 band of) the surface.
  const Solution paper_point = evaluate(p, Eigen::Vector3d(p.factors[0].to_coded(paper.optimum(0)),
                                                          p.factors[1].to_coded(paper.optimum(1)),
                                                          p.factors[2].to_coded(paper.optimum(2))));
  CHECK(paper_point.predicted(0) == Approx(26.461087).margin(1e-6));
  CHECK(paper_point.desirability > 0.99);
  for (int i = 0; i < 3; ++i) {
    CHECK(paper.optimum(i) >= set.actual_min(i));
    CHECK(paper.optimum(i) <= set.actual_max(i));
  }
}

TEST_CASE("equally desirable solutions are ranked nearest the centre of the box first", "[unit]") {
  // y = x1 + x2 = 0.5 holds on a line; every end point has D = 1 (to the simplex's precision).
  const auto f = [](const Eigen::VectorXd& x) { return x(0) + x(1); };
  const auto p = plain(2, f, make_goal(Goal::target, -2, 2, 0.5));
  const auto r = optimize_desirability(p, {32, 9});
  REQUIRE(r.solutions.size() >= 5);
  for (std::size_t i = 0; i + 1 < r.solutions.size(); ++i) {
    REQUIRE(r.solutions[i].desirability > 1 - 1e-6);
    CHECK(r.solutions[i].coded.norm() <= r.solutions[i + 1].coded.norm());
  }
  CHECK(r.optimal_set.dimension == 1);
}

TEST_CASE("the width of the eq. (10) surface does not depend on the seed or the number of starts", "[unit]") {
  // The ranges come from searching each factor's extremes on the D >= 0.99 set, so they are a
  // property of the model, not of where the starts happened to fall.
  const Paper paper = read_paper();
  const auto p = paper_problem(paper);
  const auto reference = optimize_desirability(p, {64, 2026}).optimal_set;
  for (const auto& [starts, seed] : std::vector<std::pair<int, std::uint64_t>>{{16, 1}, {32, 77}, {128, 5}}) {
    const auto set = optimize_desirability(p, {starts, seed}).optimal_set;
    INFO(starts << " starts, seed " << seed);
    CHECK(set.dimension == 2);
    for (int i = 0; i < 3; ++i) {
      CHECK(set.coded_min(i) == Approx(reference.coded_min(i)).margin(0.005));
      CHECK(set.coded_max(i) == Approx(reference.coded_max(i)).margin(0.005));
    }
  }
  // Without the extreme search, 16 starts see only part of the surface.
  OptimizerOptions sample_only{16, 1};
  sample_only.refine_extent = false;
  const auto sampled = optimize_desirability(p, sample_only).optimal_set;
  double narrower = 0;
  for (int i = 0; i < 3; ++i)
    narrower += (reference.coded_max(i) - reference.coded_min(i)) - (sampled.coded_max(i) - sampled.coded_min(i));
  CHECK(narrower > 0.05);
}

TEST_CASE("when no setting reaches D > 0 the closest one to the limits is reported, not a surface", "[unit]") {
  // y = x1 in [-1, 1] never reaches the limits [99, 101]; the search follows the distance to them.
  const auto f = [](const Eigen::VectorXd& x) { return x(0); };
  const auto p = plain(2, f, make_goal(Goal::target, 99, 101, 100));
  const auto r = optimize_desirability(p, {8, 1});
  CHECK(r.solutions[0].desirability == 0.0);
  CHECK(r.solutions[0].coded(0) == Approx(1.0).margin(1e-6));
  CHECK(r.optimal_set.near_optimal_starts == 0);
  CHECK_FALSE(r.optimal_set.is_surface);
  CHECK(r.optimal_set.dimension == 0);
}
