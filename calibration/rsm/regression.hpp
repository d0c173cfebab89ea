#pragma once
// Ordinary least squares y = X b + e by column-pivoted Householder QR of the column-equilibrated
// model matrix (never the normal equations: their condition number is the square of X's, which
// loses every digit on ill-conditioned data such as Longley's). Standard errors, t and p follow
// the usual normal-theory formulas, e.g. Montgomery, Design and Analysis of Experiments, §10.3:
//   sigma^2 = SSE / (n - p),  Cov(b) = sigma^2 (X'X)^-1,  t_j = b_j / se_j,
//   p_j = 2 Q_t(|t_j|; n - p),  CI_j = b_j -/+ t_{0.975, n-p} se_j,
//   VIF_j = 1 / (1 - R_j^2) = [(X'X)^-1]_jj * sum_i (x_ij - mean_j)^2  (model with intercept).
#include <Eigen/Dense>
#include <string>
#include <vector>

namespace calbench::calibration {

struct LeastSquaresFit {
  Eigen::VectorXd coefficients;     ///< b, one per column of X
  Eigen::MatrixXd covariance_unscaled;  ///< (X'X)^-1
  Eigen::VectorXd fitted;           ///< X b
  Eigen::VectorXd residuals;        ///< y - X b
  Eigen::VectorXd leverage;         ///< h_ii, the diagonal of the hat matrix X (X'X)^-1 X'
  double sse = 0;                   ///< residual sum of squares
  int runs = 0;                     ///< n
  int parameters = 0;               ///< p
  int residual_df() const { return runs - parameters; }
  double residual_variance() const;  ///< SSE / (n - p); NaN when n == p
};

/// Fits y on the columns of X. `column_names` name the columns in error messages. Throws
/// std::invalid_argument if there are fewer runs than columns (naming both counts), or if a
/// column is (numerically) a linear combination of the columns before it: the message names
/// every such aliased column, in order, so a user sees which terms the design cannot estimate.
LeastSquaresFit least_squares(const Eigen::MatrixXd& x, const Eigen::VectorXd& y,
                              const std::vector<std::string>& column_names);

/// Relative size of the smallest pivot of the equilibrated QR below which a column counts as
/// aliased. Longley's equilibrated X (condition number 4.3e4) has its smallest pivot near 2e-5
/// relative; an exactly aliased design gives about 1e-16.
inline constexpr double alias_tolerance = 1e-11;

struct CoefficientRow {
  std::string term;
  double estimate = 0;
  double std_error = 0;
  double t = 0;
  double p = 0;         ///< two-sided, from Student's t with n - p df
  double ci_low = 0;    ///< 95 % confidence interval
  double ci_high = 0;
  double vif = 0;       ///< NaN for the intercept
  int df = 1;
};

/// Coefficient table of a fit; NaN standard errors (and t, p, CI) when n == p.
std::vector<CoefficientRow> coefficient_table(const LeastSquaresFit& fit, const Eigen::MatrixXd& x,
                                              const std::vector<std::string>& column_names);

}  // namespace calbench::calibration
