#pragma once
// Desirability functions (Derringer & Suich 1980, J. Quality Technology 12:214), with
// Design-Expert's importance weighting (Stat-Ease, "Optimization: desirability"). Each response y
// gets a desirability d in [0, 1] from its goal, limits L < U and shape exponents (weights) w:
//
//   maximize   d = 0 (y < L),   ((y - L) / (U - L))^w        (L <= y <= U),   1 (y > U)
//   minimize   d = 1 (y < L),   ((U - y) / (U - L))^w        (L <= y <= U),   0 (y > U)
//   target T   d = ((y - L) / (T - L))^w_lower  (L <= y <= T),
//                  ((U - y) / (U - T))^w_upper  (T <= y <= U),   0 outside [L, U]
//   in_range   d = 1 inside [L, U], 0 outside
//   none       d = 1 always (the response is reported but does not steer the search)
//
// The composite desirability is the importance-weighted geometric mean
//   D = (prod_i d_i^r_i)^(1 / sum_i r_i),   importance r_i in 1..5 (Design-Expert's default is 3),
// so any d_i = 0 makes D = 0 and equal importances give the plain geometric mean of Derringer and
// Suich. Responses with goal `none` are left out of D (their importance too), so adding one
// changes nothing.
#include <string>
#include <vector>

#include <Eigen/Dense>

namespace calbench::calibration {

enum class Goal { none, target, minimize, maximize, in_range };

/// "none", "target", "minimize", "maximize", "in_range"; throws std::invalid_argument otherwise.
Goal parse_goal(const std::string& name);
std::string goal_name(Goal goal);

struct ResponseGoal {
  std::string name;          ///< the response, e.g. "repose_angle_deg"
  Goal goal = Goal::none;
  double lower = 0;          ///< L: below it d = 0 (maximize, target, in_range) or 1 (minimize)
  double upper = 1;          ///< U: above it d = 0 (minimize, target, in_range) or 1 (maximize)
  double target = 0;         ///< T, for Goal::target; L < T < U (or L <= T <= U)
  double lower_weight = 1;   ///< w (maximize, minimize) or w_lower (target); > 0
  double upper_weight = 1;   ///< w_upper (target); > 0
  int importance = 3;        ///< r in 1..5

  /// Throws std::invalid_argument naming the response, the value and what was expected.
  void validate() const;
};

/// d of one response at value y (see the header comment).
double desirability(const ResponseGoal& goal, double y);

/// D of a set of responses, `y` holding one value per goal.
double composite_desirability(const std::vector<ResponseGoal>& goals, const Eigen::VectorXd& y);

}  // namespace calbench::calibration
