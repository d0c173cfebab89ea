// The parallel bond's formulas one at a time, on two spheres moved by hand for one step:
// section properties, peak stresses, each spring's increment, objectivity under a rigid turn,
// breakage, and the refusals of bad input.
#include <catch2/catch.hpp>
#include <cmath>

#include "dem/bond/bond_store.hpp"
#include "dem/simulation.hpp"
#include "tests/dem/helpers.hpp"

using namespace calbench::dem;
using namespace calbench::dem::bond;
using Catch::Detail::Approx;

namespace {

constexpr double radius = 1e-3, dt = 1e-7;

// Two free unit-mass spheres on the x axis, touching, bonded (i = 1 on the right, j = 0), with
// the forces reset (as compute_forces leaves them after the contact sums of untouched spheres).
struct Pair {
  particles::SphereStore spheres;
  BondStore bonds;
  explicit Pair(const BondParameters& p, double gap = 0.0) {
    spheres.add(Vec3(0, 0, 0), Vec3::Zero(), Vec3::Zero(), radius, 1.0, 0.4 * radius * radius, 0, -1, 0);
    spheres.add(Vec3(2 * radius + gap, 0, 0), Vec3::Zero(), Vec3::Zero(), radius, 1.0, 0.4 * radius * radius, 0, -1, 1);
    bonds.add(1, 0, p, spheres);
  }
  // One step of sphere 1 at velocity v and spin w (sphere 0 at rest), then the bond forces.
  std::size_t step(const Vec3& v, const Vec3& w = Vec3::Zero()) {
    spheres.velocity[1] = v;
    spheres.angular_velocity[1] = w;
    spheres.position[1] += dt * v;
    for (auto& f : spheres.force) f.setZero();
    for (auto& t : spheres.torque) t.setZero();
    return bonds.add_forces(spheres, spheres.force.data(), spheres.torque.data(), dt);
  }
};

BondParameters stiff() {
  BondParameters p;
  p.normal_stiffness = 2e12;
  p.shear_stiffness = 8e11;
  p.radius_multiplier = 0.8;
  return p;
}

}  // namespace

TEST_CASE("The bond disc has area pi R^2, bending inertia pi R^4/4 and polar inertia pi R^4/2", "[unit]") {
  const BondSection s = bond_section(0.5e-3);
  CHECK(s.area == Approx(M_PI * 0.25e-6));
  CHECK(s.bending_inertia == Approx(M_PI * std::pow(0.5e-3, 4) / 4));
  CHECK(s.polar_inertia == Approx(2.0 * s.bending_inertia));
}

TEST_CASE("The peak stresses add the axial or shear stress to the rim stress of the moment", "[unit]") {
  const BondSection s = bond_section(1e-3);
  // A pull of 10 N and a bending moment of 2 mN m: 10 / A + 2e-3 * R / I.
  CHECK(max_tensile_stress(-10.0, 2e-3, s) == Approx(10.0 / s.area + 2e-3 * 1e-3 / s.bending_inertia));
  // A push lowers the tensile stress; the sign of the moment does not matter.
  CHECK(max_tensile_stress(10.0, -2e-3, s) == Approx(-10.0 / s.area + 2e-3 * 1e-3 / s.bending_inertia));
  CHECK(max_shear_stress(-3.0, -1e-3, s) == Approx(3.0 / s.area + 1e-3 * 1e-3 / s.polar_inertia));
}

TEST_CASE("Stretching a bond pulls back with k_n A times the stretch, equal and opposite", "[unit]") {
  Pair pair(stiff());
  const double stretch_speed = 0.5;  // [m/s] -> 50 nm in one step
  pair.step(Vec3(stretch_speed, 0, 0));
  const BondSection s = bond_section(0.8 * radius);
  const double expected = -2e12 * s.area * stretch_speed * dt;
  const auto st = pair.bonds.state(0);
  CHECK(st.normal_force == Approx(expected).epsilon(1e-9));
  CHECK(pair.spheres.force[1].x() == Approx(expected).epsilon(1e-9));
  CHECK((pair.spheres.force[0] + pair.spheres.force[1]).norm() < 1e-12 * std::abs(expected));
  CHECK(st.tensile_stress == Approx(-expected / s.area));
}

TEST_CASE("Sliding one sphere across the bond builds a shear force -k_s A dU and the torque of its arm", "[unit]") {
  Pair pair(stiff());
  pair.step(Vec3(0, 0.3, 0));
  const BondSection s = bond_section(0.8 * radius);
  const double expected = -8e11 * s.area * 0.3 * dt;
  const auto st = pair.bonds.state(0);
  CHECK(st.shear_force.y() == Approx(expected).epsilon(1e-6));
  CHECK(pair.spheres.force[1].y() == Approx(expected).epsilon(1e-6));
  // The force acts at the bond point, half way (equal radii): torque about each centre r x F.
  CHECK(pair.spheres.torque[1].z() == Approx(-radius * expected).epsilon(1e-6));
  CHECK(pair.spheres.torque[0].z() == Approx(-radius * expected).epsilon(1e-6));
}

TEST_CASE("Twisting and bending a bond build moments -k_s J dtheta and -k_n I dtheta", "[unit]") {
  const BondSection s = bond_section(0.8 * radius);
  {
    Pair pair(stiff());
    pair.step(Vec3::Zero(), Vec3(40.0, 0, 0));  // spin about the bond axis
    const auto st = pair.bonds.state(0);
    CHECK(st.twisting_moment == Approx(-8e11 * s.polar_inertia * 40.0 * dt));
    CHECK(st.shear_force.norm() == 0.0);
    CHECK(pair.spheres.torque[1].x() == Approx(st.twisting_moment));
    CHECK(pair.spheres.torque[0].x() == Approx(-st.twisting_moment));
    CHECK(st.shear_stress == Approx(std::abs(st.twisting_moment) * s.radius / s.polar_inertia));
  }
  {
    Pair pair(stiff());
    pair.step(Vec3::Zero(), Vec3(0, 0, 40.0));  // spin across it
    const auto st = pair.bonds.state(0);
    CHECK(st.bending_moment.z() == Approx(-2e12 * s.bending_inertia * 40.0 * dt).epsilon(1e-6));
    CHECK(st.tensile_stress == Approx(std::abs(st.bending_moment.z()) * s.radius / s.bending_inertia).epsilon(1e-6));
  }
}

TEST_CASE("A bonded pair turned as one rigid body carries its loads with it and gains none", "[unit]") {
  Pair pair(stiff());
  pair.step(Vec3(0, 0.3, 0));  // some shear to carry
  const Vec3 shear0 = pair.bonds.state(0).shear_force;
  const double length = pair.bonds.state(0).length, normal0 = pair.bonds.state(0).normal_force;
  // Turn the pair by 90 degrees about z through sphere 0 in 20000 steps, exactly (positions on
  // the circle, the half-step velocity being the chord over dt), both spheres spinning with it.
  // (The chord velocity against the end-of-step spin leaves a slip of (omega dt)^2 / 6 of the
  // speed per step: 1 % of this small shear in 2000 steps, 1e-4 in 20000.)
  constexpr int steps = 20000;
  const double omega = 0.5 * M_PI / (steps * dt);
  const Vec3 start = pair.spheres.position[1];
  for (int k = 1; k <= steps; ++k) {
    const Eigen::AngleAxisd turn(omega * k * dt, Vec3::UnitZ());
    const Vec3 next = turn * start;
    pair.spheres.velocity[1] = (next - pair.spheres.position[1]) / dt;
    pair.spheres.position[1] = next;
    pair.spheres.angular_velocity[0] = pair.spheres.angular_velocity[1] = Vec3(0, 0, omega);
    for (auto& f : pair.spheres.force) f.setZero();
    for (auto& t : pair.spheres.torque) t.setZero();
    pair.bonds.add_forces(pair.spheres, pair.spheres.force.data(), pair.spheres.torque.data(), dt);
  }
  const auto st = pair.bonds.state(0);
  INFO("shear before " << shear0.transpose() << ", after " << st.shear_force.transpose());
  CHECK(st.length == Approx(length).epsilon(1e-12));
  CHECK(st.normal_force == Approx(normal0).epsilon(1e-6));  // the first step's sideways move stretched it
  // The shear force was along +y (across the bond on the x axis); it turns with the bond to -x.
  CHECK(st.shear_force.x() == Approx(-shear0.y()).epsilon(1e-3));
  CHECK(std::abs(st.shear_force.y()) < 2e-3 * shear0.norm());
  CHECK(st.twisting_moment == 0.0);
  CHECK(st.bending_moment.norm() < 1e-12);
}

TEST_CASE("A bond breaks for good the step its stress exceeds the strength, and then carries nothing", "[unit]") {
  BondParameters p = stiff();
  const BondSection s = bond_section(0.8 * radius);
  p.critical_normal_stress = 2e12 * 100e-9;  // reached at a stretch of 100 nm
  Pair pair(p);
  int steps = 0;
  while (pair.bonds.broken_count() == 0 && steps < 100) {
    CHECK(pair.bonds.state(0).tensile_stress <= p.critical_normal_stress);
    pair.step(Vec3(0.1, 0, 0));  // 10 nm per step
    ++steps;
  }
  CHECK(steps == 11);  // 110 nm > 100 nm; 100 nm itself is not beyond (up to rounding, at step 10)
  CHECK(pair.bonds.intact_count() == 0);
  CHECK(pair.spheres.force[1].norm() == 0.0);
  pair.step(Vec3(-0.1, 0, 0));  // pushing back does not mend it
  CHECK(pair.spheres.force[1].norm() == 0.0);
  CHECK(pair.bonds.broken_count() == 1);
  (void)s;
}

TEST_CASE("A bond whose shear stress exceeds the shear strength breaks", "[unit]") {
  BondParameters p = stiff();
  const BondSection s = bond_section(0.8 * radius);
  p.critical_shear_stress = 8e11 * 50e-9;  // the shear force alone reaches it at 50 nm
  Pair pair(p);
  int steps = 0;
  while (pair.bonds.broken_count() == 0 && steps < 100) {
    pair.step(Vec3(0, 0.1, 0));
    ++steps;
  }
  // tau = |F_s| / A = k_s U_s plus nothing else: beyond 50 nm at the 6th step (60 nm).
  CHECK(steps == 6);
  (void)s;
}

TEST_CASE("Bad bonds are refused with what is wrong", "[unit]") {
  material::PairParameters pp;
  Simulation sim(test::table(pp), contact::ContactLaw{});
  sim.add_sphere(Vec3(0, 0, 0), radius, 0);
  sim.add_sphere(Vec3(2 * radius, 0, 0), radius, 0);
  clump::ClumpShape dumbbell{{Vec3(0, 0, 0), Vec3(1e-3, 0, 0)}, {1e-3, 1e-3}};
  sim.add_clump(dumbbell, 0, Vec3(0.1, 0, 0));
  using Catch::Matchers::Contains;
  CHECK_THROWS_WITH(sim.add_bond(0, 0, stiff()), Contains("itself"));
  CHECK_THROWS_WITH(sim.add_bond(0, 7, stiff()), Contains("out of range"));
  CHECK_THROWS_WITH(sim.add_bond(0, 2, stiff()), Contains("clump"));
  BondParameters negative = stiff();
  negative.normal_stiffness = -1.0;
  CHECK_THROWS_WITH(sim.add_bond(0, 1, negative), Contains("normal_stiffness"));
  sim.add_bond(0, 1, stiff());
  CHECK_THROWS_WITH(sim.add_bond(1, 0, stiff()), Contains("already bonded"));
  CHECK(sim.bond_count() == 1);
}
