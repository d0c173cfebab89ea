// The neutral case of the bond model: a simulation without bonds must give, bit for bit, what the
// code without the bond model gives. The fingerprints are pinned in tests/dem/golden/ (one file a
// case, tests/support/golden.hpp), recorded on x86-64 with GCC 12 in Release. They move with the
// force loop's summation order or another compiler: to re-pin such an intended change, regenerate
// them (CALBENCH_REGENERATE=1) from a build WITHOUT the change first, then check the change keeps them.
#include <catch2/catch.hpp>
#include <cstdint>
#include <algorithm>
#include <cstdio>
#include <string>

#include "dem/particle/stalk.hpp"
#include "dem/particles/insertion.hpp"
#include "tests/dem/helpers.hpp"
#include "tests/dem/stalk_recipe.hpp"
#include "tests/support/golden.hpp"

using namespace calbench::dem;

namespace {

// FNV-1a over the bytes of the dynamic state that a force or an integration error would touch.
std::uint64_t fingerprint(const Simulation& sim) {
  std::uint64_t h = 1469598103934665603ULL;
  auto mix = [&](const void* data, std::size_t size) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t k = 0; k < size; ++k) h = (h ^ p[k]) * 1099511628211ULL;
  };
  const auto& s = sim.spheres();
  for (const auto* field : {&s.position, &s.velocity, &s.angular_velocity, &s.force, &s.torque})
    mix(field->data(), field->size() * sizeof(Vec3));
  mix(s.id.data(), s.id.size() * sizeof(std::uint64_t));
  for (std::size_t w = 0; w < sim.walls().size(); ++w) {
    const Vec3 f = sim.wall_force(w);
    mix(f.data(), sizeof(Vec3));
  }
  return h;
}

std::string hex(std::uint64_t v) {
  char text[32];
  std::snprintf(text, sizeof text, "0x%016llx", static_cast<unsigned long long>(v));
  return text;
}

material::PairParameters pair() {
  material::PairParameters p;
  p.restitution = 0.45;
  p.sliding_friction = 0.5;
  p.rolling_friction = 0.1;
  return p;
}

}  // namespace

TEST_CASE("Free spheres settling with spatial sorting and no bonds give their pinned state bit for bit",
          "[regression]") {
  Simulation sim(test::table(pair()), test::law("hertz", "hertz_mindlin", "mindlin", "cdt"));
  sim.add_wall(test::floor_plane());
  particles::InsertionRegion region;
  region.lo = Vec3(-0.01, -0.01, 0.0);
  region.hi = Vec3(0.01, 0.01, 0.015);
  const auto placed = particles::random_placements(region, {1.5e-3, 0.5, 1.0}, 150, 5);
  REQUIRE(placed.size() == 150);
  for (const auto& p : placed) sim.add_sphere(p.position, p.radius, 0);
  sim.set_spatial_sorting(true);
  sim.set_time_step(0.2 * sim.rayleigh_time());
  sim.run(20000);
  INFO("fingerprint " << hex(fingerprint(sim)) << " after " << sim.step_count() << " steps, "
                      << sim.pair_contact_count() << " contacts");
  REQUIRE(sim.pair_contact_count() > 50);  // the run exercised the contact law
  const std::string actual = hex(fingerprint(sim));
  CHECK(actual == calbench::test::golden(calbench::test::golden_file("dem", "free_spheres_settling.txt"),
                                         "fingerprint", actual));
}

TEST_CASE("Stalk clumps dropped on a plate with no bonds give their pinned state bit for bit", "[regression]") {
  const auto t = test::cotton_stalk();
  const auto p = particle::build_stalk(t, t.level("medium"));
  Simulation sim(test::table(pair()), test::law("hertz", "hertz_mindlin", "mindlin", "epsd"));
  sim.add_wall(test::floor_plane());
  // Three tilted stalks stacked loosely, the lowest point of each 1 mm above what is below it.
  double floor_height = 0.0;
  for (int k = 0; k < 3; ++k) {
    const Quaternion tilt(Eigen::AngleAxisd(0.5 + k, Vec3(1, 0.3 * k, 0).normalized()));
    double lowest = 1e9, highest = -1e9;
    for (std::size_t i = 0; i < p.shape.radii.size(); ++i) {
      const double z = (tilt * (p.shape.centres[i] - p.mass.centre)).z();
      lowest = std::min(lowest, z - p.shape.radii[i]);
      highest = std::max(highest, z + p.shape.radii[i]);
    }
    sim.add_clump(p.shape, 0, Vec3(0.004 * k, 0.0, floor_height + 1e-3 - lowest), tilt);
    floor_height += 1e-3 + highest - lowest;
  }
  sim.set_time_step(0.2 * sim.rayleigh_time());
  sim.run(25000);
  INFO("fingerprint " << hex(fingerprint(sim)) << " after " << sim.step_count() << " steps, "
                      << sim.pair_contact_count() << " contacts, " << sim.wall_contact_count() << " wall contacts");
  REQUIRE(sim.wall_contact_count() > 0);
  const std::string actual = hex(fingerprint(sim));
  CHECK(actual == calbench::test::golden(calbench::test::golden_file("dem", "stalk_clumps_dropped.txt"),
                                         "fingerprint", actual));
}
