#include "calibration/rsm/response_curves.hpp"

#include <stdexcept>

namespace calbench::calibration {

namespace {
void check(const PolynomialModel& coded, const std::vector<Factor>& factors, int f, int points) {
  if (factors.size() != coded.factor_names.size())
    throw std::invalid_argument("response curve: " + std::to_string(factors.size()) + " factor ranges for a model of " +
                                std::to_string(coded.factor_names.size()) + " factors");
  if (f < 0 || f >= static_cast<int>(factors.size()))
    throw std::invalid_argument("response curve: factor index " + std::to_string(f) + " out of range");
  if (points < 2) throw std::invalid_argument("response curve: points = " + std::to_string(points) + ", expected >= 2");
}
}  // namespace

ResponseCurve single_factor_curve(const PolynomialModel& coded, const std::vector<Factor>& factors, int factor,
                                  double low, double high, int points) {
  check(coded, factors, factor, points);
  ResponseCurve curve;
  curve.factor = factors[static_cast<std::size_t>(factor)].name;
  curve.coded = Eigen::VectorXd::LinSpaced(points, low, high);
  curve.actual = curve.coded.unaryExpr([&](double x) { return factors[static_cast<std::size_t>(factor)].to_actual(x); });
  Eigen::MatrixXd x = Eigen::MatrixXd::Zero(points, static_cast<Eigen::Index>(factors.size()));
  x.col(factor) = curve.coded;
  curve.response = coded.predict_rows(x);
  return curve;
}

ResponseGrid two_factor_grid(const PolynomialModel& coded, const std::vector<Factor>& factors, int fx, int fy,
                             double low, double high, int points) {
  check(coded, factors, fx, points);
  check(coded, factors, fy, points);
  if (fx == fy) throw std::invalid_argument("response grid: the two factors must differ");
  const auto& a = factors[static_cast<std::size_t>(fx)];
  const auto& b = factors[static_cast<std::size_t>(fy)];
  ResponseGrid grid;
  grid.factor_x = a.name;
  grid.factor_y = b.name;
  grid.x_coded = grid.y_coded = Eigen::VectorXd::LinSpaced(points, low, high);
  grid.x_actual = grid.x_coded.unaryExpr([&](double v) { return a.to_actual(v); });
  grid.y_actual = grid.y_coded.unaryExpr([&](double v) { return b.to_actual(v); });
  Eigen::MatrixXd x = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(points) * points,
                                            static_cast<Eigen::Index>(factors.size()));
  for (int i = 0; i < points; ++i)
    for (int j = 0; j < points; ++j) {
      x(i * points + j, fx) = grid.x_coded(i);
      x(i * points + j, fy) = grid.y_coded(j);
    }
  const Eigen::VectorXd y = coded.predict_rows(x);
  grid.response.resize(points, points);
  for (int i = 0; i < points; ++i)
    for (int j = 0; j < points; ++j) grid.response(i, j) = y(i * points + j);
  return grid;
}

}  // namespace calbench::calibration
