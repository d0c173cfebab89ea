// The factory's size report (bench/lab/size_delivery.*) against hand-computed values.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <stdexcept>

#include "bench/lab/size_delivery.hpp"

using calbench::lab::size_delivery;

TEST_CASE("The KS distance of a handful of factors is the largest step from the uniform CDF", "[unit]") {
  // Uniform on [0, 1]; sorted 0.1, 0.2, 0.9: the steps i/n - F(x_i) and F(x_i) - (i-1)/n are
  // 0.233, 0.1; 0.467, -0.133; 0.1, 0.233 -> D = 2/3 - 0.2.
  const auto d = size_delivery({0.9, 0.1, 0.2}, 0.0, 1.0, 2);
  CHECK(d.ks_distance == Approx(2.0 / 3.0 - 0.2));
  CHECK(d.mean == Approx(0.4));
  CHECK(d.counts == std::vector<std::size_t>{2, 1});
  CHECK(d.bin_edges == std::vector<double>{0.0, 0.5, 1.0});
}

TEST_CASE("A sample of the law passes the KS test and a sample of small stalks fails it", "[statistics]") {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> law(0.5, 1.0), small(0.5, 0.8);
  std::vector<double> fair, biased;
  for (int k = 0; k < 700; ++k) {
    fair.push_back(law(rng));
    biased.push_back(small(rng));
  }
  const auto a = size_delivery(fair, 0.5, 1.0);
  const auto b = size_delivery(biased, 0.5, 1.0);
  // Asymptotic p-values: a true sample falls below 1e-3 once in a thousand seeds.
  CHECK(a.ks_p_value > 1e-3);
  // Uniform on [0.5, 0.8] against [0.5, 1]: D = 1 - 0.6 = 0.4 in the limit.
  CHECK(b.ks_distance == Approx(0.4).margin(0.05));
  CHECK(b.ks_p_value < 1e-20);
  CHECK(a.declared_mean == 0.75);
}

TEST_CASE("Factors outside the declared law are an error naming the factor and the law", "[unit]") {
  CHECK_THROWS_WITH(size_delivery({0.4}, 0.5, 1.0), Catch::Contains("0.4") && Catch::Contains("[0.500000, 1.000000]"));
  CHECK_THROWS_AS(size_delivery({}, 1.0, 0.5), std::invalid_argument);
  const auto point = size_delivery({1.0, 1.0}, 1.0, 1.0);
  CHECK(point.ks_distance == 0.0);
  CHECK(point.counts.front() == 2);
}
