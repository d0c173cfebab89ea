#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

#include "imaging/line_fit.hpp"

namespace im = calbench::imaging;

namespace {
double tan_deg(double a) { return std::tan(a * std::numbers::pi / 180.0); }
}  // namespace

TEST_CASE("A least-squares line through exact points recovers slope and intercept with R^2 of one", "[unit]") {
  // Pixel coordinates of a 24 MP image: large offsets must not cost precision.
  std::vector<double> x, y;
  for (int i = 0; i < 500; ++i) {
    x.push_back(5000.0 + i);
    y.push_back(3000.0 - 0.4 * (5000.0 + i));
  }
  const auto fit = im::fit_line(x, y);
  CHECK(fit.slope == Approx(-0.4).epsilon(1e-12));
  CHECK(fit.intercept == Approx(3000.0).epsilon(1e-10));
  CHECK(fit.r_squared == Approx(1.0).epsilon(1e-12));
  CHECK(fit.rms_residual < 1e-8);
  CHECK(fit.points == 500);
}

TEST_CASE("Residual and R^2 of a line fit follow their definitions", "[unit]") {
  // x = 0..3, y = (1, 0, 3, 2): S_xx = 5, S_xy = 3, S_yy = 5, so slope 0.6, intercept
  // 1.5 - 0.6 * 1.5 = 0.6, SS_res = 5 - 0.6 * 3 = 3.2, R^2 = 1 - 3.2 / 5.
  const std::vector<double> x = {0, 1, 2, 3}, y = {1, 0, 3, 2};
  const auto fit = im::fit_line(x, y);
  CHECK(fit.slope == Approx(0.6));
  CHECK(fit.intercept == Approx(0.6));
  CHECK(fit.rms_residual == Approx(std::sqrt(3.2 / 4)));
  CHECK(fit.r_squared == Approx(0.36));
}

TEST_CASE("A line fit refuses mismatched, too few or vertical points", "[unit]") {
  CHECK_THROWS_AS(im::fit_line(std::vector<double>{1, 2}, std::vector<double>{1}), std::invalid_argument);
  CHECK_THROWS_AS(im::fit_line(std::vector<double>{1}, std::vector<double>{1}), std::invalid_argument);
  CHECK_THROWS_AS(im::fit_line(std::vector<double>{2, 2, 2}, std::vector<double>{1, 2, 3}), std::invalid_argument);
}

TEST_CASE("Both sides of an exact triangular profile give their angles, whatever the apex and toe do", "[unit]") {
  // A 30/40 deg triangle whose top 10% is flattened and whose toes have flat tails: the band
  // (15%-85% of the height) must see only the straight parts.
  const double height = 200.0, apex = 600.0;
  std::vector<double> x, h;
  for (double xi = 0.0; xi <= 1200.0; xi += 1.0) {
    const double left = (xi - (apex - height / tan_deg(30))) * tan_deg(30);
    const double right = ((apex + height / tan_deg(40)) - xi) * tan_deg(40);
    double hi = std::min(left, right);
    hi = std::min(hi, 0.9 * height);
    hi = std::max(hi, 5.0);  // tails at the toes
    x.push_back(xi);
    h.push_back(hi);
  }
  const auto fit = im::fit_profile_sides(x, h, {}, "triangle");
  CHECK(fit.left.angle_deg == Approx(30.0).margin(1e-9));
  CHECK(fit.right.angle_deg == Approx(40.0).margin(1e-9));
  CHECK(fit.angle_deg() == Approx(35.0).margin(1e-9));
  CHECK(fit.height == Approx(0.9 * height));
}

TEST_CASE("Selecting the band by x, not by height, keeps the side fit of a rough profile unbiased", "[statistics]") {
  // Regression test for the flattening found on synthetic piles: with noise on the height,
  // keeping points by height truncates the noise at both ends of the band. Over 200 noisy
  // profiles (sd 6 px on a 200 px high, 30 deg side) the mean angle must lie within 4 standard
  // errors of 30 deg.
  std::mt19937_64 random(7);
  std::normal_distribution<double> noise(0.0, 6.0);
  const int n = 200;
  double sum = 0.0, sum2 = 0.0;
  for (int k = 0; k < n; ++k) {
    std::vector<double> x, h;
    for (double xi = 0.0; xi <= 1000.0; xi += 1.0) {
      const double line = std::max(0.0, std::min(xi * tan_deg(30), (1000.0 - xi) * tan_deg(30)));
      x.push_back(xi);
      h.push_back(std::max(0.0, line + noise(random)));
    }
    const auto fit = im::fit_profile_sides(x, h, {}, "noisy");
    sum += fit.left.angle_deg;
    sum2 += fit.left.angle_deg * fit.left.angle_deg;
  }
  const double mean = sum / n, sd = std::sqrt((sum2 - n * mean * mean) / (n - 1));
  INFO("mean " << mean << " sd " << sd);
  CHECK(std::fabs(mean - 30.0) <= 4.0 * sd / std::sqrt(n));
}

TEST_CASE("The apex and toe band rejects fractions out of range or out of order, naming the key", "[unit]") {
  const std::vector<double> x = {0, 1, 2}, h = {0, 1, 0};
  try {
    im::fit_profile_sides(x, h, {0.6, 0.55}, "config.toml");
    FAIL("no exception");
  } catch (const std::invalid_argument& e) {
    CHECK_THAT(e.what(), Catch::Contains("config.toml") && Catch::Contains("toe_fraction"));
  }
  CHECK_THROWS_WITH(im::fit_profile_sides(x, h, {0.1, 1.5}, "here"), Catch::Contains("apex_fraction"));
  CHECK_THROWS_WITH(im::fit_profile_sides(x, h, {}, "tiny"), Catch::Contains("tiny") && Catch::Contains("left side"));
}
