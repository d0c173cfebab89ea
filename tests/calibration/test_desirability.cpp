#include <catch2/catch.hpp>

#include <cmath>

#include "calibration/optimize/desirability.hpp"

using namespace calbench::calibration;

namespace {
ResponseGoal goal(Goal g, double lower, double upper, double target = 0, double wl = 1, double wu = 1, int r = 3) {
  ResponseGoal out;
  out.name = "Y";
  out.goal = g;
  out.lower = lower;
  out.upper = upper;
  out.target = target;
  out.lower_weight = wl;
  out.upper_weight = wu;
  out.importance = r;
  return out;
}
}  // namespace

TEST_CASE("maximise desirability rises from 0 at the lower limit to 1 at the upper", "[unit]") {
  const auto g = goal(Goal::maximize, 10, 20);
  CHECK(desirability(g, 5) == 0.0);
  CHECK(desirability(g, 10) == 0.0);
  CHECK(desirability(g, 15) == Approx(0.5));
  CHECK(desirability(g, 17.5) == Approx(0.75));
  CHECK(desirability(g, 20) == 1.0);
  CHECK(desirability(g, 25) == 1.0);
  CHECK(desirability(goal(Goal::maximize, 10, 20, 0, 2), 15) == Approx(0.25));
  CHECK(desirability(goal(Goal::maximize, 10, 20, 0, 0.5), 15) == Approx(std::sqrt(0.5)));
}

TEST_CASE("minimise desirability falls from 1 at the lower limit to 0 at the upper", "[unit]") {
  const auto g = goal(Goal::minimize, 10, 20);
  CHECK(desirability(g, 5) == 1.0);
  CHECK(desirability(g, 12.5) == Approx(0.75));
  CHECK(desirability(g, 20) == 0.0);
  CHECK(desirability(g, 21) == 0.0);
  CHECK(desirability(goal(Goal::minimize, 10, 20, 0, 3), 15) == Approx(0.125));
}

TEST_CASE("target desirability peaks at the target with separate shapes on either side", "[unit]") {
  const auto g = goal(Goal::target, 20, 30, 26);
  CHECK(desirability(g, 26) == 1.0);
  CHECK(desirability(g, 23) == Approx(0.5));
  CHECK(desirability(g, 28) == Approx(0.5));
  CHECK(desirability(g, 20) == 0.0);
  CHECK(desirability(g, 19.9) == 0.0);
  CHECK(desirability(g, 30.1) == 0.0);
  const auto shaped = goal(Goal::target, 20, 30, 26, 2, 0.5);
  CHECK(desirability(shaped, 23) == Approx(0.25));
  CHECK(desirability(shaped, 28) == Approx(std::sqrt(0.5)));
  // The paper's problem: 26.45 deg within the range of Table 3's responses.
  const auto paper = goal(Goal::target, 23.43, 33.76, 26.45);
  CHECK(desirability(paper, 26.461087) == Approx(1 - 0.011087 / (33.76 - 26.45)).epsilon(1e-9));
}

TEST_CASE("in-range desirability is 1 inside the limits and 0 outside, and none is always 1", "[unit]") {
  const auto g = goal(Goal::in_range, 1, 2);
  CHECK(desirability(g, 1.5) == 1.0);
  CHECK(desirability(g, 1.0) == 1.0);
  CHECK(desirability(g, 2.0001) == 0.0);
  CHECK(desirability(goal(Goal::none, 0, 1), -1e9) == 1.0);
  CHECK(desirability(goal(Goal::maximize, 0, 1), std::nan("")) == 0.0);
}

TEST_CASE("composite desirability is the importance-weighted geometric mean", "[unit]") {
  // d1 = 0.5 (maximise), d2 = 0.8 (minimise).
  auto g1 = goal(Goal::maximize, 0, 10);
  auto g2 = goal(Goal::minimize, 0, 10);
  const Eigen::Vector2d y(5, 2);
  CHECK(composite_desirability({g1, g2}, y) == Approx(std::sqrt(0.5 * 0.8)));
  g1.importance = 1;
  g2.importance = 3;
  CHECK(composite_desirability({g1, g2}, y) == Approx(std::pow(0.5 * std::pow(0.8, 3), 0.25)));
  g1.importance = 5;
  g2.importance = 1;
  const double favour_first = composite_desirability({g1, g2}, y);
  CHECK(favour_first == Approx(std::pow(std::pow(0.5, 5) * 0.8, 1.0 / 6)));
  CHECK(favour_first < std::sqrt(0.5 * 0.8));
  // One response outside its limits makes the whole D zero.
  CHECK(composite_desirability({g1, g2}, Eigen::Vector2d(-1, 2)) == 0.0);
  // A `none` goal does not change D: it is the neutral element.
  auto off = goal(Goal::none, 0, 1);
  off.importance = 5;
  g1.importance = g2.importance = 3;
  CHECK(composite_desirability({g1, g2, off}, Eigen::Vector3d(5, 2, 123)) ==
        Approx(composite_desirability({g1, g2}, y)).epsilon(1e-15));
}

TEST_CASE("a goal with bad limits, weights or importance names the response and the value", "[unit]") {
  CHECK_THROWS_WITH(goal(Goal::target, 20, 30, 31).validate(), Catch::Contains("'Y'") && Catch::Contains("target 31"));
  CHECK_THROWS_WITH(goal(Goal::maximize, 3, 3).validate(), Catch::Contains("lower=3 upper=3"));
  CHECK_THROWS_WITH(goal(Goal::maximize, 0, 1, 0, 1, 1, 6).validate(), Catch::Contains("importance 6"));
  CHECK_THROWS_WITH(goal(Goal::maximize, 0, 1, 0, -1).validate(), Catch::Contains("weights -1"));
  CHECK_NOTHROW(goal(Goal::target, 20, 30, 26).validate());
  CHECK(parse_goal("maximise") == Goal::maximize);
  CHECK_THROWS_WITH(parse_goal("best"), Catch::Contains("'best'"));
}
