// The density test (bench/lab/density.hpp, section 2.3.1 of Liu et al.): the displaced volume
// counted on a jittered grid against exact volumes, closed cavities displacing liquid, the scaled
// particle against a fresh build, and the program's result.
#include <catch2/catch.hpp>
#include <cmath>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "bench/lab/density.hpp"
#include "bench/lab/lab_test.hpp"
#include "bench/particle/stalk_template.hpp"
#include "calibration/table/data_table.hpp"
#include "dem/clump/mass_properties.hpp"
#include "tests/support/run_command.hpp"

using namespace calbench;
using calbench::dem::Vec3;
using calbench::test::run_calbench;
using calbench::test::TemporaryFolder;

namespace {

// Spheres of radius r with centres on a sphere of radius R (a Fibonacci lattice): a closed
// shell when they overlap enough; `skip` leaves out the spheres nearest the +z pole (a hole).
dem::clump::ClumpShape shell(double R, double r, int n, int skip = 0) {
  dem::clump::ClumpShape s;
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  for (int k = skip; k < n; ++k) {
    const double z = 1.0 - 2.0 * (k + 0.5) / n, rho = std::sqrt(1.0 - z * z);
    s.centres.push_back(R * Vec3(rho * std::cos(golden * k), rho * std::sin(golden * k), z));
    s.radii.push_back(r);
  }
  return s;
}

}  // namespace

TEST_CASE("The jittered-grid volume of spheres is unbiased within its stated error, which is not too small",
          "[statistics]") {
  const double r = 1e-3;
  dem::clump::ClumpShape one{{Vec3::Zero()}, {r}};
  dem::clump::ClumpShape two{{Vec3::Zero(), Vec3(1.2 * r, 0, 0)}, {r, 0.8 * r}};
  const double exact_one = 4.0 / 3.0 * M_PI * r * r * r;
  const double exact_two = dem::clump::two_sphere_union_volume(r, 0.8 * r, 1.2 * r);
  for (const auto& [shape, exact] : {std::pair{one, exact_one}, std::pair{two, exact_two}}) {
    std::mt19937_64 rng(42);
    double sum = 0.0, sum_sq = 0.0, error = 0.0;
    const int n = 30;
    for (int k = 0; k < n; ++k) {
      const auto v = lab::density::immersion_volume(shape, r / 20.0, rng);
      CHECK(std::abs(v.solid - exact) < 4.0 * v.solid_error);  // 4 sigma, each draw
      // No cavity in these bodies; a surface cell whose point fell outside while its six
      // neighbours' fell inside looks like one, well within the error.
      CHECK(v.displaced - v.solid < 0.5 * v.solid_error);
      sum += v.solid;
      sum_sq += v.solid * v.solid;
      error = v.solid_error;
    }
    const double mean = sum / n, sd = std::sqrt((sum_sq - n * mean * mean) / (n - 1));
    INFO("exact " << exact << ", mean " << mean << ", sd " << sd << ", stated error " << error);
    CHECK(std::abs(mean - exact) < 4.0 * sd / std::sqrt(n));  // unbiased
    CHECK(sd < error);                                         // the stated error errs on the large side
    CHECK(sd > 0.1 * error);                                   // ... but not by orders of magnitude
  }
}

TEST_CASE("A closed shell displaces its cavity as well as its solid, an open one does not", "[unit]") {
  const double R = 4e-3, r = 1.2e-3;
  std::mt19937_64 rng(5);
  const auto closed = lab::density::immersion_volume(shell(R, r, 120), 0.1e-3, rng);
  const auto open = lab::density::immersion_volume(shell(R, r, 120, 12), 0.1e-3, rng);
  const double cavity = 4.0 / 3.0 * M_PI * std::pow(R - r, 3);  // at least the ball inside the shell's inner face
  INFO("closed: solid " << closed.solid << ", displaced " << closed.displaced << "; open: solid " << open.solid
                        << ", displaced " << open.displaced << "; inner ball " << cavity);
  CHECK(closed.displaced - closed.solid > cavity);
  CHECK(closed.displaced - closed.solid < 4.0 / 3.0 * M_PI * R * R * R);
  CHECK(open.displaced - open.solid < 2.0 * open.displaced_error);
}

TEST_CASE("A stalk scaled by a factor is the stalk built at that factor", "[unit]") {
  const auto stalk = particle::load_stalk_template(particle::default_stalk_template);
  for (const char* level : {"coarse", "medium"}) {
    const auto unit = dem::particle::build_stalk(stalk, stalk.level(level));
    const auto built = dem::particle::build_stalk(stalk, stalk.level(level), 0.7, 0.7);
    const auto scaled = calbench::dem::particle::scaled(unit, 0.7);
    INFO(level);
    REQUIRE(scaled.shape.radii.size() == built.shape.radii.size());
    for (std::size_t k = 0; k < built.shape.radii.size(); ++k) {
      CHECK(scaled.shape.radii[k] == Approx(built.shape.radii[k]).epsilon(1e-6));
      CHECK((scaled.shape.centres[k] - built.shape.centres[k]).norm() < 1e-9);
    }
    CHECK(scaled.mass.mass == Approx(built.mass.mass).epsilon(1e-4));
    CHECK(scaled.mass.principal_moments(0) == Approx(built.mass.principal_moments(0)).epsilon(1e-4));
    CHECK(scaled.mass.principal_moments(2) == Approx(built.mass.principal_moments(2)).epsilon(1e-4));
    CHECK(scaled.diameter == Approx(0.7 * stalk.diameter));
  }
}

TEST_CASE("calbench run density --quick gives back the input density and a plausible bulk density", "[cli]") {
  TemporaryFolder out;
  const auto r = run_calbench("run density --quick --json --out \"" + out.path.string() + "\"");
  INFO(r.err);
  REQUIRE(r.status == 0);
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"quantity", "unit", "mean", "sd", "n", "samples", "input", "inputs", "details", "seed",
                          "version", "artefacts"})
    CHECK(j.contains(key));
  CHECK(j["n"] == 4);
  CHECK(j["unit"] == "kg/m^3");
  CHECK(j["input"].get<double>() == Approx(326.0));  // Table 1
  // Each particle's volume has a relative standard error below 0.3 % at 40 cells per diameter.
  CHECK(std::abs(j["mean"].get<double>() - 326.0) < 2.0);
  const auto& d = j["details"];
  CHECK(d["closed_cavity_fraction"]["max"].get<double>() < 1e-3);
  // Short stalks poured loose: a solid fraction between loose random packings of elongated
  // particles (~0.4-0.55) widened for a 2.5-stalk container's walls.
  const double fraction = d["bulk_solid_fraction"]["mean"].get<double>();
  CHECK(fraction > 0.3);
  CHECK(fraction < 0.65);
  CHECK(d["bulk_underfilled_pours"].empty());
  // Counting whole stalks by their centres or sampling the volume inside agree to a few stalks.
  CHECK(d["bulk_density_by_centres"]["mean"].get<double>() ==
        Approx(d["bulk_density"]["mean"].get<double>()).epsilon(0.1));
  CHECK(std::filesystem::exists(out.path / "density_particles.csv"));
  CHECK(std::filesystem::exists(out.path / "density_pours.csv"));
}

TEST_CASE("Full-size stalks that fill the tube up to the factory end the pour early with the container overfilled",
          "[cli]") {
  // size_min_factor = 1: every stalk at the largest size, twice the mean volume of the 0.5-1 law, so
  // the 55 stalks of --quick stand up to the insertion zone before all are in. The pour once waited
  // 20 s of simulated time for room and then failed.
  TemporaryFolder out;
  const auto r = run_calbench("run density --quick --json --set particle.size_min_factor=1 --out \"" +
                              out.path.string() + "\"");
  INFO(r.err);
  REQUIRE(r.status == 0);
  const auto d = nlohmann::json::parse(r.out)["details"];
  CHECK(d["bulk_pours_ended_at_factory"] == nlohmann::json::array({1}));
  CHECK(d["bulk_underfilled_pours"].empty());
  const auto table = calbench::calibration::DataTable::read(out.path / "density_pours.csv");
  const double inserted = table.numeric_column("inserted")[0];
  CHECK(inserted > 20);
  CHECK(inserted < 55);
  CHECK(table.numeric_column("fill_level_mm")[0] > 40.0);  // above the 40 mm rim
}

TEST_CASE("A density set on the command line is the density the immersion gives back", "[cli]") {
  // The stalk is built after the config's density is read, so its mass follows the setting (it once
  // kept the template's 326 kg/m^3 whatever was set).
  TemporaryFolder out;
  const auto r = run_calbench("run density --quick --json --set material.particle_density=300 --out \"" +
                              out.path.string() + "\"");
  INFO(r.err);
  REQUIRE(r.status == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["input"].get<double>() == Approx(300.0));
  CHECK(std::abs(j["mean"].get<double>() - 300.0) < 2.0);
}

TEST_CASE("The default density test: the paper-level clump displaces its own volume, 5.6 % less than its cylinder",
          "[slow]") {
  // Pinned from the default run (seed 1): rho = 325.99 +- 0.03 (sd, n = 20), no closed cavity,
  // m / V_cylinder = 307.9 kg/m^3 (the scalloped shell's union is 5.6 % smaller than the
  // cylinder), poured bulk density 179 kg/m^3 (solid fraction 0.55) in the 80 mm container.
  TemporaryFolder out;
  const auto r = run_calbench("run density --json --out \"" + out.path.string() + "\"");
  INFO(r.err);
  REQUIRE(r.status == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["n"] == 20);
  CHECK(j["mean"].get<double>() == Approx(326.0).margin(0.2));
  const auto& d = j["details"];
  CHECK(d["envelope_density"]["mean"].get<double>() == Approx(307.9).margin(0.5));
  CHECK(d["bulk_underfilled_pours"].empty());
  CHECK(d["bulk_solid_fraction"]["mean"].get<double>() > 0.45);
  CHECK(d["bulk_solid_fraction"]["mean"].get<double>() < 0.62);
}
