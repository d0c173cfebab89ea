// A straight chain of bonded spheres is a beam: clamped at one end and loaded at the other it
// bends as Euler-Bernoulli says and stretches as Hooke says, with the Young's modulus the bond
// stiffness implies. Mapping (parallel_bond.hpp): each bond is a slice of length L_b = 2 r of a
// rod of cross-section A = pi R_b^2, so k_n A = E A / L_b, i.e. E = k_n L_b, and its bending
// spring k_n I = E I / L_b. For N bonds (length L = N L_b between the clamped and the loaded
// centre) the discrete chain's tip stiffness differs from 3 E I / L^3 by the midpoint rule
// (rigid spheres turning at the bond points: sum of (k - 1/2)^2 = N^3/3 - N/12, 0.25 % stiffer
// for N = 10) and by the shear springs' compliance N / (k_s A) (3 k_n I / (k_s A N^2 L_b^2) =
// 0.19 % softer for k_s = k_n, R_b = r): net 0.06 % stiffer.
#include <catch2/catch.hpp>
#include <cmath>

#include "dem/simulation.hpp"
#include "tests/dem/helpers.hpp"

using namespace calbench::dem;

namespace {

constexpr double radius = 1e-3;         // [m] the paper's epidermis spheres
constexpr double youngs_modulus = 4.34e9;  // [Pa] Table 1 of the paper (Liu et al., cotton stalk)
constexpr double huge = 1e30;            // [kg], [kg m^2]: a sphere that forces do not move

struct Measured {
  double stiffness;       // [N/m] tip force over tip displacement
  double kinetic_ratio;   // kinetic energy over the elastic energy F delta / 2 at the end
  std::size_t steps;
};

// Chain of `bonds` + 1 spheres along x; sphere 0 clamped (immovable, unturnable); the tip sphere
// moved by `displacement` (a prescribed path: its mass is huge, its rotation free, so the load
// is a force through its centre) along a smooth ramp, then held while the chain settles; the
// force the bonds put on the tip is averaged over the last quarter of the hold.
Measured tip_stiffness(int bonds, const Vec3& displacement) {
  material::PairParameters pair;
  Simulation sim(test::table(pair, test::stalk(youngs_modulus)), test::law("hertz", "none", "none", "none"));
  sim.set_gravity(Vec3::Zero());
  for (int k = 0; k <= bonds; ++k) sim.add_sphere(Vec3(2.0 * radius * k, 0, 0), radius, 0);
  bond::BondParameters p;
  p.normal_stiffness = youngs_modulus / (2.0 * radius);
  p.shear_stiffness = p.normal_stiffness;
  p.radius_multiplier = 1.0;
  p.damping_ratio = 0.7;
  for (int k = 0; k < bonds; ++k) sim.add_bond(k, k + 1, p);
  auto& s = sim.spheres();
  const std::size_t tip = bonds;
  s.mass[0] = s.inertia[0] = huge;
  s.mass[tip] = huge;
  sim.set_time_step(0.25 * sim.bonds().stable_time_step(s));

  // The beam's first bending period, from the continuum: T = 2 pi / (1.875^2 sqrt(E I / (mu L^4))).
  const double L = 2.0 * radius * bonds, I = M_PI * std::pow(radius, 4) / 4, mu = s.mass[1] / (2.0 * radius);
  const double period = 2.0 * M_PI / (1.875 * 1.875 * std::sqrt(youngs_modulus * I / (mu * std::pow(L, 4))));
  const double ramp = 4.0 * period, hold = 12.0 * period;
  const auto ramp_steps = static_cast<std::size_t>(ramp / sim.time_step());
  const auto hold_steps = static_cast<std::size_t>(hold / sim.time_step());
  const Vec3 start = s.position[tip];
  for (std::size_t k = 0; k < ramp_steps; ++k) {
    // Velocity (1 - cos) / ramp: the displacement rises smoothly from rest to rest.
    const double t = (k + 0.5) * sim.time_step();
    sim.spheres().velocity[tip] = displacement * (1.0 - std::cos(2.0 * M_PI * t / ramp)) / ramp;
    sim.step();
  }
  sim.spheres().velocity[tip].setZero();
  sim.spheres().position[tip] = start + displacement;  // undo the rounding of the ramp's sum
  Vec3 force = Vec3::Zero();
  std::size_t averaged = 0;
  for (std::size_t k = 0; k < hold_steps; ++k) {
    sim.step();
    if (4 * k >= 3 * hold_steps) {
      force += -sim.spheres().force[tip];  // what holds the tip: the reaction to the bonds' pull
      ++averaged;
    }
  }
  force /= static_cast<double>(averaged);
  const double along = force.dot(displacement.normalized());
  double kinetic = 0.0;
  for (std::size_t i = 1; i < tip; ++i)
    kinetic += 0.5 * s.mass[i] * s.velocity[i].squaredNorm() + 0.5 * s.inertia[i] * s.angular_velocity[i].squaredNorm();
  return {along / displacement.norm(), kinetic / (0.5 * along * displacement.norm()), ramp_steps + hold_steps};
}

}  // namespace

TEST_CASE("A clamped bonded chain under a small end load deflects as Euler-Bernoulli predicts with E = k_n L_b",
          "[physics]") {
  const int bonds = 10;
  const double L = 2.0 * radius * bonds, I = M_PI * std::pow(radius, 4) / 4;
  const Measured m = tip_stiffness(bonds, Vec3(0, 1e-3 * L, 0));
  const double euler_bernoulli = 3.0 * youngs_modulus * I / std::pow(L, 3);
  INFO("tip stiffness " << m.stiffness << " N/m, Euler-Bernoulli 3 E I / L^3 = " << euler_bernoulli
                        << " N/m, ratio " << m.stiffness / euler_bernoulli << ", kinetic / elastic energy "
                        << m.kinetic_ratio << ", " << m.steps << " steps");
  CHECK(m.stiffness == Approx(euler_bernoulli).epsilon(0.05));
  // With the discretisation and shear terms of the header the chain's own answer is closer still.
  const double A = M_PI * radius * radius, bond_length = 2.0 * radius;
  const double discrete =
      euler_bernoulli / ((1.0 - 1.0 / (4.0 * bonds * bonds)) + 3.0 * I / (A * bonds * bonds * bond_length * bond_length));
  CHECK(m.stiffness == Approx(discrete).epsilon(0.002));
  CHECK(m.kinetic_ratio < 1e-3);  // settled
}

TEST_CASE("A clamped bonded chain pulled at its end stretches with the stiffness E A / L of E = k_n L_b",
          "[physics]") {
  const int bonds = 10;
  const double L = 2.0 * radius * bonds, A = M_PI * radius * radius;
  const Measured m = tip_stiffness(bonds, Vec3(1e-4 * L, 0, 0));
  const double hooke = youngs_modulus * A / L;
  INFO("axial stiffness " << m.stiffness << " N/m, E A / L = " << hooke << " N/m, kinetic / elastic energy "
                          << m.kinetic_ratio << ", " << m.steps << " steps");
  CHECK(m.stiffness == Approx(hooke).epsilon(0.01));
  CHECK(m.kinetic_ratio < 1e-3);
}
