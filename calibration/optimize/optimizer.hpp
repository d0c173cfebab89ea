#pragma once
// Bounded multi-start search for the settings that maximise the composite desirability D of a set
// of response models (Derringer & Suich 1980; calibration/optimize/desirability.hpp), returning the
// ranked DISTINCT solutions rather than one, and describing the optimal set when it is not a point.
//
// Method. Starts are a seeded Latin hypercube over the search box (so they cover it and the same
// seed gives the same answer). From each start GSL's Nelder–Mead simplex (nmsimplex2; Nelder & Mead
// 1965) minimises -D on the unbounded variable z with x = c + h sin(z), c and h the centre and
// half-width of the box, which keeps every trial point inside the bounds without clipping. Where
// D = 0 (some response outside its limits) the search minimises the summed distance of the
// responses to their limits instead, so a start far from the feasible region still has a slope to
// follow. End points closer than `cluster_radius` (in units of each factor's search width) are one
// solution; solutions are ranked by D (to 1e-6), equal D nearest the centre of the box first.
//
// The optimal set. With q target goals (and maximise/minimise goals that cannot be saturated) on k
// factors the set D = max is generically a (k - q)-dimensional manifold: a single target on three
// factors, as in the paper's eq. (11), is met on a 2-D surface, so any one "optimum" is an arbitrary
// point of it. The dimension is read at each near-optimal solution (D >= near_optimal * best) as
// k - rank(J), J stacking the gradients of the binding goals (targets; maximise/minimise goals with
// 0 < d < 1) and the normals of the active bounds. The set is reported as a surface when that
// dimension is at least 1 AND the starts ended at more than one distinct near-optimal solution
// (if they all ended at one, the dimension is reported as 0). Its
// width is the range of each factor over the near-optimal end points, widened by searching for the
// smallest and largest value of each factor subject to D >= threshold (an exact-penalty simplex
// search, accepted only where D >= threshold holds at the point found), so every reported bound is
// a verified near-optimal point.
//
// Limitation: a maximise/minimise goal whose optimum is an interior stationary ridge has a zero
// gradient there; the rank test then counts it as binding in every direction and reports no surface,
// though the distinct solutions are still listed.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "calibration/design/factor.hpp"
#include "calibration/optimize/desirability.hpp"
#include "calibration/rsm/polynomial.hpp"

namespace calbench::calibration {

/// A response as a function of the CODED factor settings.
using ResponseFunction = std::function<double(const Eigen::VectorXd& coded)>;

/// The prediction of a model fitted in coded units.
ResponseFunction coded_response(PolynomialModel model);
/// The prediction of a model in actual units, called with coded settings (decoded by `factors`).
ResponseFunction actual_response(PolynomialModel model, std::vector<Factor> factors);

struct DesirabilityProblem {
  std::vector<Factor> factors;            ///< the coding; solutions are reported in both units
  Eigen::VectorXd lower;                  ///< coded lower bound of each factor in the search
  Eigen::VectorXd upper;                  ///< coded upper bound
  std::vector<ResponseFunction> responses;
  std::vector<ResponseGoal> goals;        ///< one per response

  /// The +-1 factorial box of the coding.
  void set_factorial_box();
  /// Bounds from actual values per factor (e.g. eq. (11)); throws std::invalid_argument naming the
  /// factor for an empty interval.
  void set_actual_bounds(const std::vector<Factor>& bounds);
  /// Throws std::invalid_argument for inconsistent sizes, empty bounds or a bad goal.
  void validate() const;
};

struct OptimizerOptions {
  int starts = 64;
  std::uint64_t seed = 1;
  double cluster_radius = 0.02;  ///< in units of each factor's search width
  double near_optimal = 0.99;    ///< near-optimal: D >= near_optimal * best D
  int max_iterations = 4000;     ///< per simplex search
  double tolerance = 1e-10;      ///< simplex size at which a search stops
  bool refine_extent = true;     ///< search each factor's extremes on the near-optimal set
};

struct Solution {
  Eigen::VectorXd coded;
  Eigen::VectorXd actual;
  Eigen::VectorXd predicted;     ///< one per response
  Eigen::VectorXd desirabilities;  ///< d per response
  double desirability = 0;       ///< composite D
  int starts = 0;                ///< how many starts ended at this solution
};

struct OptimalSet {
  bool is_surface = false;       ///< the optimum is a curve or surface (dimension >= 1), not a point
  int dimension = 0;             ///< largest local dimension over the near-optimal solutions
  double threshold = 0;          ///< D threshold of "near-optimal"
  int near_optimal_starts = 0;   ///< starts that ended near-optimal
  int near_optimal_solutions = 0;  ///< distinct near-optimal solutions
  Eigen::VectorXd coded_min, coded_max;    ///< each factor's range over the near-optimal set
  Eigen::VectorXd actual_min, actual_max;
};

struct OptimizationResult {
  std::vector<Solution> solutions;  ///< distinct; best D first, equal D nearest the box centre first
  OptimalSet optimal_set;
  int starts = 0;
};

/// Evaluates the problem at one coded point (no search).
Solution evaluate(const DesirabilityProblem& problem, const Eigen::VectorXd& coded);

OptimizationResult optimize_desirability(const DesirabilityProblem& problem, const OptimizerOptions& options);

}  // namespace calbench::calibration
