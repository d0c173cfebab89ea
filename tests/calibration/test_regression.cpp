#include <catch2/catch.hpp>

#include <cmath>

#include "calibration/rsm/regression.hpp"

using namespace calbench::calibration;

TEST_CASE("a straight line through four points has the closed-form estimates, errors, p and CI",
          "[statistics]") {
  // Residual df = 2, where Student's t has closed forms: P(|T| > t) = 1 - t / sqrt(t^2 + 2) and
  // t_{0.975} = 0.95 / sqrt(2 * 0.975 * 0.025).
  Eigen::MatrixXd x(4, 2);
  x << 1, 0, 1, 1, 1, 2, 1, 4;
  Eigen::VectorXd y(4);
  y << 1.0, 2.9, 5.2, 8.8;
  const LeastSquaresFit fit = least_squares(x, y, {"Intercept", "x"});
  const auto rows = coefficient_table(fit, x, {"Intercept", "x"});

  const Eigen::VectorXd u = x.col(1);
  const double xbar = u.mean(), ybar = y.mean();
  const double sxx = (u.array() - xbar).square().sum();
  const double sxy = ((u.array() - xbar) * (y.array() - ybar)).sum();
  const double slope = sxy / sxx, intercept = ybar - slope * xbar;
  const double sse = (y.array() - intercept - slope * u.array()).square().sum();
  const double sigma = std::sqrt(sse / 2);
  CHECK(fit.coefficients(1) == Approx(slope).epsilon(1e-13));
  CHECK(fit.coefficients(0) == Approx(intercept).epsilon(1e-13));
  CHECK(fit.sse == Approx(sse).epsilon(1e-12));
  CHECK(rows[1].std_error == Approx(sigma / std::sqrt(sxx)).epsilon(1e-12));
  CHECK(rows[0].std_error == Approx(sigma * std::sqrt(0.25 + xbar * xbar / sxx)).epsilon(1e-12));
  for (const auto& r : rows) {
    INFO(r.term);
    CHECK(r.t == Approx(r.estimate / r.std_error));
    CHECK(r.p == Approx(1 - std::abs(r.t) / std::sqrt(r.t * r.t + 2)).epsilon(1e-10));
    const double t975 = 0.95 / std::sqrt(2 * 0.975 * 0.025);
    CHECK(r.ci_low == Approx(r.estimate - t975 * r.std_error).epsilon(1e-10));
    CHECK(r.ci_high == Approx(r.estimate + t975 * r.std_error).epsilon(1e-10));
  }
  CHECK(std::isnan(rows[0].vif));
  CHECK(rows[1].vif == Approx(1.0));  // one regressor: nothing to be collinear with
  CHECK(fit.leverage.sum() == Approx(2.0));
}

TEST_CASE("the variance inflation factor of two correlated regressors is 1 / (1 - r^2)", "[statistics]") {
  Eigen::MatrixXd x(6, 3);
  x.col(0).setOnes();
  x.col(1) << -1, -0.5, 0, 0.5, 1, 2;
  x.col(2) << -0.8, -0.7, 0.3, 0.2, 1.4, 1.5;
  Eigen::VectorXd y(6);
  y << 1, 2, 2, 3, 5, 6;
  const LeastSquaresFit fit = least_squares(x, y, {"1", "a", "b"});
  const auto rows = coefficient_table(fit, x, {"1", "a", "b"});
  const Eigen::ArrayXd a = x.col(1).array() - x.col(1).mean(), b = x.col(2).array() - x.col(2).mean();
  const double r = (a * b).sum() / std::sqrt(a.square().sum() * b.square().sum());
  CHECK(rows[1].vif == Approx(1 / (1 - r * r)).epsilon(1e-12));
  CHECK(rows[2].vif == Approx(1 / (1 - r * r)).epsilon(1e-12));
}

TEST_CASE("an aliased column is refused, naming it", "[statistics]") {
  // A 2^2 factorial cannot tell A^2 from the intercept (A^2 = 1 at every run), nor C = A + B from A and B.
  Eigen::MatrixXd x(4, 4);
  x << 1, -1, -1, 1,  //
      1, 1, -1, 1,    //
      1, -1, 1, 1,    //
      1, 1, 1, 1;
  const Eigen::VectorXd y = Eigen::Vector4d(1, 2, 3, 5);
  CHECK_THROWS_WITH(least_squares(x, y, {"Intercept", "A", "B", "A^2"}),
                    Catch::Contains("aliased term(s) A^2") && !Catch::Contains("B,"));
  Eigen::MatrixXd z(4, 4);
  z.leftCols(3) = x.leftCols(3);
  z.col(3) = 1e6 * (x.col(1) + x.col(2));  // scale does not hide an alias
  CHECK_THROWS_WITH(least_squares(z, y, {"Intercept", "A", "B", "C"}), Catch::Contains("aliased term(s) C"));
  Eigen::MatrixXd zero = x;
  zero.col(2).setZero();
  CHECK_THROWS_WITH(least_squares(zero, y, {"Intercept", "A", "B", "A^2"}),
                    Catch::Contains("aliased term(s) B, A^2"));
}

TEST_CASE("fewer runs than terms is refused with both counts", "[statistics]") {
  Eigen::MatrixXd x(3, 4);
  x.setRandom();
  CHECK_THROWS_WITH(least_squares(x, Eigen::Vector3d(1, 2, 3), {"a", "b", "c", "d"}),
                    Catch::Contains("too few runs") && Catch::Contains("3 runs") && Catch::Contains("4 terms"));
}

TEST_CASE("leverages of a least-squares fit sum to the number of parameters and match the hat matrix",
          "[statistics]") {
  Eigen::MatrixXd x(7, 3);
  x.col(0).setOnes();
  x.col(1) << 0, 1, 2, 3, 4, 5, 9;
  x.col(2) = x.col(1).array().square();
  Eigen::VectorXd y(7);
  y << 1, 1.5, 3.8, 9.1, 16.5, 24.2, 80;
  const LeastSquaresFit fit = least_squares(x, y, {"1", "x", "x^2"});
  CHECK(fit.leverage.sum() == Approx(3.0).epsilon(1e-12));
  const Eigen::MatrixXd hat = x * (x.transpose() * x).inverse() * x.transpose();
  CHECK((hat.diagonal() - fit.leverage).cwiseAbs().maxCoeff() < 1e-10);
  CHECK((fit.fitted - hat * y).cwiseAbs().maxCoeff() < 1e-9);
  CHECK((fit.covariance_unscaled - (x.transpose() * x).inverse()).cwiseAbs().maxCoeff() < 1e-10);
}
