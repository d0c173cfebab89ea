// Friction and rolling resistance against the rigid-body closed forms.
#include <catch2/catch.hpp>
#include <cmath>

#include "tests/dem/helpers.hpp"

using namespace calbench::dem;

namespace {

constexpr double radius = 2.5e-3, g = 9.81;

Vec3 tilted_gravity(double angle) { return g * Vec3(std::sin(angle), 0, -std::cos(angle)); }

// Mean acceleration along x between t1 and t2 of body `speed(sim)`.
template <class Speed>
double acceleration(Simulation& sim, double t1, double t2, Speed speed) {
  const auto steps = [&](double t) { return static_cast<std::size_t>(t / sim.time_step()); };
  sim.run(steps(t1));
  const double v1 = speed(sim), time1 = sim.time();
  sim.run(steps(t2) - steps(t1));
  return (speed(sim) - v1) / (sim.time() - time1);
}

Simulation sphere_on_floor(double mu, double mu_r, const std::string& rolling, const Vec3& gravity,
                           const Vec3& velocity = Vec3::Zero(), const Vec3& omega = Vec3::Zero()) {
  material::PairParameters pair;
  pair.restitution = 0.3;
  pair.sliding_friction = mu;
  pair.rolling_friction = mu_r;
  Simulation sim(test::table(pair), test::law("hertz", "hertz_mindlin", "mindlin", rolling));
  sim.set_gravity(gravity);
  sim.add_wall(test::floor_plane());
  sim.add_sphere(Vec3(0, 0, radius), radius, 0, velocity, omega);
  sim.set_time_step(0.2 * sim.rayleigh_time());
  return sim;
}

}  // namespace

TEST_CASE("A sphere on a slope rolls without slipping at 5/7 g sin(theta) below tan(theta) = 7/2 mu", "[physics]") {
  const double mu = 0.3;
  for (double tangent : {0.3, 0.9}) {  // 7/2 mu = 1.05
    const double angle = std::atan(tangent);
    Simulation sim = sphere_on_floor(mu, 0.0, "none", tilted_gravity(angle));
    const double a = acceleration(sim, 0.02, 0.1, [](const Simulation& s) { return s.spheres().velocity[0].x(); });
    INFO("tan(theta) = " << tangent);
    CHECK(a == Approx(5.0 / 7.0 * g * std::sin(angle)).epsilon(0.02));
    const double slip = sim.spheres().velocity[0].x() - sim.spheres().angular_velocity[0].y() * radius;
    CHECK(std::abs(slip) < 1e-3 * sim.spheres().velocity[0].x());
  }
}

TEST_CASE("A sphere on a slope slides at g (sin - mu cos) above tan(theta) = 7/2 mu", "[physics]") {
  const double mu = 0.2, angle = std::atan(1.2 * 3.5 * mu);
  Simulation sim = sphere_on_floor(mu, 0.0, "none", tilted_gravity(angle));
  const double a = acceleration(sim, 0.02, 0.1, [](const Simulation& s) { return s.spheres().velocity[0].x(); });
  CHECK(a == Approx(g * (std::sin(angle) - mu * std::cos(angle))).epsilon(0.02));
}

TEST_CASE("A block that cannot roll slips on a slope only when tan(theta) exceeds mu_s", "[physics]") {
  // A flat three-sphere clump (a tripod) stands on the plane on three contacts.
  const double mu = 0.5;
  clump::ClumpShape tripod;
  for (int k = 0; k < 3; ++k) {
    const double phi = 2.0 * M_PI * k / 3.0;
    tripod.centres.push_back(1.2 * radius * Vec3(std::cos(phi), std::sin(phi), 0));
    tripod.radii.push_back(radius);
  }
  for (double ratio : {0.9, 1.1}) {
    const double angle = std::atan(ratio * mu);
    material::PairParameters pair;
    pair.restitution = 0.3;
    pair.sliding_friction = mu;
    Simulation sim(test::table(pair), test::law("hertz", "hertz_mindlin", "mindlin", "none"));
    sim.set_gravity(tilted_gravity(angle));
    sim.add_wall(test::floor_plane());
    sim.add_clump(tripod, 0, Vec3(0, 0, radius));
    sim.set_time_step(0.2 * sim.rayleigh_time());
    const double a = acceleration(sim, 0.02, 0.1, [](const Simulation& s) { return s.clumps().velocity[0].x(); });
    INFO("tan(theta) / mu = " << ratio);
    if (ratio < 1.0) {
      CHECK(std::abs(sim.clumps().velocity[0].x()) < 1e-4);
      CHECK(std::abs(sim.clumps().position[0].x()) < 1e-5);
    } else {
      CHECK(a == Approx(g * (std::sin(angle) - mu * std::cos(angle))).epsilon(0.02));
    }
  }
}

TEST_CASE("A sphere rolling on a flat with constant directional torque decelerates at mu_r g / 1.4", "[physics]") {
  const double mu_r = 0.1, v0 = 0.5;
  Simulation sim = sphere_on_floor(0.5, mu_r, "cdt", Vec3(0, 0, -g), Vec3(v0, 0, 0), Vec3(0, v0 / radius, 0));
  const double a = acceleration(sim, 0.02, 0.3, [](const Simulation& s) { return s.spheres().velocity[0].x(); });
  CHECK(-a == Approx(mu_r * g / 1.4).epsilon(0.02));
}

TEST_CASE("A sphere rolling on a flat with EPSD rolling resistance comes to rest and stays there", "[physics]") {
  const double mu_r = 0.1, v0 = 0.2;
  Simulation sim = sphere_on_floor(0.5, mu_r, "epsd", Vec3(0, 0, -g), Vec3(v0, 0, 0), Vec3(0, v0 / radius, 0));
  // Fully mobilised, EPSD is a constant moment mu_r r* F_n: the same deceleration as CDT.
  const double a = acceleration(sim, 0.02, 0.1, [](const Simulation& s) { return s.spheres().velocity[0].x(); });
  CHECK(-a == Approx(mu_r * g / 1.4).epsilon(0.03));
  sim.run(static_cast<std::size_t>(0.5 / sim.time_step()));
  CHECK(std::abs(sim.spheres().velocity[0].x()) < 1e-4);
}

TEST_CASE("Without rolling resistance a rolling sphere keeps its speed", "[physics]") {
  const double v0 = 0.5;
  Simulation sim = sphere_on_floor(0.5, 0.1, "none", Vec3(0, 0, -g), Vec3(v0, 0, 0), Vec3(0, v0 / radius, 0));
  sim.run(static_cast<std::size_t>(0.2 / sim.time_step()));
  CHECK(sim.spheres().velocity[0].x() == Approx(v0).epsilon(1e-3));
}
