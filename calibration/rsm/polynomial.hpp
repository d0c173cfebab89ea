#pragma once
// Polynomial response-surface models: a model is a list of terms, each term a product of factor
// powers. The intercept is the term with all powers zero. Coefficients are in whatever units the
// inputs are given (coded or actual); rsm/actual_units converts between the two.
#include <Eigen/Dense>
#include <string>
#include <vector>

namespace calbench::calibration {

struct Term {
  std::vector<int> powers;  ///< exponent of each factor, size = number of factors

  int order() const;          ///< sum of the powers (0 for the intercept)
  bool is_intercept() const { return order() == 0; }
  /// True if `other` is contained in this term (every power <= this one's), i.e. this term's
  /// hierarchy parent when the orders differ. Used by hierarchical model reduction.
  bool contains(const Term& other) const;
  bool operator==(const Term& other) const { return powers == other.powers; }
};

/// Design-Expert style name: "Intercept", "X1", "X1X2", "X1^2", "X1^2X2" (factor names joined).
std::string term_name(const Term& term, const std::vector<std::string>& factor_names);

enum class ModelOrder { linear, two_factor_interaction, quadratic, cubic };

/// Terms in Design-Expert's order: intercept, main effects, two-factor interactions (X1X2, X1X3,
/// X2X3, ...), pure quadratics, then (cubic) the remaining third-order terms.
std::vector<Term> standard_terms(int factors, ModelOrder order);

/// Parses a user term list such as "1,X1,X2,X1*X2,X1^2" (or "X1X2", "A*B") against the factor
/// names. "1" or "Intercept" is the intercept; it is added if absent. Throws std::invalid_argument
/// naming the term that cannot be read.
std::vector<Term> parse_terms(const std::string& spec, const std::vector<std::string>& factor_names);

/// Parses "linear", "2fi", "quadratic", "cubic"; throws std::invalid_argument otherwise.
ModelOrder parse_model_order(const std::string& name);

/// Row i, column t: term t evaluated at row i of x (rows = runs, columns = factors).
Eigen::MatrixXd model_matrix(const std::vector<Term>& terms, const Eigen::MatrixXd& x);

struct PolynomialModel {
  std::vector<std::string> factor_names;
  std::vector<Term> terms;
  Eigen::VectorXd coefficients;  ///< one per term

  double predict(const Eigen::VectorXd& x) const;
  Eigen::VectorXd predict_rows(const Eigen::MatrixXd& x) const;  ///< one prediction per row of x
  Eigen::VectorXd gradient(const Eigen::VectorXd& x) const;
  Eigen::MatrixXd hessian(const Eigen::VectorXd& x) const;
  /// "Y = 57.52 - 71.21 X1 + ..." with `digits` significant digits per coefficient.
  std::string equation(const std::string& response = "Y", int digits = 4) const;
};

}  // namespace calbench::calibration
