#pragma once
// The discrepancy between a model and a reference (the real system, or a second model) over a set
// of points: the differences of their means d_i = model_i - reference_i of one quantity, fitted by
// ordinary least squares as a constant, d = delta_0, or as a plane, d = delta_0 + delta'x. The
// standard errors are the usual s^2 (X'X)^-1 ones, with s^2 the residual mean square on n - p
// degrees of freedom (NaN when n = p). A pair is used only when both evaluations are done.
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "calibration/evaluate/evaluator.hpp"

namespace calbench::calibration {

struct DiscrepancyFit {
  std::string quantity;
  int points = 0;                    ///< pairs used
  double offset = 0, offset_se = 0;  ///< delta_0
  Eigen::VectorXd slope, slope_se;   ///< delta; empty for a constant fit
  double residual_sd = 0;            ///< s
};

/// Throws std::invalid_argument for lists of different lengths, or fewer usable pairs than
/// coefficients.
DiscrepancyFit fit_discrepancy(const std::vector<Point>& points, const std::vector<Evaluation>& model,
                               const std::vector<Evaluation>& reference, const std::string& quantity,
                               bool linear = false);

}  // namespace calbench::calibration
