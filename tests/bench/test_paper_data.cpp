#include <catch2/catch.hpp>

#include <cmath>

#include "bench/paper/paper_data.hpp"

using namespace calbench;

TEST_CASE("the embedded paper data read back as Tables 1 and 2 and eq. (10)-(11) print them", "[unit]") {
  const auto p = paper::load_paper_data();
  CHECK(p.table1.stalk_density == 326.0);
  CHECK(p.table1.stalk_youngs_modulus == 4.34e9);
  CHECK(p.table1.stalk_steel_restitution == 0.56);
  REQUIRE(p.factors.size() == 3);
  CHECK(p.factors[0].low == 0.16);
  CHECK(p.factors[2].high == 0.20);
  // Table 2's axial levels are the factorial ones pushed out to the rotatable alpha, to 2 decimals,
  // except X2 at +alpha: 0.55 + 1.68179 * 0.10 = 0.718, printed 0.71 (a slip of the paper, noted in
  // paper.toml). The designed runs used 0.718 if Design-Expert laid them out.
  for (std::size_t f = 0; f < 3; ++f) {
    CHECK(p.factor_levels[f][0] == Approx(p.factors[f].to_actual(-p.alpha_exact)).margin(0.0051));
    if (f != 1) CHECK(p.factor_levels[f][4] == Approx(p.factors[f].to_actual(p.alpha_exact)).margin(0.0051));
  }
  CHECK(p.factors[1].to_actual(p.alpha_exact) - p.factor_levels[1][4] == Approx(0.0082).margin(0.0001));
  CHECK(p.alpha_exact == Approx(std::pow(8.0, 0.25)).epsilon(1e-15));
  CHECK(p.target_deg == 26.45);
  CHECK(p.repose_angle.sd == 0.57);
  CHECK(p.repose_angle.n == 20);
  REQUIRE(p.verification_deg.size() == 5);
  double mean = 0;
  for (double v : p.verification_deg) mean += v / 5;
  CHECK(mean == Approx(p.verification_mean_deg).margin(0.005));
  CHECK(p.notes.size() >= 5);
}

TEST_CASE("eq. (10) at the paper's optimum predicts the 26.46 degrees the paper implies", "[unit]") {
  const auto p = paper::load_paper_data();
  Eigen::Vector3d x(p.optimum[0], p.optimum[1], p.optimum[2]);
  CHECK(p.eq10.predict(x) == Approx(26.46).margin(0.01));
}

TEST_CASE("a data folder without the paper's files is an error naming the path", "[unit]") {
  CHECK_THROWS_WITH(paper::load_paper_data("/nonexistent"), Catch::Contains("/nonexistent/paper.toml"));
}
