#pragma once
// Evaluators with known answers, for testing calibration code and for trying the chain (design,
// fit, optimum, verification) without a simulation.
//
// QuadraticEvaluator: y(x) = c + b'x + x'Ax (A symmetric) in the parameters' own units, its
// stationary point x_s = -A^-1 b / 2 and the value there c + b'x_s / 2 known in closed form; with
// noise_sd > 0 each of `samples` draws adds independent N(0, noise_sd^2) noise, drawn from the
// point's seed (Box-Muller on calibration::SeededRandom, so the same seed gives the same numbers
// on every standard library).
//
// DiscrepancyEvaluator: a model with a known discrepancy from a reference model,
//   model(x) = reference(x) + delta(x),   delta(x) = offset + slope'x,
// added to every sample of one quantity of the reference's evaluation (the others pass through):
// the reference plays the real system, the discrepancy evaluator the simulator, and a calibration
// or gap statistic run on both must find delta (evaluate/discrepancy.hpp).
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "calibration/evaluate/evaluator.hpp"

namespace calbench::calibration {

struct QuadraticResponse {
  double constant = 0;
  Eigen::VectorXd linear;     ///< b
  Eigen::MatrixXd quadratic;  ///< A, symmetric: the coefficient of x_i x_j (i != j) is 2 A_ij

  int dimension() const { return static_cast<int>(linear.size()); }
  double value(const Eigen::VectorXd& x) const;
  Eigen::VectorXd gradient(const Eigen::VectorXd& x) const;  ///< b + 2 A x
  /// x_s = -A^-1 b / 2; throws std::invalid_argument if A is singular.
  Eigen::VectorXd stationary_point() const;
  /// Throws std::invalid_argument for sizes that do not match or an A that is not symmetric.
  void validate() const;
};

class QuadraticEvaluator : public Evaluator {
 public:
  /// `parameters` names the coordinates of x (their number must be f's dimension).
  QuadraticEvaluator(QuadraticResponse f, std::vector<std::string> parameters, std::string quantity = "y",
                     double noise_sd = 0.0, int samples = 1);
  std::vector<std::string> parameters() const override { return parameters_; }
  std::vector<std::string> quantities() const override { return {quantity_}; }
  Evaluation evaluate(const Point& point) override;
  const QuadraticResponse& response() const { return f_; }
  double noise_sd() const { return noise_sd_; }

 private:
  QuadraticResponse f_;
  std::vector<std::string> parameters_;
  std::string quantity_;
  double noise_sd_;
  int samples_;
};

class DiscrepancyEvaluator : public Evaluator {
 public:
  /// `reference` must outlive this evaluator. `slope` empty: a constant offset; otherwise one entry
  /// per parameter of the reference.
  DiscrepancyEvaluator(Evaluator& reference, std::string quantity, double offset, Eigen::VectorXd slope = {});
  std::vector<std::string> parameters() const override { return reference_.parameters(); }
  std::vector<std::string> quantities() const override { return reference_.quantities(); }
  Evaluation evaluate(const Point& point) override;
  /// delta(x), the known discrepancy at x.
  double discrepancy(const std::vector<double>& x) const;

 private:
  Evaluator& reference_;
  std::string quantity_;
  double offset_;
  Eigen::VectorXd slope_;
};

/// n standard normal draws from `seed`: Box-Muller on SeededRandom, the same on every platform.
std::vector<double> standard_normal_draws(std::uint64_t seed, int n);

}  // namespace calbench::calibration
