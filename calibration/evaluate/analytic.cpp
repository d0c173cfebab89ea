#include "calibration/evaluate/analytic.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "calibration/design/design.hpp"

namespace calbench::calibration {

namespace {

Eigen::VectorXd as_vector(const std::vector<double>& v) {
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

}  // namespace

void QuadraticResponse::validate() const {
  const auto k = linear.size();
  if (quadratic.rows() != k || quadratic.cols() != k)
    throw std::invalid_argument("a quadratic response needs a " + std::to_string(k) + " x " + std::to_string(k) +
                                " matrix for its " + std::to_string(k) + " linear coefficients");
  if (!quadratic.isApprox(quadratic.transpose(), 1e-12) && quadratic.norm() > 0)
    throw std::invalid_argument("the matrix of a quadratic response must be symmetric");
}

double QuadraticResponse::value(const Eigen::VectorXd& x) const { return constant + linear.dot(x) + x.dot(quadratic * x); }

Eigen::VectorXd QuadraticResponse::gradient(const Eigen::VectorXd& x) const { return linear + 2.0 * quadratic * x; }

Eigen::VectorXd QuadraticResponse::stationary_point() const {
  Eigen::FullPivLU<Eigen::MatrixXd> lu(quadratic);
  if (!lu.isInvertible()) throw std::invalid_argument("the quadratic response has no unique stationary point");
  return -0.5 * lu.solve(linear);
}

std::vector<double> standard_normal_draws(std::uint64_t seed, int n) {
  SeededRandom random(seed);
  std::vector<double> out;
  out.reserve(static_cast<std::size_t>(n));
  while (static_cast<int>(out.size()) < n) {
    const double u1 = 1.0 - random.uniform();  // (0, 1]: the log stays finite
    const double u2 = random.uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    out.push_back(r * std::cos(2.0 * std::numbers::pi * u2));
    if (static_cast<int>(out.size()) < n) out.push_back(r * std::sin(2.0 * std::numbers::pi * u2));
  }
  return out;
}

QuadraticEvaluator::QuadraticEvaluator(QuadraticResponse f, std::vector<std::string> parameters, std::string quantity,
                                       double noise_sd, int samples)
    : f_(std::move(f)),
      parameters_(std::move(parameters)),
      quantity_(std::move(quantity)),
      noise_sd_(noise_sd),
      samples_(samples) {
  f_.validate();
  if (static_cast<int>(parameters_.size()) != f_.dimension())
    throw std::invalid_argument("a quadratic response of dimension " + std::to_string(f_.dimension()) + " with " +
                                std::to_string(parameters_.size()) + " parameter names");
  if (!(noise_sd_ >= 0.0)) throw std::invalid_argument("the noise sd must be >= 0");
  if (samples_ < 1) throw std::invalid_argument("a quadratic evaluator needs at least one sample");
}

Evaluation QuadraticEvaluator::evaluate(const Point& point) {
  check_point(*this, point);
  const double y = f_.value(as_vector(point.values));
  std::vector<double> samples(static_cast<std::size_t>(samples_), y);
  if (noise_sd_ > 0.0) {
    const auto noise = standard_normal_draws(point.seed, samples_);
    for (std::size_t k = 0; k < samples.size(); ++k) samples[k] += noise_sd_ * noise[k];
  }
  Evaluation e;
  e.status = EvaluationStatus::done;
  e.quantities.push_back(Quantity::of_samples(quantity_, std::move(samples)));
  return e;
}

DiscrepancyEvaluator::DiscrepancyEvaluator(Evaluator& reference, std::string quantity, double offset,
                                           Eigen::VectorXd slope)
    : reference_(reference), quantity_(std::move(quantity)), offset_(offset), slope_(std::move(slope)) {
  if (slope_.size() != 0 && slope_.size() != static_cast<Eigen::Index>(reference_.parameters().size()))
    throw std::invalid_argument("a discrepancy slope needs one entry per parameter");
}

double DiscrepancyEvaluator::discrepancy(const std::vector<double>& x) const {
  return slope_.size() == 0 ? offset_ : offset_ + slope_.dot(as_vector(x));
}

Evaluation DiscrepancyEvaluator::evaluate(const Point& point) {
  check_point(*this, point);
  Evaluation e = reference_.evaluate(point);
  if (!e.done()) return e;
  bool found = false;
  const double delta = discrepancy(point.values);
  for (auto& q : e.quantities) {
    if (q.name != quantity_) continue;
    found = true;
    for (double& s : q.samples) s += delta;
    q.mean += delta;  // the sd does not change with a shift
  }
  if (!found) throw std::invalid_argument("the reference model has no quantity '" + quantity_ + "'");
  return e;
}

}  // namespace calbench::calibration
