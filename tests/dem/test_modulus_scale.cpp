// The reduced-modulus time-scale knob (material::PairTable::scale_moduli): how far the results it
// is meant for move when contacts are made 10x and 100x softer to take larger time steps.
#include <catch2/catch.hpp>

#include <cmath>
#include <iostream>
#include <vector>

#include "dem/particles/insertion.hpp"
#include "tests/dem/helpers.hpp"

using namespace calbench::dem;

namespace {

struct PileResult {
  double time_step;       // [s]
  double mean_height;     // [m] centroid height of the settled bed: its packing
  double max_overlap;     // [m] deepest sphere-floor overlap: how soft the contacts are
  double steps;
};

// 250 spheres (r 1.25-2.5 mm) rained into a 50 mm steel cylinder and settled for 0.5 s.
PileResult settle(double youngs_modulus, double scale, std::uint64_t seed = 3) {
  material::PairParameters pair;
  pair.restitution = 0.45;
  pair.sliding_friction = 0.47;
  pair.rolling_friction = 0.16;
  auto table = test::table(pair, test::stalk(youngs_modulus));
  table.scale_moduli(scale);
  Simulation sim(table, contact::ContactLaw{});
  sim.add_wall(test::floor_plane());
  walls::Wall wall;
  walls::Cylinder c;
  c.radius = 0.025;
  c.axial_min = 0.0;
  wall.shape = c;
  wall.material = 1;
  sim.add_wall(wall);
  particles::InsertionRegion region;
  region.lo = Vec3(0, 0, 0.0);
  region.hi = Vec3(0, 0, 0.08);
  region.cylinder_radius = 0.025;
  for (const auto& p : particles::random_placements(region, {2.5e-3, 0.5, 1.0}, 250, seed)) sim.add_sphere(p.position, p.radius, 0);
  sim.set_time_step(0.2 * sim.rayleigh_time());
  const auto steps = static_cast<std::size_t>(0.5 / sim.time_step());
  sim.run(steps);
  double height = 0.0, overlap = 0.0;
  for (std::size_t i = 0; i < sim.spheres().size(); ++i) {
    height += sim.spheres().position[i].z();
    overlap = std::max(overlap, sim.spheres().radius[i] - sim.spheres().position[i].z());
  }
  return {sim.time_step(), height / static_cast<double>(sim.spheres().size()), overlap, static_cast<double>(steps)};
}

}  // namespace

TEST_CASE("Reducing the moduli 10x and 100x lengthens the step as the square root and barely moves a settled bed",
          "[physics]") {
  const PileResult stiff = settle(1e8, 1.0), tenth = settle(1e8, 0.1), hundredth = settle(1e8, 0.01);
  for (const auto& [name, r] : {std::pair{"E = 1e8 Pa", stiff}, {"x 0.1", tenth}, {"x 0.01", hundredth}})
    std::cout << "  modulus " << name << ": step " << r.time_step << " s (" << r.steps << " steps), bed centroid "
              << 1e3 * r.mean_height << " mm, deepest floor overlap " << 1e6 * r.max_overlap << " um\n";
  CHECK(tenth.time_step / stiff.time_step == Approx(std::sqrt(10.0)).epsilon(1e-9));
  CHECK(hundredth.time_step / stiff.time_step == Approx(10.0).epsilon(1e-9));
  // Under the bed's weight the overlap grows as factor^(-2/3): 4.6x per decade.
  CHECK(tenth.max_overlap / stiff.max_overlap == Approx(std::pow(10.0, 2.0 / 3.0)).epsilon(0.25));
  // What the knob is for: the packing of a settled bed. The bound is the scatter of repeated pours
  // (other random insertions, same modulus), measured here, not a tuned tolerance.
  std::vector<double> pours;
  for (std::uint64_t seed = 10; seed < 15; ++seed) pours.push_back(settle(1e8, 0.01, seed).mean_height);
  double mean = 0.0, ss = 0.0;
  for (double h : pours) mean += h / static_cast<double>(pours.size());
  for (double h : pours) ss += (h - mean) * (h - mean);
  const double scatter = std::sqrt(ss / static_cast<double>(pours.size() - 1));
  std::cout << "  scatter of 5 pours at x 0.01: sd " << 1e3 * scatter << " mm (" << 100 * scatter / mean << " %)\n";
  CHECK(std::abs(tenth.mean_height - stiff.mean_height) < 3.0 * std::sqrt(2.0) * scatter);
  CHECK(std::abs(hundredth.mean_height - stiff.mean_height) < 3.0 * std::sqrt(2.0) * scatter);
  CHECK_THROWS_AS(material::PairTable{}.scale_moduli(2.0), std::invalid_argument);
}
