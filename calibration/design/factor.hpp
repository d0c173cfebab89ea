#pragma once
// A factor of a designed experiment and its coding. Coded value x = (actual - center) / half_range,
// so the actual low and high of the factorial range map to -1 and +1 (Design-Expert's convention).
#include <Eigen/Dense>
#include <cmath>
#include <string>
#include <vector>

namespace calbench::calibration {

struct Factor {
  std::string name;  ///< e.g. "X1" or "stalk_stalk_restitution"
  double low = -1;   ///< actual value at coded -1
  double high = 1;   ///< actual value at coded +1

  double center() const { return 0.5 * (low + high); }
  double half_range() const { return 0.5 * (high - low); }
  // Written from the ends rather than the centre so that low and high code to exactly -1 and +1
  // and back (std::lerp is exact at both ends): a bound given as 0.16 must print as 0.16.
  double to_coded(double actual) const { return 2.0 * (actual - low) / (high - low) - 1.0; }
  double to_actual(double coded) const { return std::lerp(low, high, (coded + 1.0) / 2.0); }
};

/// Parses "X1=0.16:0.48,X2=0.45:0.65" into factors. Throws std::invalid_argument naming the
/// offending item and what was expected.
std::vector<Factor> parse_factors(const std::string& spec);

/// Row-wise coding of a matrix of actual values (one column per factor), and back.
Eigen::MatrixXd to_coded(const std::vector<Factor>& factors, const Eigen::MatrixXd& actual);
Eigen::MatrixXd to_actual(const std::vector<Factor>& factors, const Eigen::MatrixXd& coded);

}  // namespace calbench::calibration
