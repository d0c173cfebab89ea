// A bonded bar pulled slowly in tension breaks when its bond stress reaches the tensile
// strength, not before; held just below it, it holds; once broken, the pieces meet through the
// contact law. The middle bond is made 20 % weaker (a notch): a perfectly uniform bar loads all
// its bonds alike and would break them all in the same step.
#include <catch2/catch.hpp>
#include <cmath>

#include "dem/simulation.hpp"
#include "tests/dem/helpers.hpp"

using namespace calbench::dem;

namespace {

constexpr double radius = 1e-3, youngs_modulus = 4.34e9;  // [m], [Pa]
constexpr double bar_strength = 2.5e6, strength = 2e6;       // [Pa] the bar's bonds, the notch's
constexpr int bonds = 5, notch = 2;
constexpr double huge = 1e30;

struct Bar {
  Simulation sim;
  bond::BondParameters parameters;
  Bar() : sim(test::table(material::PairParameters{}, test::stalk(youngs_modulus)), test::law("hertz", "hertz_mindlin", "none", "none")) {
    sim.set_gravity(Vec3::Zero());
    for (int k = 0; k <= bonds; ++k) sim.add_sphere(Vec3(2.0 * radius * k, 0, 0), radius, 0);
    parameters.normal_stiffness = youngs_modulus / (2.0 * radius);
    parameters.shear_stiffness = 0.5 * parameters.normal_stiffness;
    parameters.critical_shear_stress = bar_strength;
    parameters.damping_ratio = 0.7;
    for (int k = 0; k < bonds; ++k) {
      parameters.critical_normal_stress = k == notch ? strength : bar_strength;
      sim.add_bond(k, k + 1, parameters);
    }
    auto& s = sim.spheres();
    s.mass[0] = s.inertia[0] = huge;  // both ends held by the "machine"
    s.mass[bonds] = s.inertia[bonds] = huge;
    sim.set_time_step(0.25 * sim.bonds().stable_time_step(s));
  }
  double elongation() const { return sim.spheres().position[bonds].x() - 2.0 * radius * bonds; }
  double largest_stress() const {
    double sigma = -INFINITY;
    for (std::size_t k = 0; k < sim.bonds().size(); ++k)
      if (sim.bonds().state(k).intact) sigma = std::max(sigma, sim.bonds().state(k).tensile_stress);
    return sigma;
  }
};

// The stretch at which sigma = -F_n / A = k_n (stretch per bond) reaches the strength.
double breaking_elongation() { return bonds * strength / (youngs_modulus / (2.0 * radius)); }

}  // namespace

TEST_CASE("A bonded bar pulled in tension breaks when its bond stress reaches the tensile strength", "[physics]") {
  Bar bar;
  // Pull at a speed that takes about 200 axial wave transits to reach the breaking stretch; the
  // chain's wave speed is L_b sqrt(k_n A / m) = sqrt(1.5 E / rho) for touching spheres.
  const double transit = 2.0 * radius * bonds / std::sqrt(1.5 * youngs_modulus / 326.0);
  const double speed = breaking_elongation() / (200.0 * transit);
  bar.sim.spheres().velocity[bonds] = Vec3(speed, 0, 0);
  double stress_before = 0.0, elongation_before = 0.0;
  std::size_t steps = 0;
  while (bar.sim.broken_bond_count() == 0 && steps < 10'000'000) {
    stress_before = bar.largest_stress();
    elongation_before = bar.elongation();
    bar.sim.step();
    ++steps;
  }
  INFO("first break after " << steps << " steps at elongation " << bar.elongation() * 1e9 << " nm (predicted "
                            << breaking_elongation() * 1e9 << " nm); largest stress the step before "
                            << stress_before / 1e6 << " MPa against the strength " << strength / 1e6 << " MPa");
  REQUIRE(bar.sim.broken_bond_count() == 1);
  CHECK(!bar.sim.bonds().state(notch).intact);
  CHECK(stress_before <= strength);
  CHECK(stress_before > 0.98 * strength);
  CHECK(elongation_before == Approx(breaking_elongation()).epsilon(0.02));
  CHECK(bar.sim.bond_count() == bonds - 1);
  // The bar is now two pieces: the other bonds unload.
  bar.sim.spheres().velocity[bonds].setZero();
  bar.sim.run(20000);
  CHECK(bar.largest_stress() < 0.01 * strength);
}

TEST_CASE("A bonded bar held at 97 percent of its breaking stretch holds", "[physics]") {
  Bar bar;
  const double target = 0.97 * breaking_elongation();
  const std::size_t ramp = 20000;
  bar.sim.spheres().velocity[bonds] = Vec3(target / (ramp * bar.sim.time_step()), 0, 0);
  bar.sim.run(ramp);
  bar.sim.spheres().velocity[bonds].setZero();
  bar.sim.run(40000);
  INFO("elongation " << bar.elongation() * 1e9 << " nm, largest stress " << bar.largest_stress() / 1e6 << " MPa");
  CHECK(bar.sim.broken_bond_count() == 0);
  CHECK(bar.largest_stress() == Approx(0.97 * strength).epsilon(0.01));
}

TEST_CASE("The two pieces of a broken bond meet through the contact law", "[unit]") {
  Bar bar;
  bar.sim.spheres().velocity[bonds] = Vec3(0.05, 0, 0);  // fast: breaks within a few thousand steps
  std::size_t steps = 0;
  while (bar.sim.broken_bond_count() == 0 && steps < 1'000'000) bar.sim.step(), ++steps;
  REQUIRE(bar.sim.broken_bond_count() == 1);
  REQUIRE(bar.sim.pair_contact_count() == 0);
  // Push the end back well past where it started: the broken pair overlaps and repels.
  bar.sim.spheres().velocity[bonds] = Vec3(-0.05, 0, 0);
  std::size_t contacts = 0;
  for (std::size_t k = 0; k < 2 * steps + 2000 && contacts == 0; ++k) {
    bar.sim.step();
    contacts = bar.sim.pair_contact_count();
  }
  CHECK(contacts == 1);
  CHECK(bar.sim.broken_bond_count() == 1);  // the others held
}
