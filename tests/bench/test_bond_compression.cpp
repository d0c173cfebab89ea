// The virtual compression test of section 2.3.2 on the bonded cotton stalk, and the calibration
// of the bond stiffness to Table 1's Young's modulus, 4.34e9 Pa (Liu et al., cotton-stalk
// calibration paper). The result is recorded in data/particles/cotton_stalk.toml, [bond]; the
// slow test re-derives it and checks the file against it.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>

#include "bench/lab/compression.hpp"
#include "bench/particle/stalk_template.hpp"

using namespace calbench;

namespace {

constexpr double target = 4.34e9;  // [Pa] Table 1
constexpr double shear_ratio = 0.5;  // k_s / k_n, as in the [bond] table

lab::CompressionTest test_at(const std::string& level) {
  const auto t = particle::load_stalk_template(particle::default_stalk_template);
  lab::CompressionTest test;
  test.stalk = dem::particle::build_stalk(t, t.level(level));
  test.bond = lab::load_bond_record(particle::default_stalk_template).bond;
  return test;
}

void print(const char* what, const lab::CompressionResult& r, double kn) {
  std::printf(
      "%s: k_n %.4g Pa/m: E(plate slope) %.4g Pa, E(plate secant) %.4g Pa, E(specimen) %.4g Pa, nu %.3f, F %.4g N, "
      "KE/W %.2e, dt %.3g s (0.2 Rayleigh %.3g s), %zu steps, %zu bonds (%zu broken), %.1f s\n",
      what, kn, r.youngs_modulus, r.youngs_modulus_secant, r.specimen_youngs_modulus, r.poisson_ratio, r.final_force,
      r.kinetic_energy_ratio, r.time_step, 0.2 * r.rayleigh_time, r.steps, r.bonds, r.broken_bonds, r.wall_seconds);
}

}  // namespace

TEST_CASE("A medium bonded stalk compressed slowly between plates is quasi-static, elastic and stiffer than the plates say",
          "[physics]") {
  auto test = test_at("medium");
  test.bond.normal_stiffness = 1e11;
  test.bond.shear_stiffness = shear_ratio * 1e11;
  const auto r = lab::run_compression(test);
  print("medium", r, test.bond.normal_stiffness);
  CHECK(r.broken_bonds == 0);
  CHECK(r.kinetic_energy_ratio < 1e-2);
  CHECK(r.youngs_modulus > 0.0);
  CHECK(r.specimen_youngs_modulus > r.youngs_modulus);  // the plates' Hertz contacts add compliance
  // Linear bonds: doubling k_n doubles the stalk's own modulus.
  test.bond.normal_stiffness *= 2.0;
  test.bond.shear_stiffness *= 2.0;
  const auto twice = lab::run_compression(test);
  CHECK(twice.specimen_youngs_modulus == Approx(2.0 * r.specimen_youngs_modulus).epsilon(0.03));
}

TEST_CASE("The coarse levels' plate-based modulus is capped by the end spheres' contacts with the plates",
          "[physics]") {
  // Bonds 30 times stiffer raise the stalk's own modulus 30 times but the plate reading hardly:
  // the few large end spheres' Hertz contacts are in series with the stalk.
  for (const char* level : {"coarse", "medium"}) {
    auto test = test_at(level);
    std::vector<lab::CompressionResult> r;
    for (double kn : {3e11, 1e13}) {
      test.bond.normal_stiffness = kn;
      test.bond.shear_stiffness = shear_ratio * kn;
      r.push_back(lab::run_compression(test));
      print(level, r.back(), kn);
    }
    CHECK(r[1].specimen_youngs_modulus == Approx(r[0].specimen_youngs_modulus * 1e13 / 3e11).epsilon(0.05));
    CHECK(r[1].youngs_modulus < 1.6 * r[0].youngs_modulus);
    CHECK(r[1].youngs_modulus < 0.5 * target);
  }
}

TEST_CASE("The paper-level bonded stalk's bond stiffness calibrated to E = 4.34e9 Pa by the compression test",
          "[slow]") {
  const auto test = test_at("paper");
  const auto c = lab::calibrate_bond_stiffness(test, target, {3e10, 1e11, 3e11, 1e12}, shear_ratio);
  for (std::size_t k = 0; k < c.runs.size(); ++k) print("paper", c.runs[k], c.normal_stiffness[k]);
  print("paper, plate-based solution", c.plate.check, c.plate.normal_stiffness);
  print("paper, specimen-based solution", c.specimen.check, c.specimen.normal_stiffness);
  std::printf("plate fit: %s\nspecimen fit: %s\n", c.plate.fit.equation("log10_E", 6).c_str(),
              c.specimen.fit.equation("log10_E", 6).c_str());
  REQUIRE(c.plate.found);
  REQUIRE(c.specimen.found);
  CHECK(c.plate.check.youngs_modulus == Approx(target).epsilon(0.03));
  CHECK(c.specimen.check.specimen_youngs_modulus == Approx(target).epsilon(0.03));
  CHECK(c.plate.check.kinetic_energy_ratio < 1e-2);
  CHECK(c.plate.check.broken_bonds == 0);
  // The file records the plate-based solution.
  const auto record = lab::load_bond_record(particle::default_stalk_template);
  CHECK(record.bond.normal_stiffness == Approx(c.plate.normal_stiffness).epsilon(0.02));
  CHECK(record.bond.shear_stiffness == Approx(shear_ratio * record.bond.normal_stiffness));
  CHECK(record.youngs_modulus_reached == Approx(c.plate.check.youngs_modulus).epsilon(0.02));
}
