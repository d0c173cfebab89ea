#pragma once
// Canonical analysis of a second-order model y = b0 + x'b + x'Bx in coded units (Box & Draper,
// Response Surfaces, Mixtures and Ridge Analyses, ch. 11; Montgomery §11.3), where B is symmetric
// with B_ii = b_ii and B_ij = b_ij / 2. The stationary point is x_s = -B^-1 b / 2, its response
// y_s = b0 + x_s'b / 2; the eigenvalues of B say its nature: all > 0 minimum, all < 0 maximum,
// mixed signs a saddle.
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "calibration/design/factor.hpp"
#include "calibration/rsm/polynomial.hpp"

namespace calbench::calibration {

struct CanonicalAnalysis {
  /// False when the model has a term of order > 2, or B is singular (a ridge without a unique
  /// stationary point): `reason` says which; the other fields are then empty.
  bool available = false;
  std::string reason;
  Eigen::VectorXd stationary_coded;
  Eigen::VectorXd stationary_actual;
  double stationary_response = 0;
  Eigen::VectorXd eigenvalues;   ///< ascending
  Eigen::MatrixXd eigenvectors;  ///< column j belongs to eigenvalue j
  std::string nature;            ///< "minimum", "maximum" or "saddle"
};

CanonicalAnalysis canonical_analysis(const PolynomialModel& coded, const std::vector<Factor>& factors);

}  // namespace calbench::calibration
