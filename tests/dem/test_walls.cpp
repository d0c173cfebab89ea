// Moving walls and their force probes: a compression plate reports its load.
#include <catch2/catch.hpp>
#include <cmath>

#include "tests/dem/helpers.hpp"

using namespace calbench::dem;

TEST_CASE("A plate compressing a sphere on a floor reports the Hertz load of the two contacts", "[physics]") {
  const double radius = 2.5e-3, speed = 1e-3;  // quasi-static: 1 mm/s against a ~0.1 ms contact time
  material::PairParameters pair;
  pair.restitution = 0.5;
  Simulation sim(test::table(pair), test::law("hertz", "hertz_mindlin", "mindlin", "none"));
  sim.set_gravity(Vec3::Zero());
  sim.add_wall(test::floor_plane());
  walls::Wall plate;
  walls::Plane p;
  p.point = Vec3(0, 0, 2 * radius);
  p.normal = -Vec3::UnitZ();
  plate.shape = p;
  plate.material = 1;
  plate.motion.velocity = Vec3(0, 0, -speed);
  sim.add_wall(plate);
  sim.add_sphere(Vec3(0, 0, radius), radius, 0);
  sim.set_time_step(0.2 * sim.rayleigh_time());
  const auto& mixed = sim.pair_table().pair(0, 1);
  for (double compression : {2e-5, 5e-5, 1e-4}) {
    sim.run(static_cast<std::size_t>(std::llround((compression / speed - sim.time()) / sim.time_step())));
    const double c = -sim.walls()[1].translation.z();
    const double expected = 4.0 / 3.0 * mixed.effective_youngs_modulus * std::sqrt(radius) * std::pow(c / 2, 1.5);
    INFO("compression " << c << " m");
    CHECK(sim.wall_force(1).z() == Approx(expected).epsilon(0.02));   // pushed up by the sphere
    CHECK(-sim.wall_force(0).z() == Approx(expected).epsilon(0.02));  // the floor carries the same load
    CHECK(sim.spheres().position[0].z() == Approx(radius - c / 2).epsilon(1e-4));
  }
}

TEST_CASE("A rotating plane turns the pose of its points about the rotation centre", "[unit]") {
  walls::Wall w;
  w.shape = walls::Plane{};
  w.motion.angular_velocity = Vec3(0, M_PI / 2, 0);  // a tilting table: 90 deg in 1 s about y
  w.motion.end_time = 0.5;
  for (int k = 0; k < 1000; ++k) w.advance(k * 1e-3, 1e-3);
  const double angle = 2.0 * std::acos(std::abs(w.rotation.w()));
  CHECK(angle == Approx(M_PI / 4).epsilon(1e-9));  // stopped at 45 deg when the motion ended
  const auto c = walls::closest_contact(w, 0, Vec3(0.0, 0, 0.001), 0.002);
  REQUIRE(c);
  CHECK(c->normal.z() == Approx(std::cos(M_PI / 4)).epsilon(1e-9));
}

TEST_CASE("A sphere sliding across a floor of 800 mesh triangles moves as on a plane", "[unit]") {
  // The mesh's candidate triangles are found at list builds; crossing edges and leaving the skin
  // of old triangles must neither lose the contact nor push twice.
  material::PairParameters pair;
  pair.restitution = 0.5;
  pair.sliding_friction = 0.3;
  pair.rolling_friction = 0.05;
  auto run = [&](bool mesh) {
    Simulation sim(test::table(pair), contact::ContactLaw{});
    walls::Wall floor;
    floor.material = 1;
    if (mesh) {
      walls::TriangleMesh m;
      const int cells = 20;
      const double size = 0.4, h = size / cells;
      for (int y = 0; y <= cells; ++y)
        for (int x = 0; x <= cells; ++x) m.vertices.push_back(Vec3(-0.2 + x * h, -0.2 + y * h, 0));
      for (int y = 0; y < cells; ++y)
        for (int x = 0; x < cells; ++x) {
          const int a = y * (cells + 1) + x, b = a + 1, c = a + cells + 1, d = c + 1;
          m.triangles.push_back({a, b, d});
          m.triangles.push_back({a, d, c});
        }
      floor.shape = m;
    } else {
      floor.shape = walls::Plane{};
    }
    const auto w = sim.add_wall(floor);
    const double r = 4e-3;
    sim.add_sphere(Vec3(-0.15, -0.05, r - 1e-5), r, 0, Vec3(0.8, 0.3, 0));
    sim.set_time_step(0.2 * sim.rayleigh_time());
    sim.run(20000);
    return std::pair{sim.spheres().position[0], sim.wall_force(w)};
  };
  const auto [on_plane, plane_force] = run(false);
  const auto [on_mesh, mesh_force] = run(true);
  INFO("plane " << on_plane.transpose() << "  mesh " << on_mesh.transpose());
  CHECK((on_mesh - on_plane).norm() < 1e-9);
  CHECK(on_plane.x() > 0.0);  // it did travel across many triangles
  CHECK(on_plane.x() < 0.19);  // and stayed on the mesh
  CHECK((mesh_force - plane_force).norm() < 1e-9 * plane_force.norm() + 1e-12);
  CHECK(plane_force.z() < 0.0);  // the sphere presses on the floor
}
