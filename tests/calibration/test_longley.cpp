// Longley (1967): TOTEMP on GNPDEFL, GNP, UNEMP, ARMED, POP, YEAR with intercept, against NIST's
// certified values (Statistical Reference Datasets, "Longley", higher difficulty), quoted here as
// statsmodels records them in statsmodels/regression/tests/results/results_regression.py
// (provenance: tests/reference/README.md). The regressors are nearly collinear: X has condition
// number 4.9e9 (4.3e4 with unit columns). Normal equations solved in double (Cholesky of X'X) reach
// a relative error of 4e-8 here, the QR solver 1e-11, so 8 significant digits tell them apart.
#include <catch2/catch.hpp>

#include <cmath>
#include <iomanip>

#include "calibration/rsm/regression.hpp"
#include "calibration/table/data_table.hpp"

using namespace calbench::calibration;

namespace {
bool same_to_digits(double computed, double certified, int digits) {
  return std::abs(computed - certified) <= std::pow(10.0, -digits) * std::abs(certified);
}
}  // namespace

TEST_CASE("least squares reproduces NIST's certified Longley regression to 8 significant digits", "[statistics]") {
  const DataTable t = DataTable::read(std::string(CALBENCH_SOURCE_DIR) + "/tests/reference/longley.csv");
  REQUIRE(t.rows() == 16);
  const std::vector<std::string> names{"GNPDEFL", "GNP", "UNEMP", "ARMED", "POP", "YEAR", "const"};
  Eigen::MatrixXd x(16, 7);
  for (int j = 0; j < 6; ++j) x.col(j) = t.numeric_column(names[static_cast<std::size_t>(j)]);
  x.col(6).setOnes();
  const Eigen::VectorXd y = t.numeric_column("TOTEMP");

  const LeastSquaresFit fit = least_squares(x, y, names);
  const auto table = coefficient_table(fit, x, names);

  const double params[] = {15.0618722713733,  -0.358191792925910E-01, -2.02022980381683, -1.03322686717359,
                           -0.511041056535807E-01, 1829.15146461355, -3482258.63459582};
  const double bse[] = {84.9149257747669,  0.334910077722432E-01, 0.488399681651699, 0.214274163161675,
                        0.226073200069370, 455.478499142212,      890420.383607373};
  for (int j = 0; j < 7; ++j) {
    INFO(names[static_cast<std::size_t>(j)] << ": " << std::setprecision(15) << fit.coefficients(j) << " se "
                                            << table[static_cast<std::size_t>(j)].std_error);
    CHECK(same_to_digits(fit.coefficients(j), params[j], 8));
    CHECK(same_to_digits(table[static_cast<std::size_t>(j)].std_error, bse[j], 8));
  }
  const double ss_total = (y.array() - y.mean()).square().sum();
  CHECK(same_to_digits(1 - fit.sse / ss_total, 0.995479004577296, 8));
  CHECK(same_to_digits(fit.residual_variance(), 92936.0061673238, 8));
  CHECK(fit.residual_df() == 9);
}
