// Clump mass properties against exact values, and the rigid-body rotation of an asymmetric clump.
#include <array>
#include <catch2/catch.hpp>
#include <cmath>

#include "tests/dem/helpers.hpp"

using namespace calbench::dem;

namespace {

// 5-point Gauss–Legendre on [a, b]: exact for polynomials up to degree 9.
template <class F>
double gauss(F f, double a, double b) {
  static const std::array<double, 5> x{0.0, -0.5384693101056831, 0.5384693101056831, -0.9061798459386640,
                                       0.9061798459386640};
  static const std::array<double, 5> w{0.5688888888888889, 0.4786286704993665, 0.4786286704993665,
                                       0.2369268850561891, 0.2369268850561891};
  double sum = 0.0;
  for (int k = 0; k < 5; ++k) sum += w[k] * f(0.5 * (b - a) * x[k] + 0.5 * (a + b));
  return 0.5 * (b - a) * sum;
}

}  // namespace

TEST_CASE("The union of two overlapping spheres has the exact volume and inertia of two truncated spheres",
          "[unit]") {
  // Equal spheres at z = -+d/2: on each side of the mid-plane the union is that side's sphere,
  // so it is two spheres each cut at distance d/2 from its centre. Integrate discs exactly.
  const double r = 1e-3, d = 1.2e-3, density = 1000.0;
  const double h = d / 2;
  const double volume = 2.0 * gauss([&](double z) { return M_PI * (r * r - z * z); }, -r, h);
  const double axial = 2.0 * density * gauss([&](double z) { return 0.5 * M_PI * std::pow(r * r - z * z, 2); }, -r, h);
  const double transverse =
      2.0 * density * gauss([&](double z) {
        const double area = M_PI * (r * r - z * z);
        return 0.25 * M_PI * std::pow(r * r - z * z, 2) + area * (z - h) * (z - h);
      }, -r, h);
  CHECK(clump::two_sphere_union_volume(r, r, d) == Approx(volume).epsilon(1e-12));

  clump::ClumpShape dumbbell{{Vec3(0, 0, -h), Vec3(0, 0, h)}, {r, r}};
  const auto p = clump::mass_properties(dumbbell, density);
  CHECK(p.volume / volume == Approx(1.0).epsilon(2e-4));
  CHECK(p.mass / (density * volume) == Approx(1.0).epsilon(2e-4));
  CHECK(p.centre.norm() < 1e-3 * r);
  CHECK(p.inertia(2, 2) / axial == Approx(1.0).epsilon(2e-4));
  CHECK(p.inertia(0, 0) / transverse == Approx(1.0).epsilon(2e-4));
  CHECK(p.inertia(1, 1) / transverse == Approx(1.0).epsilon(2e-4));
  CHECK(std::abs(p.inertia(0, 1)) < 1e-6 * axial);
  // The naive sum of two full spheres would overstate the mass by the lens.
  CHECK(2.0 * 4.0 / 3.0 * M_PI * r * r * r > 1.1 * volume);
}

TEST_CASE("Non-overlapping spheres give the exact sum with parallel axes", "[unit]") {
  const double r = 1e-3, density = 500.0;
  clump::ClumpShape pair{{Vec3(-2 * r, 0, 0), Vec3(2 * r, 0, 0)}, {r, r}};
  const auto p = clump::mass_properties(pair, density);
  const double m = density * 4.0 / 3.0 * M_PI * r * r * r;
  CHECK(p.mass == Approx(2 * m).epsilon(1e-14));
  CHECK(p.inertia(0, 0) / (2 * 0.4 * m * r * r) == Approx(1.0).epsilon(1e-12));
  CHECK(p.inertia(1, 1) / (2 * (0.4 * m * r * r + m * 4 * r * r)) == Approx(1.0).epsilon(1e-12));
}

TEST_CASE("A dense chain of spheres has the mass and inertia of the capsule it approximates", "[unit]") {
  const double r = 1e-3, length = 4e-3, density = 1000.0;
  clump::ClumpShape chain;
  const int n = 41;  // spacing 0.1 r: the scallops between spheres remove ~1e-4 of the volume
  for (int k = 0; k < n; ++k) {
    chain.centres.push_back(Vec3(0, 0, -length / 2 + length * k / (n - 1)));
    chain.radii.push_back(r);
  }
  const auto p = clump::mass_properties(chain, density);
  const double cylinder_mass = density * M_PI * r * r * length;
  const double cap_mass = density * 2.0 / 3.0 * M_PI * r * r * r;  // one hemisphere
  const double axial = cylinder_mass * r * r / 2 + 2 * 0.4 * cap_mass * r * r;
  const double cap_offset = 3.0 * r / 8.0;
  const double transverse = cylinder_mass * (r * r / 4 + length * length / 12) +
                            2 * (0.4 * cap_mass * r * r +
                                 cap_mass * (std::pow(length / 2 + cap_offset, 2) - cap_offset * cap_offset));
  CHECK(p.mass / (cylinder_mass + 2 * cap_mass) == Approx(1.0).epsilon(3e-3));
  CHECK(p.principal_moments[0] / axial == Approx(1.0).epsilon(3e-3));
  CHECK(p.principal_moments[1] / transverse == Approx(1.0).epsilon(3e-3));
  CHECK(p.principal_moments[2] / transverse == Approx(1.0).epsilon(3e-3));
}

TEST_CASE("A torque-free asymmetric clump conserves energy and angular momentum to 1e-6 over 1e5 steps",
          "[physics]") {
  material::PairParameters pair;
  Simulation sim(test::table(pair), test::law("hertz", "hertz_mindlin", "mindlin", "none"));
  sim.set_gravity(Vec3::Zero());
  const double r = 2.5e-3;
  clump::ClumpShape shape{{Vec3(0, 0, 0), Vec3(1.5 * r, 0, 0), Vec3(0, 1.2 * r, 0.3 * r)}, {r, 0.8 * r, 0.6 * r}};
  sim.add_clump(shape, 0, Vec3::Zero(), Quaternion::Identity(), Vec3::Zero(), Vec3(10.0, 20.0, 5.0));
  const Vec3 inertia = sim.clumps().principal_inertia[0];
  REQUIRE(inertia[1] - inertia[0] > 0.05 * inertia[0]);  // truly asymmetric
  REQUIRE(inertia[2] - inertia[1] > 0.05 * inertia[1]);
  const auto momentum = [&] { return Vec3(sim.clumps().orientation[0] * sim.clumps().body_angular_momentum[0]); };
  const Vec3 body0 = sim.clumps().body_angular_momentum[0];
  const double energy0 = sim.kinetic_energy();
  const Vec3 momentum0 = momentum();
  sim.set_time_step(4e-5);  // |omega| dt ~ 1e-3
  double worst_energy = 0.0, worst_momentum = 0.0;
  for (int block = 0; block < 100; ++block) {
    sim.run(1000);
    worst_energy = std::max(worst_energy, std::abs(sim.kinetic_energy() / energy0 - 1.0));
    worst_momentum = std::max(worst_momentum, (momentum() - momentum0).norm() / momentum0.norm());
  }
  CHECK(worst_energy < 1e-6);
  CHECK(worst_momentum < 1e-6);
  // It really tumbled: the body-frame momentum moved (an asymmetric top's L wanders in the body).
  CHECK(sim.clumps().body_angular_momentum[0].normalized().dot(body0.normalized()) < 0.99);
}
