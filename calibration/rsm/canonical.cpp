#include "calibration/rsm/canonical.hpp"

#include <cmath>

namespace calbench::calibration {

CanonicalAnalysis canonical_analysis(const PolynomialModel& coded, const std::vector<Factor>& factors) {
  CanonicalAnalysis c;
  const auto k = static_cast<Eigen::Index>(coded.factor_names.size());
  double b0 = 0;
  Eigen::VectorXd b = Eigen::VectorXd::Zero(k);
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(k, k);
  for (std::size_t t = 0; t < coded.terms.size(); ++t) {
    const auto& powers = coded.terms[t].powers;
    const double coefficient = coded.coefficients(static_cast<Eigen::Index>(t));
    const int order = coded.terms[t].order();
    if (order > 2) {
      c.reason = "the model has a term of order " + std::to_string(order) + " (" +
                 term_name(coded.terms[t], coded.factor_names) + "); canonical analysis needs a second-order model";
      return c;
    }
    std::vector<Eigen::Index> idx;
    for (Eigen::Index f = 0; f < k; ++f)
      for (int p = 0; p < powers[static_cast<std::size_t>(f)]; ++p) idx.push_back(f);
    if (order == 0) b0 += coefficient;
    if (order == 1) b(idx[0]) += coefficient;
    if (order == 2) {
      if (idx[0] == idx[1]) {
        B(idx[0], idx[0]) += coefficient;
      } else {
        B(idx[0], idx[1]) += coefficient / 2;
        B(idx[1], idx[0]) += coefficient / 2;
      }
    }
  }
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(B);
  const Eigen::VectorXd lambda = eigen.eigenvalues();
  const double scale = lambda.cwiseAbs().maxCoeff();
  if (scale == 0 || lambda.cwiseAbs().minCoeff() <= 1e-10 * scale) {
    c.reason = "the quadratic part is singular (an eigenvalue is zero): a ridge, no unique stationary point";
    return c;
  }
  c.available = true;
  c.eigenvalues = lambda;
  c.eigenvectors = eigen.eigenvectors();
  // B^-1 from its eigen decomposition: B may be indefinite (a saddle), where LDLT is not reliable.
  c.stationary_coded = -0.5 * (c.eigenvectors * (c.eigenvectors.transpose() * b).cwiseQuotient(lambda));
  c.stationary_response = b0 + 0.5 * c.stationary_coded.dot(b);
  c.stationary_actual.resize(k);
  for (Eigen::Index f = 0; f < k; ++f)
    c.stationary_actual(f) = factors.at(static_cast<std::size_t>(f)).to_actual(c.stationary_coded(f));
  c.nature = lambda.minCoeff() > 0 ? "minimum" : lambda.maxCoeff() < 0 ? "maximum" : "saddle";
  return c;
}

}  // namespace calbench::calibration
