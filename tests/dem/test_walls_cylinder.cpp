// The analytic cylinder wall, one-sided (container, rod) and two-sided (a thin tube lifted out of
// a pile, as in the repose test of Liu et al., cotton stalk DEM calibration, section 2.4.2).
#include <catch2/catch.hpp>
#include <cmath>

#include "tests/dem/helpers.hpp"

using namespace calbench::dem;

namespace {

walls::Wall tube(bool two_sided, bool inside = true) {
  walls::Cylinder c;
  c.radius = 0.05;
  c.axial_min = 0.0;
  c.axial_max = 0.2;
  c.particles_inside = inside;
  c.two_sided = two_sided;
  walls::Wall w;
  w.shape = c;
  w.material = 1;
  return w;
}

/// A plane whose surface passes through `point` with `normal`, as a wall.
walls::Wall plane_at(const Vec3& point, const Vec3& normal) {
  walls::Wall w;
  walls::Plane p;
  p.point = point;
  p.normal = normal;
  w.shape = p;
  w.material = 1;
  return w;
}

}  // namespace

TEST_CASE("A two-sided cylinder touches a sphere inside and outside with the overlap and normal of a plane at the same gap",
          "[unit]") {
  const double r = 0.004;
  const auto shell = tube(true);
  for (double gap : {0.0035, 0.002, 0.0005}) {
    // Inside, at azimuth 30 deg and mid-height: pushed towards the axis.
    const Vec3 out(std::cos(M_PI / 6), std::sin(M_PI / 6), 0.0);
    const Vec3 in_centre = (0.05 - gap) * out + Vec3(0, 0, 0.1);
    const auto in = walls::closest_contact(shell, 0, in_centre, r);
    const auto in_plane = walls::closest_contact(plane_at(0.05 * out, -out), 0, in_centre, r);
    REQUIRE(in);
    REQUIRE(in_plane);
    CHECK(in->overlap == Approx(in_plane->overlap).epsilon(1e-12));
    CHECK(in->overlap == Approx(r - gap).epsilon(1e-12));
    CHECK((in->normal - in_plane->normal).norm() < 1e-12);
    CHECK((in->point - (0.05 * out + Vec3(0, 0, 0.1))).norm() < 1e-12);
    // Outside: pushed away from the axis.
    const Vec3 out_centre = (0.05 + gap) * out + Vec3(0, 0, 0.1);
    const auto outside = walls::closest_contact(shell, 0, out_centre, r);
    const auto out_plane = walls::closest_contact(plane_at(0.05 * out, out), 0, out_centre, r);
    REQUIRE(outside);
    REQUIRE(out_plane);
    CHECK(outside->overlap == Approx(out_plane->overlap).epsilon(1e-12));
    CHECK((outside->normal - out_plane->normal).norm() < 1e-12);
  }
  // Farther than the radius (plus margin) on either side: no contact.
  CHECK_FALSE(walls::closest_contact(shell, 0, Vec3(0.05 - 0.0041, 0, 0.1), r));
  CHECK_FALSE(walls::closest_contact(shell, 0, Vec3(0.05 + 0.0041, 0, 0.1), r));
  CHECK(walls::closest_contact(shell, 0, Vec3(0.05 + 0.0041, 0, 0.1), r, 0.0002));
}

TEST_CASE("A one-sided container still pulls an outside sphere in, the two-sided one pushes it out", "[unit]") {
  // The one-sided container must not let a sphere tunnel out; that is why a lifted tube needs two sides.
  const Vec3 centre(0.052, 0, 0.1);
  const auto one = walls::closest_contact(tube(false, true), 0, centre, 0.004);
  const auto two = walls::closest_contact(tube(true), 0, centre, 0.004);
  REQUIRE(one);
  REQUIRE(two);
  CHECK(one->overlap == Approx(0.006));
  CHECK(one->normal.x() == Approx(-1.0));
  CHECK(two->overlap == Approx(0.002));
  CHECK(two->normal.x() == Approx(1.0));
  // A rod (particles outside) is unchanged by the flag's default.
  const auto rod = walls::closest_contact(tube(false, false), 0, centre, 0.004);
  REQUIRE(rod);
  CHECK(rod->overlap == Approx(0.002));
}

TEST_CASE("Below a lifted two-sided cylinder a sphere touches the rim circle, from inside and outside alike",
          "[unit]") {
  auto shell = tube(true);
  shell.motion.velocity = Vec3(0, 0, 0.05);
  for (int k = 0; k < 1000; ++k) shell.advance(k * 1e-3, 1e-3);  // lifted 50 mm in 1 s
  REQUIRE(shell.translation.z() == Approx(0.05));
  const double r = 0.004;
  for (double rho : {0.048, 0.05, 0.052}) {
    const Vec3 centre(0.0, rho, 0.05 - 0.003);  // 3 mm below the rim
    const auto c = walls::closest_contact(shell, 0, centre, r);
    REQUIRE(c);
    const Vec3 rim(0.0, 0.05, 0.05);
    CHECK((c->point - rim).norm() < 1e-12);
    CHECK(c->overlap == Approx(r - (centre - rim).norm()).margin(1e-12));  // [m]; the pose is a sum of 1000 steps
    CHECK((c->normal - (centre - rim).normalized()).norm() < 1e-12);
  }
  CHECK_FALSE(walls::closest_contact(shell, 0, Vec3(0.0, 0.05, 0.05 - 0.0041), r));
  // And it drags a touching sphere with its velocity.
  CHECK(shell.velocity_at(Vec3(0, 0.05, 0.05), 0.5).z() == Approx(0.05));
}

TEST_CASE("A sphere thrown at a two-sided cylinder from inside or outside rebounds as from a plane", "[physics]") {
  // Radial impact: the normal stays radial, so the Hertz-Mindlin contact and its damping see the
  // same overlap history as against a plane at the same place, and the rebound must match.
  material::PairParameters pair;
  pair.restitution = 0.5;
  pair.sliding_friction = 0.4;
  const double r = 0.003, speed = 0.5;
  auto bounce = [&](const walls::Wall& wall, double x0, double vx) {
    Simulation sim(test::table(pair), test::law("hertz", "hertz_mindlin", "mindlin", "none"));
    sim.set_gravity(Vec3::Zero());
    const auto w = sim.add_wall(wall);
    sim.add_sphere(Vec3(x0, 0, 0.1), r, 0, Vec3(vx, 0, 0));
    sim.set_time_step(0.2 * sim.rayleigh_time());
    double peak = 0.0;
    for (int k = 0; k < 4000; ++k) {
      sim.step();
      peak = std::max(peak, sim.wall_force(w).norm());
    }
    return std::pair{sim.spheres().velocity[0].x(), peak};
  };
  const double start_gap = 0.001;
  // From inside, moving out towards the wall at x = +R.
  const auto [v_in, f_in] = bounce(tube(true), 0.05 - r - start_gap, speed);
  const auto [v_in_plane, f_in_plane] = bounce(plane_at(Vec3(0.05, 0, 0), -Vec3::UnitX()), 0.05 - r - start_gap, speed);
  // From outside, moving in.
  const auto [v_out, f_out] = bounce(tube(true), 0.05 + r + start_gap, -speed);
  const auto [v_out_plane, f_out_plane] = bounce(plane_at(Vec3(0.05, 0, 0), Vec3::UnitX()), 0.05 + r + start_gap, -speed);
  INFO("inside " << v_in << " (plane " << v_in_plane << "), outside " << v_out << " (plane " << v_out_plane << ")");
  CHECK(v_in < 0.0);   // it did bounce back
  CHECK(v_out > 0.0);
  CHECK(v_in == Approx(v_in_plane).epsilon(1e-9));
  CHECK(v_out == Approx(v_out_plane).epsilon(1e-9));
  CHECK(f_in == Approx(f_in_plane).epsilon(1e-9));
  CHECK(f_out == Approx(f_out_plane).epsilon(1e-9));
  CHECK(-v_in / speed == Approx(0.5).margin(0.05));  // the pair's restitution
}

TEST_CASE("A two-sided tube lifted past spheres resting on both sides of its wall leaves them in place", "[unit]") {
  // The repose apparatus in small: one sphere inside, one outside, each resting on the floor a
  // little away from the wall; the tube rises past them at 50 mm/s. A one-sided container would
  // pull the outside one through the wall.
  material::PairParameters pair;
  pair.restitution = 0.3;
  pair.sliding_friction = 0.5;
  auto run = [&](bool two_sided, double duration) {
    Simulation sim(test::table(pair), test::law("hertz", "hertz_mindlin", "mindlin", "none"));
    sim.add_wall(test::floor_plane());
    auto t = tube(two_sided);
    t.motion.velocity = Vec3(0, 0, 0.05);
    sim.add_wall(t);
    const double r = 0.003;
    sim.add_sphere(Vec3(0.05 - r - 0.0005, 0, r), r, 0);
    sim.add_sphere(Vec3(0, -(0.05 + r + 0.0005), r), r, 0);
    sim.set_time_step(0.2 * sim.rayleigh_time());
    sim.run(static_cast<std::size_t>(duration / sim.time_step()));
    return std::pair{sim.spheres().position[0], sim.spheres().position[1]};
  };
  const auto [inner, outer] = run(true, 0.3);  // the bottom rim passes them after 0.12 s
  CHECK(std::hypot(inner.x(), inner.y()) == Approx(0.05 - 0.0035).margin(1e-5));
  CHECK(std::hypot(outer.x(), outer.y()) == Approx(0.05 + 0.0035).margin(1e-5));
  CHECK(inner.z() == Approx(0.003).margin(1e-4));
  CHECK(outer.z() == Approx(0.003).margin(1e-4));
  const auto [inner_one, outer_one] = run(false, 0.005);
  CHECK(std::hypot(outer_one.x(), outer_one.y()) < 0.05);  // pulled in: why the lifted tube needs two sides
}
