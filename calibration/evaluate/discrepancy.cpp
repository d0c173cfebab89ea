#include "calibration/evaluate/discrepancy.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace calbench::calibration {

DiscrepancyFit fit_discrepancy(const std::vector<Point>& points, const std::vector<Evaluation>& model,
                               const std::vector<Evaluation>& reference, const std::string& quantity, bool linear) {
  if (model.size() != points.size() || reference.size() != points.size())
    throw std::invalid_argument("fit_discrepancy: the points and both lists of evaluations must have one length");
  std::vector<std::size_t> used;
  for (std::size_t i = 0; i < points.size(); ++i)
    if (model[i].mean(quantity) && reference[i].mean(quantity)) used.push_back(i);
  const Eigen::Index k = linear && !points.empty() ? static_cast<Eigen::Index>(points.front().values.size()) : 0;
  const Eigen::Index p = 1 + k;
  const auto n = static_cast<Eigen::Index>(used.size());
  if (n < p)
    throw std::invalid_argument("fit_discrepancy: " + std::to_string(n) + " usable pairs of '" + quantity + "' for " +
                                std::to_string(p) + " coefficients");
  Eigen::MatrixXd X(n, p);
  Eigen::VectorXd d(n);
  for (Eigen::Index r = 0; r < n; ++r) {
    const std::size_t i = used[static_cast<std::size_t>(r)];
    X(r, 0) = 1.0;
    for (Eigen::Index j = 0; j < k; ++j) X(r, 1 + j) = points[i].values.at(static_cast<std::size_t>(j));
    d(r) = *model[i].mean(quantity) - *reference[i].mean(quantity);
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(X);
  if (qr.rank() < p) throw std::invalid_argument("fit_discrepancy: the points do not span the parameters");
  const Eigen::VectorXd beta = qr.solve(d);
  const Eigen::VectorXd residual = d - X * beta;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double s2 = n > p ? residual.squaredNorm() / static_cast<double>(n - p) : nan;
  const Eigen::MatrixXd cov = s2 * (X.transpose() * X).inverse();
  DiscrepancyFit fit;
  fit.quantity = quantity;
  fit.points = static_cast<int>(n);
  fit.offset = beta(0);
  fit.offset_se = std::sqrt(cov(0, 0));
  if (k > 0) {
    fit.slope = beta.tail(k);
    fit.slope_se = cov.diagonal().tail(k).cwiseSqrt();
  }
  fit.residual_sd = std::sqrt(s2);
  return fit;
}

}  // namespace calbench::calibration
