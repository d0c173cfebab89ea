#pragma once
// One- and two-factor cuts through a fitted response surface, as data for plots such as the
// paper's Figure 9 (single-factor curves, the others at the centre) and Figure 10 (surfaces of two
// factors, the rest at the centre).
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "calibration/design/factor.hpp"
#include "calibration/rsm/polynomial.hpp"

namespace calbench::calibration {

struct ResponseCurve {
  std::string factor;
  Eigen::VectorXd coded;     ///< evenly spaced from `low` to `high`
  Eigen::VectorXd actual;
  Eigen::VectorXd response;
};

struct ResponseGrid {
  std::string factor_x, factor_y;
  Eigen::VectorXd x_coded, y_coded, x_actual, y_actual;
  Eigen::MatrixXd response;  ///< response(i, j) at x_coded(i), y_coded(j)
};

/// Factor `factor` from coded `low` to `high` in `points` steps, every other factor at coded 0.
ResponseCurve single_factor_curve(const PolynomialModel& coded, const std::vector<Factor>& factors,
                                  int factor, double low, double high, int points);

/// Factors `fx`, `fy` over [low, high]^2 on a points x points grid, the others at coded 0.
ResponseGrid two_factor_grid(const PolynomialModel& coded, const std::vector<Factor>& factors, int fx,
                             int fy, double low, double high, int points);

}  // namespace calbench::calibration
