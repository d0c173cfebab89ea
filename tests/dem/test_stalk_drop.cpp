// A stalk clump from dem/particle/stalk.hpp, dropped tilted onto a plane through Simulation's
// clump API, comes to rest lying on its side.
#include <catch2/catch.hpp>
#include <cmath>

#include "dem/particle/stalk.hpp"
#include "tests/dem/helpers.hpp"
#include "tests/dem/stalk_recipe.hpp"

using namespace calbench::dem;
using namespace calbench::dem::particle;

TEST_CASE("A stalk clump dropped tilted onto a plane comes to rest lying on its side", "[physics]") {
  const auto t = test::cotton_stalk();
  for (const char* level : {"coarse", "medium"}) {
    const auto p = build_stalk(t, t.level(level));
    material::PairParameters pair;
    pair.restitution = 0.3;
    pair.sliding_friction = 0.5;
    pair.rolling_friction = 0.1;
    Simulation sim(test::table(pair), test::law("hertz", "hertz_mindlin", "mindlin", "epsd"));
    sim.add_wall(test::floor_plane());
    // Axis 60 degrees from the vertical, beyond the 26.6 degrees at which a flat-ended cylinder
    // of this aspect ratio tips over; lowest point 2 mm above the plane.
    const Quaternion tilt(Eigen::AngleAxisd(60.0 * M_PI / 180.0, Vec3::UnitX()));
    double lowest = 1e9;
    for (std::size_t i = 0; i < p.shape.radii.size(); ++i)
      lowest = std::min(lowest, (tilt * (p.shape.centres[i] - p.mass.centre)).z() - p.shape.radii[i]);
    sim.add_clump(p.shape, 0, Vec3(0, 0, 2e-3 - lowest), tilt);
    sim.set_time_step(0.2 * sim.rayleigh_time());
    sim.run(static_cast<std::size_t>(1.0 / sim.time_step()));

    const auto& c = sim.clumps();
    const auto& s = sim.spheres();
    // The cylinder axis in space: from the first layer's axial sphere to the last one's.
    const std::size_t first = c.first_sphere[0], last = first + c.sphere_count[0] - 1;
    const std::size_t last_axial = level == std::string("coarse") ? last : last - 6;
    const Vec3 axis = (s.position[last_axial] - s.position[first]).normalized();
    const double height = c.position[0].z();
    INFO(level << ": axis z component " << axis.z() << ", centre height " << height * 1e3 << " mm, kinetic energy "
               << sim.kinetic_energy() << " J, potential at rest " << c.mass[0] * 9.81 * height << " J");
    CHECK(std::abs(axis.z()) < 0.01);                        // within 0.6 degrees of horizontal
    CHECK(height < 0.6 * 10e-3);                             // on its side, not on an end
    CHECK(sim.kinetic_energy() < 1e-6 * c.mass[0] * 9.81 * height);  // at rest
  }
}

namespace {

// Sets `p` on the plane with its axis `tilt_deg` from the vertical, its lowest point 0.2 mm up,
// lets it go and returns the height of its centre of mass after `seconds`.
double height_after_release(const StalkParticle& p, double tilt_deg, double seconds) {
  material::PairParameters pair;
  pair.restitution = 0.3;
  pair.sliding_friction = 0.5;
  pair.rolling_friction = 0.1;
  Simulation sim(test::table(pair), test::law("hertz", "hertz_mindlin", "mindlin", "epsd"));
  sim.add_wall(test::floor_plane());
  const Quaternion tilt(Eigen::AngleAxisd(tilt_deg * M_PI / 180.0, Vec3::UnitX()));
  double lowest = 1e9;
  for (std::size_t i = 0; i < p.shape.radii.size(); ++i)
    lowest = std::min(lowest, (tilt * (p.shape.centres[i] - p.mass.centre)).z() - p.shape.radii[i]);
  sim.add_clump(p.shape, 0, Vec3(0, 0, 0.2e-3 - lowest), tilt);
  sim.set_time_step(0.2 * sim.rayleigh_time());
  sim.run(static_cast<std::size_t>(seconds / sim.time_step()));
  return sim.clumps().position[0].z();
}

}  // namespace

TEST_CASE("The paper level stands on its flat end below the tipping angle atan(D/L) and the coarse chain does not",
          "[physics]") {
  // A flat-ended cylinder on its rim tips over beyond atan(R / (L/2)) = atan(10/20) = 26.6 deg.
  // The paper level's end discs reproduce that; the coarse level's rounded chain has no base.
  auto t = test::cotton_stalk();
  t.levels.push_back(Level{"paper", "shell_and_core", {1e-3, 1.1e-3, 2e-3, 2e-3, 1.5e-3}, {}});
  const auto paper = build_stalk(t, t.level("paper"));
  const double below = height_after_release(paper, 22.0, 0.4), beyond = height_after_release(paper, 31.0, 0.4);
  const double chain = height_after_release(build_stalk(t, t.level("coarse")), 10.0, 0.4);
  INFO("centre heights: paper at 22 deg " << below * 1e3 << " mm, at 31 deg " << beyond * 1e3
                                          << " mm; coarse at 10 deg " << chain * 1e3 << " mm");
  CHECK(below > 9e-3);   // upright: 10 mm
  CHECK(beyond < 6e-3);  // on its side: 5 mm
  CHECK(chain < 6e-3);
}
