#include "calibration/rsm/regression.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include <gsl/gsl_cdf.h>

namespace calbench::calibration {

double LeastSquaresFit::residual_variance() const {
  return residual_df() > 0 ? sse / residual_df() : std::numeric_limits<double>::quiet_NaN();
}

namespace {

// The columns that are linear combinations of the columns before them, found by adding columns
// one at a time and watching the rank of the equilibrated matrix grow. Term order decides which
// member of an aliased set is named (the later one), as Design-Expert reports "aliased" terms.
std::vector<std::size_t> aliased_columns(const Eigen::MatrixXd& scaled) {
  std::vector<std::size_t> aliased;
  std::vector<Eigen::Index> kept;
  for (Eigen::Index j = 0; j < scaled.cols(); ++j) {
    Eigen::MatrixXd trial(scaled.rows(), static_cast<Eigen::Index>(kept.size()) + 1);
    for (std::size_t k = 0; k < kept.size(); ++k) trial.col(static_cast<Eigen::Index>(k)) = scaled.col(kept[k]);
    trial.col(trial.cols() - 1) = scaled.col(j);
    Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(trial);
    qr.setThreshold(alias_tolerance);
    if (qr.rank() == trial.cols())
      kept.push_back(j);
    else
      aliased.push_back(static_cast<std::size_t>(j));
  }
  return aliased;
}

}  // namespace

LeastSquaresFit least_squares(const Eigen::MatrixXd& x, const Eigen::VectorXd& y,
                              const std::vector<std::string>& column_names) {
  const Eigen::Index n = x.rows(), p = x.cols();
  if (y.size() != n) throw std::invalid_argument("least squares: X has " + std::to_string(n) +
                                                 " rows but y has " + std::to_string(y.size()));
  if (p == 0) throw std::invalid_argument("least squares: the model has no terms");
  if (n < p)
    throw std::invalid_argument("too few runs for the model: " + std::to_string(n) + " runs, " + std::to_string(p) +
                                " terms to estimate (need at least as many runs as terms)");

  // Equilibrate: unit-length columns make the rank test independent of the factors' units and
  // keep Householder QR's backward error relative to each column.
  Eigen::VectorXd norms = x.colwise().norm().transpose();
  for (Eigen::Index j = 0; j < p; ++j)
    if (norms(j) == 0) norms(j) = 1;  // an all-zero column is reported as aliased below
  const Eigen::MatrixXd scaled = x * norms.cwiseInverse().asDiagonal();

  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(scaled);
  qr.setThreshold(alias_tolerance);
  if (qr.rank() < p) {
    std::string names;
    for (auto j : aliased_columns(scaled))
      names += (names.empty() ? "" : ", ") + (j < column_names.size() ? column_names[j] : "column " + std::to_string(j + 1));
    throw std::invalid_argument("the design cannot estimate the model: aliased term(s) " + names +
                                " (a linear combination of the terms before them); remove them or augment the design");
  }

  LeastSquaresFit fit;
  fit.runs = static_cast<int>(n);
  fit.parameters = static_cast<int>(p);
  const Eigen::VectorXd scaled_coefficients = qr.solve(y);
  fit.coefficients = scaled_coefficients.cwiseQuotient(norms);

  // (Xs'Xs)^-1 = P R^-1 R^-T P', with R the leading p x p triangle of the QR.
  const Eigen::MatrixXd r = qr.matrixR().topLeftCorner(p, p).triangularView<Eigen::Upper>();
  const Eigen::MatrixXd r_inverse =
      r.triangularView<Eigen::Upper>().solve(Eigen::MatrixXd::Identity(p, p));
  const Eigen::MatrixXd permuted = r_inverse * r_inverse.transpose();
  const auto& perm = qr.colsPermutation();
  const Eigen::MatrixXd scaled_cov = perm * permuted * perm.transpose();
  fit.covariance_unscaled = norms.cwiseInverse().asDiagonal() * scaled_cov * norms.cwiseInverse().asDiagonal();

  // Residuals from the orthogonal factor rather than y - X b: on ill-conditioned data they are
  // then as accurate as the projection itself.
  const Eigen::MatrixXd q = qr.householderQ() * Eigen::MatrixXd::Identity(n, p);
  fit.fitted = q * (q.transpose() * y);
  fit.residuals = y - fit.fitted;
  fit.leverage = q.rowwise().squaredNorm().transpose();
  fit.sse = fit.residuals.squaredNorm();
  return fit;
}

std::vector<CoefficientRow> coefficient_table(const LeastSquaresFit& fit, const Eigen::MatrixXd& x,
                                              const std::vector<std::string>& column_names) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double sigma2 = fit.residual_variance();
  const int df = fit.residual_df();
  const double t_crit = df > 0 ? gsl_cdf_tdist_Qinv(0.025, df) : nan;
  std::vector<CoefficientRow> rows;
  for (Eigen::Index j = 0; j < fit.coefficients.size(); ++j) {
    CoefficientRow row;
    row.term = static_cast<std::size_t>(j) < column_names.size() ? column_names[j] : "column " + std::to_string(j + 1);
    row.estimate = fit.coefficients(j);
    row.std_error = std::sqrt(sigma2 * fit.covariance_unscaled(j, j));
    row.t = row.estimate / row.std_error;
    row.p = df > 0 ? 2 * gsl_cdf_tdist_Q(std::abs(row.t), df) : nan;
    row.ci_low = row.estimate - t_crit * row.std_error;
    row.ci_high = row.estimate + t_crit * row.std_error;
    const Eigen::VectorXd column = x.col(j);
    const double centred = (column.array() - column.mean()).square().sum();
    row.vif = centred > 0 ? fit.covariance_unscaled(j, j) * centred : nan;  // constant column: the intercept
    rows.push_back(row);
  }
  return rows;
}

}  // namespace calbench::calibration
