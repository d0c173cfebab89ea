// The rolling-friction laws against their documented formulas. Each expectation is built from the
// geometry of the scene (where the contact point is, how far it is from the body's centre), not
// from the code's own arms, so a law that picks the wrong radius or the wrong spin fails here.
#include <catch2/catch.hpp>
#include <cmath>

#include "tests/dem/helpers.hpp"

using namespace calbench::dem;

namespace {

constexpr double radius = 2.5e-3, g = 9.81, mu_r = 0.1;

material::PairParameters rolling_pair() {
  material::PairParameters pair;
  pair.restitution = 0.3;
  pair.sliding_friction = 0.8;
  pair.rolling_friction = mu_r;
  return pair;
}

// Two equal spheres on a common axis (y), `gap` apart centre to centre: an axle on two wheels.
clump::ClumpShape axle(double half_separation) {
  clump::ClumpShape shape;
  shape.centres = {Vec3(0, -half_separation, 0), Vec3(0, half_separation, 0)};
  shape.radii = {radius, radius};
  return shape;
}

// Moment of inertia about the shape's y axis (through the centre of mass).
double moment_about_y(const clump::MassProperties& p) {
  const Mat3 inertia = p.principal_axes * p.principal_moments.asDiagonal() * p.principal_axes.transpose();
  return inertia(1, 1);
}

// Mean deceleration of the axle rolling along x on the floor under `rolling`, from 0.05 s to 0.25 s.
double axle_deceleration(const std::string& rolling, double half_separation) {
  Simulation sim(test::table(rolling_pair()), test::law("hertz", "hertz_mindlin", "mindlin", rolling));
  sim.set_gravity(Vec3(0, 0, -g));
  sim.add_wall(test::floor_plane());
  const double v0 = 0.5;
  sim.add_clump(axle(half_separation), 0, Vec3(0, 0, radius), Quaternion::Identity(), Vec3(v0, 0, 0),
                Vec3(0, v0 / radius, 0));
  sim.set_time_step(0.2 * sim.rayleigh_time());
  const auto steps = [&](double t) { return static_cast<std::size_t>(t / sim.time_step()); };
  sim.run(steps(0.05));
  const double v1 = sim.clumps().velocity[0].x(), t1 = sim.time();
  sim.run(steps(0.25) - steps(0.05));
  return -(sim.clumps().velocity[0].x() - v1) / (sim.time() - t1);
}

// The rolling torques alone: the forces of one evaluation with `rolling` less those with "none".
struct TorquePair {
  Vec3 on_clump, on_sphere;
  double normal_force;  ///< [N] of the clump-sphere contact
};
TorquePair rolling_torques(const std::string& rolling, const Vec3& clump_spin, const Vec3& sphere_spin,
                           const Vec3& sphere_offset) {
  auto evaluate = [&](const std::string& model) {
    Simulation sim(test::table(rolling_pair()), test::law("hertz", "none", "none", model));
    sim.set_gravity(Vec3::Zero());
    // A tilted axle; the free sphere touches its second sphere from outside with some overlap.
    const Quaternion tilt(Eigen::AngleAxisd(0.4, Vec3(1, 2, 3).normalized()));
    const std::size_t c = sim.add_clump(axle(3.0 * radius), 0, Vec3::Zero(), tilt, Vec3::Zero(), clump_spin);
    const Vec3 member = sim.spheres().position[1];
    const std::size_t s = sim.add_sphere(member + sphere_offset, radius, 0, Vec3::Zero(), sphere_spin);
    sim.compute_forces();
    return std::pair{sim.clumps().torque[c], Vec3(sim.spheres().torque[s])};
  };
  const auto [clump_with, sphere_with] = evaluate(rolling);
  const auto [clump_none, sphere_none] = evaluate("none");
  const double overlap = 2.0 * radius - sphere_offset.norm();
  // Hertz between equal spheres: r* = r/2, E* from the table's stalk material.
  const material::Material m = test::stalk();
  const double e_star = m.youngs_modulus / (2.0 * (1.0 - m.poisson_ratio * m.poisson_ratio));
  const double force = 4.0 / 3.0 * e_star * std::sqrt(0.5 * radius) * std::pow(overlap, 1.5);
  return {clump_with - clump_none, sphere_with - sphere_none, force};
}

}  // namespace

TEST_CASE("An axle rolling on a flat under EDEM's standard law is braked at its contacts' distance from its centre",
          "[physics]") {
  // Each wheel carries m g / 2 at a contact point sqrt(d^2 + r^2) from the centre of mass, and the
  // torque is along the body's own spin, so (I_y + m r^2) a / r = mu_r m g sqrt(d^2 + r^2).
  const double d = 2.0 * radius;
  const auto properties = clump::mass_properties(axle(d), test::stalk().density);
  const double m = properties.mass, inertia = moment_about_y(properties);
  const double rolling_inertia = inertia + m * radius * radius;
  const double edem = mu_r * m * g * radius * std::hypot(d, radius) / rolling_inertia;
  const double sphere_radius_law = mu_r * m * g * radius * radius / rolling_inertia;
  CHECK(axle_deceleration("edem_standard", d) == Approx(edem).epsilon(0.02));
  // The laws that take a sphere's radius brake it sqrt(5) times less: a wall's r* is r.
  CHECK(axle_deceleration("cdt", d) == Approx(sphere_radius_law).epsilon(0.02));
  CHECK(axle_deceleration("rvd", d) == Approx(sphere_radius_law).epsilon(0.02));
  CHECK(axle_deceleration("liggghts_cdt", d) == Approx(sphere_radius_law).epsilon(0.02));
  CHECK(axle_deceleration("edem_element", d) == Approx(sphere_radius_law).epsilon(0.02));
}

TEST_CASE("EDEM's standard law brakes each body against its own spin, at its own contact point's distance",
          "[physics]") {
  const Vec3 offset = 1.98 * radius * Vec3(0.3, -0.5, 0.81).normalized();
  const Vec3 clump_spin(4.0, -1.0, 2.0), sphere_spin(-3.0, 0.5, 7.0);
  const auto t = rolling_torques("edem_standard", clump_spin, sphere_spin, offset);
  REQUIRE(t.normal_force > 0.0);
  // The contact point lies midway into the overlap on the line of centres. The clump's centre is
  // at the origin; its member sphere is 3 r from it, so the point is far further out than r.
  const double overlap = 2.0 * radius - offset.norm();
  Simulation probe(test::table(rolling_pair()), test::law("hertz", "none", "none", "none"));
  const Quaternion tilt(Eigen::AngleAxisd(0.4, Vec3(1, 2, 3).normalized()));
  probe.add_clump(axle(3.0 * radius), 0, Vec3::Zero(), tilt);
  const Vec3 member = probe.spheres().position[1];
  const Vec3 contact = member + (radius - 0.5 * overlap) * offset.normalized();
  const double clump_arm = contact.norm(), sphere_arm = (contact - (member + offset)).norm();
  CHECK(clump_arm > 2.5 * radius);
  const Vec3 expected_clump = -mu_r * t.normal_force * clump_arm * clump_spin.normalized();
  const Vec3 expected_sphere = -mu_r * t.normal_force * sphere_arm * sphere_spin.normalized();
  CHECK((t.on_clump - expected_clump).norm() < 1e-6 * expected_clump.norm());
  CHECK((t.on_sphere - expected_sphere).norm() < 1e-6 * expected_sphere.norm());
}

TEST_CASE("EDEM's law read per element brakes each body against its own spin at its sphere's contact arm",
          "[physics]") {
  const Vec3 offset = 1.98 * radius * Vec3(0.3, -0.5, 0.81).normalized();
  const Vec3 clump_spin(4.0, -1.0, 2.0), sphere_spin(-3.0, 0.5, 7.0);
  const auto t = rolling_torques("edem_element", clump_spin, sphere_spin, offset);
  REQUIRE(t.normal_force > 0.0);
  // Both spheres have radius r; the contact point is midway into the overlap, so each element's
  // arm is r - delta/2 whatever the distance to the clump's centre.
  const double arm = radius - 0.5 * (2.0 * radius - offset.norm());
  const Vec3 expected_clump = -mu_r * t.normal_force * arm * clump_spin.normalized();
  const Vec3 expected_sphere = -mu_r * t.normal_force * arm * sphere_spin.normalized();
  CHECK((t.on_clump - expected_clump).norm() < 1e-6 * expected_clump.norm());
  CHECK((t.on_sphere - expected_sphere).norm() < 1e-6 * expected_sphere.norm());
}

TEST_CASE("EDEM's RVD law is an equal and opposite torque at r* along the relative spin", "[physics]") {
  const Vec3 offset = 1.98 * radius * Vec3(0.3, -0.5, 0.81).normalized();
  const Vec3 clump_spin(4.0, -1.0, 2.0), sphere_spin(-3.0, 0.5, 7.0);
  const auto t = rolling_torques("rvd", clump_spin, sphere_spin, offset);
  const Vec3 expected = -mu_r * t.normal_force * (0.5 * radius) * (clump_spin - sphere_spin).normalized();
  CHECK((t.on_clump - expected).norm() < 1e-6 * expected.norm());
  CHECK((t.on_sphere + expected).norm() < 1e-6 * expected.norm());
}

TEST_CASE("LIGGGHTS's cdt takes the elastic force at r* along the relative spin and drops the twist", "[physics]") {
  const Vec3 offset = 1.98 * radius * Vec3(0.3, -0.5, 0.81).normalized();
  const Vec3 n = -offset.normalized();  // from the sphere (j) towards the clump's member (i)
  const Vec3 clump_spin(4.0, -1.0, 2.0), sphere_spin(-3.0, 0.5, 7.0);
  const Vec3 relative = clump_spin - sphere_spin;
  const auto t = rolling_torques("liggghts_cdt", clump_spin, sphere_spin, offset);
  Vec3 expected = -mu_r * t.normal_force * (0.5 * radius) * relative.normalized();
  expected -= n * n.dot(expected);
  CHECK((t.on_clump - expected).norm() < 1e-6 * expected.norm());
  CHECK((t.on_sphere + expected).norm() < 1e-6 * expected.norm());
  // A pure twist about the normal meets no resistance in LIGGGHTS's law, full resistance in RVD.
  const Vec3 twist = 5.0 * n;
  CHECK(rolling_torques("liggghts_cdt", twist, Vec3::Zero(), offset).on_clump.norm() <
        1e-9 * mu_r * t.normal_force * radius);
  CHECK(rolling_torques("rvd", twist, Vec3::Zero(), offset).on_clump.norm() ==
        Approx(mu_r * t.normal_force * 0.5 * radius).epsilon(1e-6));
}

TEST_CASE("A sphere rolling on a plane under liggghts_cdt decelerates as LIGGGHTS 3.8 computes it", "[physics]") {
  // The same scene run by LIGGGHTS 3.8 (bench/peers/liggghts/in.roll, mu_r = 0.1): launched at
  // 0.5 m/s without spin, the sphere slides into rolling, then rolls; LIGGGHTS printed 0.322192 m/s
  // at 0.05 s and 0.147013 m/s at 0.30 s, a deceleration of 0.70076 m/s^2 (mu_r g / 1.4 = 0.70071).
  // calbench gives both within 1e-4 of LIGGGHTS; checked at 5e-4. On a free sphere the laws differ by
  // O(delta / r) ~ 1e-4 here, so this pins the magnitude against the peer, the twist case above the law.
  material::PairParameters pair;
  pair.restitution = 0.3;
  pair.sliding_friction = 0.8;
  pair.rolling_friction = 0.1;
  Simulation sim(test::table(pair), test::law("hertz", "hertz_mindlin", "mindlin", "liggghts_cdt"));
  sim.set_gravity(Vec3(0, 0, -g));
  sim.add_wall(test::floor_plane());
  sim.add_sphere(Vec3(-0.2, 0, radius), radius, 0, Vec3(0.5, 0, 0));
  sim.set_time_step(1.578e-5);
  sim.run(3169);
  const double v1 = sim.spheres().velocity[0].x(), t1 = sim.time();
  sim.run(15842);
  const double v2 = sim.spheres().velocity[0].x(), t2 = sim.time();
  INFO("calbench: v(0.05 s) " << v1 << ", v(0.30 s) " << v2);
  CHECK(v1 == Approx(0.322192077345683).epsilon(5e-4));
  CHECK((v1 - v2) / (t2 - t1) == Approx((0.322192077345683 - 0.14701269224683) / (0.29999358 - 0.05000682)).epsilon(5e-4));
}
