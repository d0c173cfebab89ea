// A stalk clump from dem/particle/stalk.hpp, dropped tilted onto a plane through Simulation's
// clump API, comes to rest lying on its side.
#include <catch2/catch.hpp>
#include <cmath>

#include "dem/particle/stalk.hpp"
#include "tests/dem/helpers.hpp"

using namespace calbench::dem;
using namespace calbench::dem::particle;

namespace {

StalkTemplate stalk_levels() {
  StalkTemplate t;
  t.name = "cotton_stalk";
  t.length = 20e-3;
  t.diameter = 10e-3;
  t.density = 326.0;
  t.levels = {Level{"medium", "layered_rings", {}, {7, 6, true, 0.6, true}},
              Level{"coarse", "layered_rings", {}, {4, 0, true, 0.5, true}}};
  return t;
}

}  // namespace

TEST_CASE("A stalk clump dropped tilted onto a plane comes to rest lying on its side", "[physics]") {
  const auto t = stalk_levels();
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
