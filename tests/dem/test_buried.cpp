// Buried spheres of a clump (dem/clump/buried.hpp): exact cases with a known depth, and on the
// paper's stalk a check that shares nothing with the grid proof: external spheres pressed onto
// the stalk's surface at random, each overlapping the kept spheres by less than the margin, never
// reach a sphere flagged as buried.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "dem/clump/buried.hpp"
#include "dem/particle/stalk.hpp"
#include "tests/dem/stalk_recipe.hpp"

using namespace calbench::dem;

TEST_CASE("A sphere inside a larger one is buried exactly as deep as their radii and offset say", "[unit]") {
  // Small sphere (0.3) offset 0.2 in a unit sphere: its surface is 1 - 0.5 = 0.5 deep at least.
  clump::ClumpShape shape;
  shape.centres = {Vec3::Zero(), Vec3(0.2, 0.0, 0.0)};
  shape.radii = {1.0, 0.3};
  const int cells = 32;
  const double grid = 0.3 * std::sqrt(2.0) / cells;  // the proof's covering radius
  CHECK(clump::buried_spheres(shape, 0.5 - grid - 1e-9, cells) == std::vector<char>{0, 1});
  // Deeper than the true depth: not buried, whatever the grid.
  CHECK(clump::buried_spheres(shape, 0.5 + 1e-9, cells) == std::vector<char>{0, 0});
  // Two equal overlapping spheres cover only part of each other.
  clump::ClumpShape pair;
  pair.centres = {Vec3::Zero(), Vec3(0.5, 0.0, 0.0)};
  pair.radii = {1.0, 1.0};
  CHECK(clump::buried_spheres(pair, 0.0) == std::vector<char>{0, 0});
  CHECK_THROWS_WITH(clump::buried_spheres(shape, -1.0), Catch::Contains("margin"));
}

TEST_CASE("Spheres buried in a chain of nested spheres all go, the outer one stays", "[unit]") {
  // c sits inside b, and b inside a: a buries both (and b alone would bury c).
  clump::ClumpShape nested;
  nested.centres = {Vec3::Zero(), Vec3(0.1, 0, 0), Vec3(0.2, 0, 0)};
  nested.radii = {1.0, 0.6, 0.3};
  CHECK(clump::buried_spheres(nested, 0.05) == std::vector<char>{0, 1, 1});
  CHECK(clump::without(nested, clump::buried_spheres(nested, 0.05)).radii == std::vector<double>{1.0});
}

TEST_CASE("On the paper's stalk, spheres pressed on the surface below the margin never reach a buried one",
          "[physics]") {
  const auto t = calbench::dem::test::cotton_stalk();
  const auto stalk = particle::build_stalk(t, t.level("paper"));
  const auto& shape = stalk.shape;
  double smallest = 1e300;
  for (double r : shape.radii) smallest = std::min(smallest, r);
  const double margin = 0.25 * smallest;
  const auto buried = clump::buried_spheres(shape, margin);
  std::size_t count = 0;
  for (std::size_t k = 0; k < buried.size(); ++k) {
    count += buried[k];
    if (buried[k]) CHECK(stalk.tissue[k] == particle::Tissue::inner);  // the epidermis is the surface
  }
  INFO("buried " << count << " of " << shape.radii.size());
  CHECK(count > 0);
  // Random probes: a sphere of radius 1-3 mm from a random direction, moved in until it overlaps the
  // kept spheres by a random depth below the margin; it must overlap no buried sphere.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0), depth(0.0, 0.999);
  std::size_t probes = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    Vec3 dir(u(rng), u(rng), u(rng));
    if (dir.norm() < 1e-3) continue;
    dir.normalize();
    const double rp = 1e-3 * (2.0 + u(rng));
    const Vec3 aim = 0.5 * Vec3(0.008 * u(rng), 0.008 * u(rng), 0.018 * u(rng));
    // Largest overlap with the kept spheres at distance s along -dir from aim + big * dir.
    auto overlap_kept = [&](const Vec3& c) {
      double o = -1e300;
      for (std::size_t k = 0; k < shape.radii.size(); ++k)
        if (!buried[k]) o = std::max(o, shape.radii[k] + rp - (c - shape.centres[k]).norm());
      return o;
    };
    const double target = depth(rng) * margin;
    double lo = 0.0, hi = 0.05;  // travel from 50 mm out: lo outside (overlap < target), hi inside
    if (overlap_kept(aim) < target) continue;  // the line misses the stalk
    for (int it = 0; it < 60; ++it) {
      const double mid = 0.5 * (lo + hi);
      (overlap_kept(aim + (0.05 - mid) * dir) < target ? lo : hi) = mid;
    }
    const Vec3 centre = aim + (0.05 - lo) * dir;
    REQUIRE(overlap_kept(centre) < margin);
    ++probes;
    for (std::size_t k = 0; k < shape.radii.size(); ++k)
      if (buried[k]) CHECK((centre - shape.centres[k]).norm() >= shape.radii[k] + rp);
  }
  CHECK(probes > 1000);
}
