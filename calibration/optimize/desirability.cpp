#include "calibration/optimize/desirability.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace calbench::calibration {

Goal parse_goal(const std::string& name) {
  if (name == "none") return Goal::none;
  if (name == "target") return Goal::target;
  if (name == "minimize" || name == "minimise") return Goal::minimize;
  if (name == "maximize" || name == "maximise") return Goal::maximize;
  if (name == "in_range") return Goal::in_range;
  throw std::invalid_argument("goal '" + name + "': expected none, target, minimize, maximize or in_range");
}

std::string goal_name(Goal goal) {
  switch (goal) {
    case Goal::none: return "none";
    case Goal::target: return "target";
    case Goal::minimize: return "minimize";
    case Goal::maximize: return "maximize";
    case Goal::in_range: return "in_range";
  }
  return "unknown";
}

void ResponseGoal::validate() const {
  auto fail = [this](const std::string& what) {
    throw std::invalid_argument("response '" + name + "' (goal " + goal_name(goal) + "): " + what);
  };
  auto show = [](double v) {
    std::ostringstream s;
    s << v;
    return s.str();
  };
  if (importance < 1 || importance > 5) fail("importance " + std::to_string(importance) + "; expected 1 to 5");
  if (!(lower_weight > 0) || !(upper_weight > 0) || !std::isfinite(lower_weight) || !std::isfinite(upper_weight))
    fail("weights " + show(lower_weight) + ", " + show(upper_weight) + "; expected positive numbers");
  if (goal == Goal::none) return;
  if (!std::isfinite(lower) || !std::isfinite(upper) || !(upper > lower))
    fail("limits lower=" + show(lower) + " upper=" + show(upper) + "; expected finite lower < upper");
  if (goal == Goal::target && !(target >= lower && target <= upper))
    fail("target " + show(target) + " outside the limits [" + show(lower) + ", " + show(upper) + "]");
}

double desirability(const ResponseGoal& g, double y) {
  if (!std::isfinite(y)) return 0.0;
  switch (g.goal) {
    case Goal::none: return 1.0;
    case Goal::in_range: return (y >= g.lower && y <= g.upper) ? 1.0 : 0.0;
    case Goal::maximize:
      if (y <= g.lower) return 0.0;
      if (y >= g.upper) return 1.0;
      return std::pow((y - g.lower) / (g.upper - g.lower), g.lower_weight);
    case Goal::minimize:
      if (y <= g.lower) return 1.0;
      if (y >= g.upper) return 0.0;
      return std::pow((g.upper - y) / (g.upper - g.lower), g.lower_weight);
    case Goal::target:
      if (y < g.lower || y > g.upper) return 0.0;
      if (y == g.target) return 1.0;
      if (y < g.target) return std::pow((y - g.lower) / (g.target - g.lower), g.lower_weight);
      return std::pow((g.upper - y) / (g.upper - g.target), g.upper_weight);
  }
  return 0.0;
}

double composite_desirability(const std::vector<ResponseGoal>& goals, const Eigen::VectorXd& y) {
  if (static_cast<Eigen::Index>(goals.size()) != y.size())
    throw std::logic_error("composite_desirability: one value per goal expected");
  // In logs, so that many small d do not underflow before the root is taken.
  double log_sum = 0, weight = 0;
  for (std::size_t i = 0; i < goals.size(); ++i) {
    if (goals[i].goal == Goal::none) continue;  // neutral: neither its d nor its importance counts
    const double d = desirability(goals[i], y(static_cast<Eigen::Index>(i)));
    if (d <= 0) return 0.0;
    log_sum += goals[i].importance * std::log(d);
    weight += goals[i].importance;
  }
  return weight > 0 ? std::exp(log_sum / weight) : 1.0;
}

}  // namespace calbench::calibration
