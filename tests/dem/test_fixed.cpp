// Frozen bodies: a fixed sphere or clump is an immovable obstacle, like a wall made of particles
// (the paved chassis of the paper's repose test, section 2.4).
#include <catch2/catch.hpp>

#include <cmath>

#include "tests/dem/helpers.hpp"

using namespace calbench::dem;

namespace {

struct Bounce {
  double ratio;     // rebound over approach speed
  double duration;  // [s] time in contact
  Vec3 obstacle_moved;
};

// A sphere moving head-on onto a fixed sphere of the same size, without gravity.
Bounce bounce(const std::string& damping, double restitution) {
  material::PairParameters pair;
  pair.restitution = restitution;
  pair.sliding_friction = 0.5;
  Simulation sim(test::table(pair), test::law("hertz", damping, "mindlin", "none"));
  sim.set_gravity(Vec3::Zero());
  const double r = 5e-3, v0 = 1.0;
  const auto below = sim.add_sphere(Vec3(0, 0, 0), r, 0);
  sim.fix_sphere(below);
  const auto mover = sim.add_sphere(Vec3(0, 0, 2 * r + 1e-4), r, 0, Vec3(0, 0, -v0));
  sim.set_time_step(0.02 * sim.rayleigh_time());
  std::size_t touching = 0;
  while (sim.spheres().position[mover].z() < 2 * r + 2e-4) {
    sim.step();
    touching += sim.pair_contact_count();
  }
  return {sim.spheres().velocity[mover].z() / v0, touching * sim.time_step(), sim.spheres().position[below]};
}

}  // namespace

TEST_CASE("A sphere bounces off a fixed sphere as off an immovable body: its own mass sets the contact time",
          "[physics]") {
  // Hertz contact time t = 2.868 (m*^2 / (R* E*^2 v))^(1/5) with m* the mover's mass alone (a
  // free partner of equal mass would halve m* and shorten the contact by 2^(2/5) = 1.32).
  const double r = 5e-3, m = 326.0 * 4.0 / 3.0 * M_PI * r * r * r;
  const double e_star = 1e7 / (2.0 * (1.0 - 0.35 * 0.35)), r_star = r / 2.0;
  const double hertz_time = 2.868 * std::pow(m * m / (r_star * e_star * e_star * 1.0), 0.2);
  const Bounce elastic = bounce("none", 0.5);
  CHECK(elastic.ratio == Approx(1.0).margin(1e-3));
  CHECK(elastic.duration == Approx(hertz_time).epsilon(0.01));
  CHECK(elastic.obstacle_moved.isZero(0.0));
  for (double e : {0.2, 0.56, 0.9}) {
    const Bounce damped = bounce("hertz_mindlin", e);
    INFO("e = " << e << ": rebound ratio " << damped.ratio);
    CHECK(damped.ratio == Approx(e).epsilon(0.01));
  }
}

TEST_CASE("A fixed clump stays put under gravity and a load, and a checkpoint keeps it fixed", "[unit]") {
  material::PairParameters pair;
  pair.restitution = 0.3;
  pair.sliding_friction = 0.5;
  Simulation sim(test::table(pair), contact::ContactLaw{});
  clump::ClumpShape dumbbell;  // three spheres in a ring: a pocket for the falling one
  for (int k = 0; k < 3; ++k) {
    dumbbell.centres.push_back(Vec3(5e-3 * std::cos(2.0 * M_PI * k / 3.0), 5e-3 * std::sin(2.0 * M_PI * k / 3.0), 0));
    dumbbell.radii.push_back(4e-3);
  }
  const auto base = sim.add_clump(dumbbell, 0, Vec3(0, 0, 0));
  sim.fix_clump(base);
  const auto falling = sim.add_sphere(Vec3(0, 0, 0.02), 4e-3, 0);
  sim.set_time_step(0.2 * sim.rayleigh_time());
  const Vec3 base_position = sim.clumps().position[base];
  const auto base_orientation = sim.clumps().orientation[base].coeffs();
  sim.run(4000);
  const auto state = sim.save_state();
  sim.run(4000);
  CHECK(sim.clumps().position[base] == base_position);
  CHECK(sim.clumps().orientation[base].coeffs() == base_orientation);
  CHECK(sim.clumps().velocity[base].isZero(0.0));
  // The falling sphere came to rest on the clump, above it.
  CHECK(sim.spheres().position[falling].z() > 3e-3);
  CHECK(sim.spheres().velocity[falling].norm() < 1e-3);
  Simulation again(test::table(pair), contact::ContactLaw{});
  again.add_clump(dumbbell, 0, Vec3(0, 0, 0));
  again.add_sphere(Vec3(0, 0, 0.02), 4e-3, 0);
  again.set_time_step(sim.time_step());
  again.load_state(state);
  again.run(4000);
  CHECK(again.spheres().position[falling] == sim.spheres().position[falling]);
  CHECK(again.clumps().fixed[base] == 1);
  CHECK_THROWS_AS(sim.fix_clump(7), std::invalid_argument);
  CHECK_THROWS_AS(sim.fix_sphere(sim.clumps().first_sphere[base]), std::invalid_argument);
}
