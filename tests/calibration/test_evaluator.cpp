// The evaluator interface and the analytic evaluators, and the study (design, fit, optimum) run on
// them: every answer here is known in closed form.
#include <catch2/catch.hpp>

#include <cmath>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "calibration/design/central_composite.hpp"
#include "calibration/evaluate/analytic.hpp"
#include "calibration/evaluate/discrepancy.hpp"
#include "calibration/evaluate/evaluator.hpp"
#include "calibration/study/study.hpp"

using namespace calbench::calibration;

namespace {

// y = c + b'x + x'Ax over three parameters in their own units, with a maximum at x_s inside the
// factorial box of factors() (A negative definite, with cross terms).
const std::vector<double> stationary{0.35, 18.0, 1.5};

QuadraticResponse known_quadratic() {
  QuadraticResponse f;
  f.quadratic.resize(3, 3);
  f.quadratic << -40.0, 0.5, 1.0,
                  0.5, -0.02, 0.01,
                  1.0, 0.01, -0.6;
  const Eigen::Vector3d xs(stationary[0], stationary[1], stationary[2]);
  f.linear = -2.0 * f.quadratic * xs;  // then the stationary point is xs
  f.constant = 30.0 - f.linear.dot(xs) - xs.dot(f.quadratic * xs);  // and y(xs) = 30
  return f;
}

std::vector<Factor> factors() { return {{"X1", 0.2, 0.6}, {"X2", 10.0, 30.0}, {"X3", -1.0, 3.0}}; }

Design ccd() {
  CentralCompositeOptions o;
  o.center_points = 6;
  return central_composite(factors(), o);
}

// The coefficient of the term with these powers in a model.
double coefficient(const PolynomialModel& m, std::vector<int> powers) {
  for (std::size_t t = 0; t < m.terms.size(); ++t)
    if (m.terms[t].powers == powers) return m.coefficients(static_cast<Eigen::Index>(t));
  FAIL("no such term");
  return 0;
}

StudyModel quadratic_model(std::optional<double> target = std::nullopt) {
  StudyModel m;
  m.source = "analytic";
  m.response = "y";
  m.factors = factors();
  m.target = target;
  return m;
}

Eigen::VectorXd vec(const std::vector<double>& v) {
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

// Counts evaluations, for the batch tests.
class CountingEvaluator : public Evaluator {
 public:
  std::vector<std::string> parameters() const override { return {"a"}; }
  std::vector<std::string> quantities() const override { return {"y"}; }
  Evaluation evaluate(const Point& p) override {
    ++calls;
    Evaluation e;
    e.status = EvaluationStatus::done;
    e.quantities.push_back(Quantity::of_samples("y", {p.values.at(0)}));
    return e;
  }
  int calls = 0;
};

}  // namespace

TEST_CASE("a quantity of samples has their mean, sample sd and n, and an evaluation finds it by name", "[unit]") {
  const auto q = Quantity::of_samples("y", {1.0, 2.0, 6.0});
  CHECK(q.n == 3);
  CHECK(q.mean == Approx(3.0));
  CHECK(q.sd == Approx(std::sqrt(7.0)));
  CHECK(q.se() == Approx(std::sqrt(7.0 / 3.0)));
  CHECK(std::isnan(Quantity::of_samples("y", {4.0}).sd));
  Evaluation e;
  e.quantities = {q};
  CHECK_FALSE(e.mean("y"));  // not done
  e.status = EvaluationStatus::done;
  REQUIRE(e.mean("y"));
  CHECK(*e.mean("y") == Approx(3.0));
  CHECK_FALSE(e.mean("z"));
  CHECK(status_name(EvaluationStatus::rejected) == "rejected");
}

TEST_CASE("a point from named values must name every parameter and nothing else", "[unit]") {
  QuadraticEvaluator f(known_quadratic(), {"a", "b", "c"});
  const auto p = point_from(f, {{"c", 3.0}, {"a", 1.0}, {"b", 2.0}}, 9);
  CHECK(p.values == std::vector<double>{1.0, 2.0, 3.0});
  CHECK(p.seed == 9);
  CHECK_THROWS_WITH(point_from(f, {{"a", 1.0}, {"b", 2.0}}), Catch::Contains("'c'"));
  CHECK_THROWS_WITH(point_from(f, {{"a", 1.0}, {"b", 2.0}, {"c", 3.0}, {"d", 4.0}}), Catch::Contains("'d'"));
  CHECK_THROWS_AS(f.evaluate(Point{{1.0, 2.0}, 1, {}}), std::invalid_argument);
}

TEST_CASE("a batch reports each start before its end, in order, and starts nothing after a finished hook says stop",
          "[unit]") {
  CountingEvaluator counter;
  std::vector<Point> points;
  for (int i = 0; i < 5; ++i) points.push_back({{double(i)}, 1, {}});
  std::vector<std::string> log;
  BatchHooks hooks;
  hooks.started = [&](std::size_t i) { log.push_back("start " + std::to_string(i)); };
  hooks.finished = [&](std::size_t i, const Evaluation& e) {
    log.push_back("end " + std::to_string(i) + " " + std::to_string(int(*e.mean("y"))));
    return i < 2;
  };
  counter.evaluate_batch(points, 1, hooks);
  CHECK(log == std::vector<std::string>{"start 0", "end 0 0", "start 1", "end 1 1", "start 2", "end 2 2"});
  CHECK(counter.calls == 3);
  const auto all = evaluate_all(counter, points);
  REQUIRE(all.size() == 5);
  CHECK(*all[4].mean("y") == 4.0);
}

TEST_CASE("the quadratic evaluator gives its closed form, and its noise has the given sd and depends only on the seed",
          "[physics]") {
  const auto f = known_quadratic();
  CHECK((f.stationary_point() - vec(stationary)).norm() < 1e-9);
  CHECK(f.value(vec(stationary)) == Approx(30.0));
  CHECK(f.gradient(vec(stationary)).norm() < 1e-9);

  QuadraticEvaluator exact(f, {"a", "b", "c"});
  const auto e = exact.evaluate({{0.3, 12.0, 0.0}, 5, {}});
  REQUIRE(e.done());
  CHECK(*e.mean("y") == Approx(f.value(Eigen::Vector3d(0.3, 12.0, 0.0))).epsilon(1e-14));

  QuadraticEvaluator noisy(f, {"a", "b", "c"}, "y", 0.5, 4000);
  const auto n1 = noisy.evaluate({stationary, 7, {}});
  const auto n2 = noisy.evaluate({stationary, 7, {}});
  const auto n3 = noisy.evaluate({stationary, 8, {}});
  const Quantity& q = *n1.find("y");
  CHECK(q.n == 4000);
  CHECK(n1.find("y")->samples == n2.find("y")->samples);
  CHECK(n1.find("y")->samples != n3.find("y")->samples);
  // mean within 4 standard errors of the truth, sd within 4 of its own (sd / sqrt(2 (n - 1)))
  CHECK(std::abs(q.mean - 30.0) < 4.0 * 0.5 / std::sqrt(4000.0));
  CHECK(std::abs(q.sd - 0.5) < 4.0 * 0.5 / std::sqrt(2.0 * 3999.0));
}

TEST_CASE("a CCD study over a noise-free quadratic recovers its coefficients and its maximum", "[physics]") {
  QuadraticEvaluator evaluator(known_quadratic(), {"x1", "x2", "x3"});
  StudyRunOptions o;
  o.quantity = "y";
  const auto runs = run_study(ccd(), evaluator, o);
  REQUIRE(runs.table.rows() == 20);
  const auto s = analyze_study(runs.table, quadratic_model());
  const auto& m = s.analysis.actual_model;
  const auto f = known_quadratic();
  CHECK(coefficient(m, {0, 0, 0}) == Approx(f.constant).epsilon(1e-8));
  for (int i = 0; i < 3; ++i) {
    std::vector<int> p(3, 0);
    p[static_cast<std::size_t>(i)] = 1;
    CHECK(coefficient(m, p) == Approx(f.linear(i)).epsilon(1e-8));
    p[static_cast<std::size_t>(i)] = 2;
    CHECK(coefficient(m, p) == Approx(f.quadratic(i, i)).epsilon(1e-8));
    for (int j = i + 1; j < 3; ++j) {
      std::vector<int> pij(3, 0);
      pij[static_cast<std::size_t>(i)] = pij[static_cast<std::size_t>(j)] = 1;
      CHECK(coefficient(m, pij) == Approx(2.0 * f.quadratic(i, j)).epsilon(1e-8));
    }
  }
  CHECK(s.analysis.fit.r2 == Approx(1.0));
  REQUIRE(s.analysis.canonical.available);
  CHECK(s.analysis.canonical.nature == "maximum");
  CHECK((s.analysis.canonical.stationary_actual - vec(stationary)).norm() < 1e-6);
  CHECK(s.analysis.canonical.stationary_response == Approx(30.0));
  CHECK_FALSE(s.optimized);
}

TEST_CASE("optimising a CCD study to a target lands on the quadratic's level set of that value", "[physics]") {
  QuadraticEvaluator evaluator(known_quadratic(), {"x1", "x2", "x3"});
  StudyRunOptions o;
  o.quantity = "y";
  const auto runs = run_study(ccd(), evaluator, o);
  const double target = 27.0;  // below the maximum 30, reached inside the box
  const auto s = analyze_study(runs.table, quadratic_model(target));
  REQUIRE(s.optimized);
  const auto f = known_quadratic();
  const auto& best = s.optimum.solutions.front();
  CHECK(best.desirability == Approx(1.0).margin(1e-6));
  CHECK(f.value(best.actual) == Approx(target).margin(1e-4));
  // One target on three factors: the optimum is a surface, and every near-optimal solution is on it.
  CHECK(s.optimum.optimal_set.is_surface);
  CHECK(s.optimum.optimal_set.dimension == 2);
  int on_level_set = 0;
  for (const auto& sol : s.optimum.solutions)
    if (sol.desirability > 0.9999) {
      CHECK(f.value(sol.actual) == Approx(target).margin(1e-3));
      ++on_level_set;
    }
  CHECK(on_level_set > 1);
}

TEST_CASE("a noisy replicated CCD study estimates each coefficient within a few standard errors, and the noise sd",
          "[physics]") {
  QuadraticEvaluator exact(known_quadratic(), {"x1", "x2", "x3"});
  QuadraticEvaluator noisy(known_quadratic(), {"x1", "x2", "x3"}, "y", 0.3);
  StudyRunOptions o;
  o.quantity = "y";
  o.replicates = 3;
  o.seed = 41;
  const auto truth = analyze_study(run_study(ccd(), exact, o).table, quadratic_model());
  const auto fit = analyze_study(run_study(ccd(), noisy, o).table, quadratic_model());
  REQUIRE(fit.analysis.coefficients.size() == truth.analysis.coefficients.size());
  for (std::size_t t = 0; t < fit.analysis.coefficients.size(); ++t) {
    const auto& c = fit.analysis.coefficients[t];
    INFO(c.term);
    CHECK(std::abs(c.estimate - truth.analysis.coefficients[t].estimate) < 4.0 * c.std_error);
  }
  // 60 runs, 10 parameters: s^2 has 50 degrees of freedom, so s is within about 40 % at 4 sigma.
  CHECK(fit.analysis.fit.std_dev == Approx(0.3).epsilon(0.4));
  CHECK(fit.analysis.fit.std_dev != Approx(0.3).epsilon(1e-6));  // it did see noise
}

TEST_CASE("the design runs of a study are whole replicate passes in run order with consecutive seeds", "[unit]") {
  Design d = ccd();
  randomize_run_order(d, 5);
  const auto runs = design_runs(d, 2, 100);
  REQUIRE(runs.size() == 40);
  for (std::size_t i = 0; i < runs.size(); ++i) {
    CHECK(runs[i].run_order == int(i) + 1);
    CHECK(runs[i].seed == 100 + i);
    CHECK(runs[i].replicate == (i < 20 ? 1 : 2));
  }
  // Within a pass the design rows come in the design's run order, and the second pass repeats it.
  for (std::size_t i = 0; i < 20; ++i) {
    const auto row = static_cast<std::size_t>(runs[i].point - 1);
    CHECK(d.run_order[row] == int(i) + 1);
    CHECK(runs[i + 20].point == runs[i].point);
    CHECK(runs[i].actual[0] == Approx(d.factors[0].to_actual(runs[i].coded[0])));
  }
  CHECK_THROWS_AS(design_runs(d, 0, 1), std::invalid_argument);
}

TEST_CASE("a model with a known discrepancy has it recovered exactly under common seeds", "[physics]") {
  QuadraticEvaluator truth(known_quadratic(), {"x1", "x2", "x3"}, "y", 0.2, 3);
  const Eigen::Vector3d slope(4.0, -0.05, 0.3);
  DiscrepancyEvaluator model(truth, "y", 1.25, slope);
  CHECK(model.discrepancy({0.0, 0.0, 0.0}) == 1.25);
  CHECK(model.discrepancy(stationary) == Approx(1.25 + slope.dot(vec(stationary))));

  std::vector<Point> points;
  for (const auto& r : design_runs(ccd(), 1, 7)) points.push_back({r.actual, r.seed, {}});
  const auto sim = evaluate_all(model, points), real = evaluate_all(truth, points);
  // The same seed draws the same noise, so the differences are the discrepancy itself.
  const auto plane = fit_discrepancy(points, sim, real, "y", true);
  CHECK(plane.points == 20);
  CHECK(plane.offset == Approx(1.25).epsilon(1e-9));
  for (int i = 0; i < 3; ++i) CHECK(plane.slope(i) == Approx(slope(i)).epsilon(1e-9));
  CHECK(plane.residual_sd < 1e-9);
  // The sd of a quantity is not changed by a shift.
  CHECK(sim[3].find("y")->sd == Approx(real[3].find("y")->sd));
}

TEST_CASE("a constant discrepancy under independent noise is recovered within its standard error", "[physics]") {
  QuadraticEvaluator truth(known_quadratic(), {"x1", "x2", "x3"}, "y", 0.4, 4);
  DiscrepancyEvaluator model(truth, "y", -0.8);
  std::vector<Point> sim_points, real_points;
  for (const auto& r : design_runs(ccd(), 3, 1)) {
    sim_points.push_back({r.actual, r.seed, {}});
    real_points.push_back({r.actual, r.seed + 100000, {}});  // independent noise
  }
  const auto sim = evaluate_all(model, sim_points), real = evaluate_all(truth, real_points);
  const auto fit = fit_discrepancy(sim_points, sim, real, "y");
  CHECK(fit.points == 60);
  CHECK(fit.slope.size() == 0);
  // Each difference of two means of 4 has sd 0.4 sqrt(2 / 4); the offset's se is that / sqrt(60).
  const double se = 0.4 * std::sqrt(0.5) / std::sqrt(60.0);
  CHECK(fit.offset_se == Approx(se).epsilon(0.35));
  CHECK(std::abs(fit.offset + 0.8) < 4.0 * se);
  CHECK(std::abs(fit.offset) > 10.0 * se);  // it is not the zero discrepancy
}

TEST_CASE("the discrepancy fit uses only pairs that are both done and refuses too few", "[unit]") {
  QuadraticEvaluator truth(known_quadratic(), {"x1", "x2", "x3"});
  DiscrepancyEvaluator model(truth, "y", 2.0);
  std::vector<Point> points{{{0.3, 12.0, 0.0}, 1, {}}, {{0.4, 20.0, 1.0}, 2, {}}, {{0.5, 25.0, 2.0}, 3, {}}};
  auto sim = evaluate_all(model, points);
  const auto real = evaluate_all(truth, points);
  sim[1].status = EvaluationStatus::failed;
  const auto fit = fit_discrepancy(points, sim, real, "y");
  CHECK(fit.points == 2);
  CHECK(fit.offset == Approx(2.0));
  CHECK_THROWS_WITH(fit_discrepancy(points, sim, real, "y", true), Catch::Contains("2 usable pairs"));
  CHECK_THROWS_AS(fit_discrepancy(points, sim, {}, "y"), std::invalid_argument);
  CHECK_THROWS_AS(DiscrepancyEvaluator(truth, "y", 0.0, Eigen::VectorXd::Ones(2)), std::invalid_argument);
  CHECK_THROWS_AS(DiscrepancyEvaluator(truth, "z", 0.0).evaluate(points[0]), std::invalid_argument);
}
