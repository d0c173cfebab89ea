#pragma once
// Analysis of variance of a polynomial fit laid out as Design-Expert prints it (Stat-Ease,
// Design-Expert 8 help, "ANOVA"; Montgomery, Design and Analysis of Experiments, §10.3, §11.4):
//   Model        SS_M = sum (yhat_i - ybar)^2,        df = p - 1
//   each term    partial (Type III) SS = b_j^2 / [(X'X)^-1]_jj, the extra SS of the term given
//                all the others,                       df = 1
//   Residual     SS_E = sum (y_i - yhat_i)^2,          df = n - p
//   Lack of Fit  SS_E - SS_PE,                         df = m - p   (m distinct design points)
//   Pure Error   SS_PE = sum over groups of replicated points of (y - group mean)^2, df = n - m
//   Cor Total    sum (y_i - ybar)^2,                    df = n - 1
// MS = SS / df; F = MS / MS_E (Lack of Fit: MS_LOF / MS_PE); p = Q_F(F; df, df_den).
// Lack of Fit and Pure Error are printed only when both have df > 0.
#include <Eigen/Dense>
#include <optional>
#include <string>
#include <vector>

#include "calibration/rsm/regression.hpp"

namespace calbench::calibration {

struct AnovaRow {
  std::string source;  ///< "Model", a term name, "Residual", "Lack of Fit", "Pure Error", "Cor Total"
  double ss = 0;
  int df = 0;
  std::optional<double> ms;  ///< absent for Cor Total
  std::optional<double> f;   ///< absent for Residual, Pure Error, Cor Total
  std::optional<double> p;
};

/// Groups of rows with identical factor settings (coded), as indices; every row is in one group.
/// Settings equal to within 1e-9 (absolute, coded units) count as identical.
std::vector<std::vector<int>> replicate_groups(const Eigen::MatrixXd& coded_settings);

/// ANOVA rows of a fit. `term_names` name the columns of X (the intercept, column 0 if present,
/// gets no row); `settings` are the factor settings of the runs, used for Pure Error.
std::vector<AnovaRow> anova_table(const LeastSquaresFit& fit, const Eigen::VectorXd& y,
                                  const std::vector<std::string>& term_names, bool has_intercept,
                                  const Eigen::MatrixXd& settings);

}  // namespace calbench::calibration
