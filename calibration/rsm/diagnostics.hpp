#pragma once
// Residual diagnostics of a least-squares fit (Montgomery, Design and Analysis of Experiments,
// §10.7; Cook & Weisberg, Residuals and Influence in Regression, 1982), with sigma^2 = SSE/(n-p):
//   leverage                h_i = [X (X'X)^-1 X']_ii          (sum h_i = p)
//   internally studentized  r_i = e_i / (sigma sqrt(1 - h_i))
//   externally studentized  t_i = e_i / (sigma_(i) sqrt(1 - h_i)),
//                           sigma_(i)^2 = ((n - p) sigma^2 - e_i^2 / (1 - h_i)) / (n - p - 1)
//   Cook's distance         D_i = r_i^2 h_i / (p (1 - h_i))
// Quantities that divide by zero (h_i = 1, or no residual df) are NaN.
//
// Normal plot (the paper's Figure 8, "Normal plot of residuals"): the externally studentized
// residuals sorted ascending, the i-th smallest (i = 1..n, ties in run order) plotted at the
// normal % probability 100 (i - 0.5) / n (Hazen's plotting position), with z = Phi^-1((i - 0.5)/n)
// for a straight-line axis. Design-Expert's help names the plot but I could not confirm its
// plotting position; Hazen's is the textbook one (Montgomery §3.4.1).
#include <Eigen/Dense>
#include <vector>

#include "calibration/rsm/regression.hpp"

namespace calbench::calibration {

struct Diagnostics {
  Eigen::VectorXd actual;      ///< y, in run (row) order
  Eigen::VectorXd predicted;   ///< yhat
  Eigen::VectorXd residual;    ///< y - yhat
  Eigen::VectorXd leverage;
  Eigen::VectorXd studentized_internal;
  Eigen::VectorXd studentized_external;
  Eigen::VectorXd cooks_distance;
  std::vector<int> rows;       ///< file line of each run, to name it in reports
  /// Normal plot, in ascending order of the externally studentized residual.
  std::vector<int> normal_plot_run;               ///< index of the run (0-based row)
  Eigen::VectorXd normal_plot_residual;           ///< its externally studentized residual
  Eigen::VectorXd normal_plot_probability_percent;  ///< 100 (i - 0.5) / n
  Eigen::VectorXd normal_plot_z;                  ///< Phi^-1((i - 0.5) / n)
};

Diagnostics residual_diagnostics(const LeastSquaresFit& fit, const Eigen::VectorXd& y);

}  // namespace calbench::calibration
