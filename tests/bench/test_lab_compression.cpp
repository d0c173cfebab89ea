// `calbench run compression` (bench/lab/compression_test.cpp): the plate compression test of section
// 2.3.2 of Liu et al. (cotton-stalk DEM calibration, open access) over repeats, with its rate sweep.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "bench/lab/compression.hpp"
#include "bench/lab/lab_test.hpp"
#include "bench/particle/stalk_template.hpp"
#include "tests/support/run_command.hpp"

using namespace calbench;
using calbench::test::run_calbench;
using calbench::test::TemporaryFolder;

namespace {

lab::compression::Settings quick_settings(const std::vector<std::string>& sets) {
  auto document = config::Document::parse(lab::default_config_text("compression"), "embedded:lab/compression.toml");
  document.take_section("quick", true);
  for (const auto& s : sets) document.set(s);
  const auto root = document.root();
  auto settings = lab::compression::read_settings(root);
  root.finish_all();
  return settings;
}

std::size_t lines_of(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::size_t n = 0;
  for (std::string line; std::getline(in, line);) ++n;
  return n;
}

}  // namespace

TEST_CASE("A repeat's pose lies in the tilt cone, is the same for the same seed and level for no tilt", "[unit]") {
  auto s = quick_settings({"specimen.level=\"coarse\""});
  for (std::uint64_t seed = 1; seed < 200; ++seed) {
    const auto p = lab::compression::draw_pose(s, seed);
    CHECK(p.tilt >= 0.0);
    CHECK(p.tilt <= s.tilt_max);
    CHECK(p.roll >= 0.0);
    CHECK(p.roll < 2.0 * M_PI);
    const auto again = lab::compression::draw_pose(s, seed);
    CHECK(again.tilt == p.tilt);
    CHECK(again.roll == p.roll);
    // The axis is turned from the plates' normal by exactly the tilt.
    const dem::Vec3 axis = p.orientation() * dem::Vec3::UnitZ();
    CHECK(std::acos(std::clamp(axis.z(), -1.0, 1.0)) == Approx(p.tilt).margin(1e-9));
  }
  s.tilt_max = 0.0;
  CHECK(lab::compression::draw_pose(s, 7).tilt == 0.0);
}

TEST_CASE("The rate sweep's kinetic energy over work falls with slower loading, and E levels off", "[physics]") {
  const auto s = quick_settings({"specimen.level=\"medium\""});
  const auto pose = lab::compression::draw_pose(s, 3);
  const double end = s.fit_to_strain * s.base.stalk.length;
  std::vector<double> ratio, modulus;
  for (double v : {4.0, 1.0, 0.25}) {
    const auto r = lab::compression::run_at(s, pose, v, end, 1);
    const auto& last = r.curve.back();
    ratio.push_back(last.kinetic_energy / last.work);
    modulus.push_back(r.youngs_modulus);
    INFO("v " << v << " m/s: KE/W " << ratio.back() << ", E " << r.youngs_modulus << " Pa, " << r.steps << " steps");
    CHECK(r.broken_bonds == 0);
  }
  INFO("KE/W " << ratio[0] << " " << ratio[1] << " " << ratio[2] << "; E " << modulus[0] << " " << modulus[1] << " "
               << modulus[2]);
  // A quarter of the speed: the kinetic energy of a quasi-static shortening (m v^2 / 6 for a
  // linear velocity profile) falls 16 times at the same work; allow for the ringing of the start.
  CHECK(ratio[1] < ratio[0] / 4.0);
  CHECK(ratio[2] < ratio[1] / 4.0);
  // Levelling off: the two slowest rates differ less than the two fastest, and by little
  // (measured: 6 % between 4 and 1 m/s, 0.04 % between 1 and 0.25 m/s).
  CHECK(std::abs(modulus[2] - modulus[1]) < std::abs(modulus[1] - modulus[0]));
  CHECK(std::abs(modulus[2] - modulus[1]) < 0.01 * modulus[2]);
}

TEST_CASE("The Young's modulus factor is a time scale: f E at a plate sqrt(f) times slower", "[physics]") {
  // All stiffnesses times f give the unscaled forces times f at sqrt(f) times the speed, step for
  // step: the contact law, the bonds and the plates are an exact similarity. At f = 1/64 every
  // scaling is a power of two (sqrt(f) = 1/8), so no product rounds differently and the runs agree
  // to the bit. At other factors they agree to round-off amplified by the run: f = 0.25 plus one ulp
  // moves E by 1.75e-5 and nu by 1.3e-4 (f = 0.01: 2.5e-5 and 1.9e-4), against 2 % between the speeds.
  const auto full = quick_settings({"specimen.level=\"medium\""});
  const auto scaled = quick_settings({"specimen.level=\"medium\"", "material.youngs_modulus_factor=0.015625"});
  const auto pose = lab::compression::draw_pose(full, 5);
  const double end = full.fit_to_strain * full.base.stalk.length;
  const auto a = lab::compression::run_at(full, pose, 2.0, end, 1);
  const auto b = lab::compression::run_at(scaled, pose, 0.25, end, 1);
  CHECK(b.steps == a.steps);
  CHECK(b.youngs_modulus * 64.0 == a.youngs_modulus);
  CHECK(b.poisson_ratio == a.poisson_ratio);
  CHECK(b.curve.back().kinetic_energy / b.curve.back().work == a.curve.back().kinetic_energy / a.curve.back().work);
  // And not the same thing as the full modulus at the slower speed (the test can tell them apart).
  const auto slow = lab::compression::run_at(full, pose, 0.2, end, 1);
  CHECK(slow.steps > 5 * a.steps);
  CHECK(std::abs(slow.youngs_modulus - a.youngs_modulus) > 1e-3 * a.youngs_modulus);
}

TEST_CASE("calbench run compression --quick writes E near the calibrated modulus, nu, the rate sweep and its files",
          "[cli]") {
  TemporaryFolder out;
  const auto r = run_calbench("run compression --quick --json --threads 1 --out \"" + out.path.string() + "\"");
  INFO(r.err);
  REQUIRE(r.status == 0);
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"quantity", "mean", "sd", "n", "samples", "input", "difference", "inputs", "details",
                          "artefacts", "wall_seconds"})
    CHECK(j.contains(key));
  const auto quick = quick_settings({});
  CHECK(j["n"].get<int>() == quick.repeats);
  CHECK(j["input"].get<double>() == Approx(4.34e9));  // Table 1
  // The stalk template's bond was calibrated on the paper level to this plate-based E (eq. (6)).
  const double calibrated = lab::load_bond_record(particle::default_stalk_template).youngs_modulus_reached;
  REQUIRE(quick.level == "paper");
  for (const auto& e : j["samples"]) CHECK(std::abs(e.get<double>() / calibrated - 1.0) < 0.3);
  const auto& nu = j["details"]["poisson_ratio"];
  CHECK(nu["input"].get<double>() == Approx(0.35));
  CHECK(nu["mean"].get<double>() > 0.0);
  CHECK(nu["mean"].get<double>() < 0.35);  // the bonded packing's known shortfall, reported not tuned
  CHECK(j["details"]["broken_bonds"]["max"].get<double>() == 0.0);
  const auto& sweep = j["details"]["rate_sweep"];
  REQUIRE(sweep.size() == quick.sweep_speeds.size());
  REQUIRE(sweep.size() >= 2);
  CHECK(sweep[0]["kinetic_to_work"].get<double>() < sweep[1]["kinetic_to_work"].get<double>());
  for (const char* file : {"result.json", "compression_curves.csv", "compression_repeats.csv", "rate_sweep.csv",
                           "rate_sweep_curves.csv"})
    CHECK(std::filesystem::exists(out.path / file));
  CHECK(lines_of(out.path / "compression_repeats.csv") == static_cast<std::size_t>(quick.repeats) + 1);
  CHECK(lines_of(out.path / "rate_sweep.csv") == quick.sweep_speeds.size() + 1);
  CHECK(lines_of(out.path / "compression_curves.csv") > static_cast<std::size_t>(quick.repeats) * 50);
}

TEST_CASE("calbench run compression rejects a misspelt key and a fit window beyond the loading with exit 2",
          "[cli]") {
  TemporaryFolder out;
  const auto misspelt =
      run_calbench("run compression --quick --set loading.plate_sped=1 --out \"" + out.path.string() + "\"");
  CHECK(misspelt.status == 2);
  CHECK(misspelt.err.find("plate_sped") != std::string::npos);
  const auto beyond =
      run_calbench("run compression --quick --set fit.to_strain=0.2 --out \"" + out.path.string() + "\"");
  CHECK(beyond.status == 2);
  CHECK(beyond.err.find("fit.to_strain") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(out.path / "result.json"));
}
