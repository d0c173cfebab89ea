// The inclined-plate static friction test (bench/lab/incline.hpp, section 2.3.4 of Liu et al.):
// a stalk along the slope slides at tan(gamma) = mu_s, late by the camera's detection lag; across
// the slope it rolls, far below that angle, and is reported as rolling.
#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "bench/lab/incline.hpp"
#include "bench/lab/lab_test.hpp"
#include "tests/support/run_command.hpp"

using namespace calbench;
using calbench::test::run_calbench;
using calbench::test::TemporaryFolder;

namespace {

constexpr double degree = M_PI / 180.0, g = 9.81;

// The default config with its [quick] section applied and `sets` layered over it.
lab::incline::Settings quick_settings(const std::vector<std::string>& sets) {
  auto document = config::Document::parse(lab::default_config_text("incline"), "embedded:lab/incline.toml");
  document.take_section("quick", true);
  for (const auto& s : sets) document.set(s);
  const auto root = document.root();
  auto settings = lab::incline::read_settings(root);
  root.finish_all();
  return settings;
}

// Plate angle at which a rigid block with Coulomb friction mu has moved `d` along a plate tilting
// at `rate` from atan(mu): a = g (sin - mu cos) grows as g rate t / cos(gamma_c), so
// d = g rate t^3 / (6 cos(gamma_c)) and the lag is rate t.
double onset_with_lag(double mu, double rate, double d) {
  const double critical = std::atan(mu);
  return critical + rate * std::cbrt(6.0 * d * std::cos(critical) / (g * rate));
}

}  // namespace

TEST_CASE("A stalk along the slope slides when tan(gamma) reaches mu_s, late by the detection lag only",
          "[physics]") {
  // mu_s = 0.4, not the paper's 0.62: the answer must follow the input. Slow from 2 deg below.
  for (const char* level : {"coarse", "medium"}) {
    const auto s = quick_settings({"contact.sliding_friction=0.4", "plate.approach_angle_deg=19.8",
                                   std::string("particle.level=\"") + level + "\""});
    const auto t = lab::incline::run_trial(s, 7, 1);
    const double expected = onset_with_lag(0.4, s.tilt_rate, s.slip_threshold);
    INFO(level << ": onset " << t.onset_angle / degree << " deg, atan(mu_s) " << std::atan(0.4) / degree
               << " deg, with the lag " << expected / degree << " deg; rolled fraction " << t.rolled_fraction);
    CHECK(t.motion == "slip");
    CHECK(t.rolled_fraction < 0.05);
    CHECK(t.onset_angle > std::atan(0.4));  // nothing moves before Coulomb allows it
    // Lag predicted for a point block to 0.05 deg (one frame of tilt is 0.01 deg at 5 deg/s).
    CHECK(std::abs(t.onset_angle - expected) < 0.05 * degree);
  }
}

TEST_CASE("A stalk across the slope rolls long before it could slide, and is reported as rolling", "[physics]") {
  const auto s = quick_settings({"plate.orientation=\"across\"", "plate.approach_angle_deg=0.0",
                                 "plate.max_angle_deg=40.0"});
  const auto t = lab::incline::run_trial(s, 3, 1);
  INFO("onset " << t.onset_angle / degree << " deg, rolled fraction " << t.rolled_fraction << ", spin "
                << t.max_axial_spin << " rad/s");
  CHECK(t.motion == "roll");
  CHECK(t.rolled_fraction > 0.8);  // rolling without slip: R |twist| = travel
  CHECK(t.max_axial_spin > 1.0);
  // The coarse chain rolls on its spheres: a rolling moment mu_r N r holds it up to
  // tan(theta) = mu_r (0.16, 9.1 deg), well below atan(mu_s) = 31.8 deg.
  CHECK(std::tan(t.onset_angle) < 0.3);
  CHECK(std::tan(t.onset_angle) > 0.10);
}

TEST_CASE("calbench run incline --quick reports mu_s from the slipping repeats beside the input", "[cli]") {
  TemporaryFolder out;
  const auto r = run_calbench("run incline --quick --json --out \"" + out.path.string() + "\"");
  INFO(r.err);
  REQUIRE(r.status == 0);
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"quantity", "symbol", "mean", "sd", "n", "samples", "input", "difference", "inputs",
                          "details", "seed", "version", "artefacts", "wall_seconds"})
    CHECK(j.contains(key));
  CHECK(j["test"] == "incline");
  CHECK(j["n"] == 3);
  CHECK(j["details"]["slipped"] == 3);
  CHECK(j["details"]["rolled"] == 0);
  CHECK(j["input"].get<double>() == Approx(0.62));
  // Above the input by the detection lag (~0.4 deg at 5 deg/s, +0.011 in tan), never below it.
  const double mean = j["mean"].get<double>();
  CHECK(mean > 0.62);
  CHECK(mean < 0.64);
  CHECK(std::filesystem::exists(out.path / "incline_trials.csv"));
  CHECK(std::filesystem::exists(out.path / "result.json"));
}

TEST_CASE("calbench run incline names the key of a bad orientation and refuses unknown keys", "[cli]") {
  TemporaryFolder out;
  const auto bad = run_calbench("run incline --quick --set plate.orientation=sideways --out \"" +
                                out.path.string() + "\"");
  CHECK(bad.status == 2);
  CHECK(bad.err.find("orientation") != std::string::npos);
  const auto unknown = run_calbench("run incline --quick --set plate.tilt_rate=3 --out \"" + out.path.string() + "\"");
  CHECK(unknown.status == 2);
  CHECK(unknown.err.find("tilt_rate") != std::string::npos);
}

TEST_CASE("The default incline test (medium stalk along the slope) gives back mu_s = 0.62 once the lag is off",
          "[slow]") {
  // The slipping repeats read tan(32.03 deg) = 0.6256: 0.23 deg of detection lag at 2 deg/s over
  // atan(0.62) = 31.80 deg; the multi-sphere contact itself adds nothing measurable. A repeat
  // that tips about its own axis off a ridge of its six-sphere rings is reported as rolling.
  TemporaryFolder out;
  const auto r = run_calbench("run incline --json --out \"" + out.path.string() + "\"");
  INFO(r.err);
  REQUIRE(r.status == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["n"].get<int>() >= 5);
  CHECK(j["mean"].get<double>() > 0.622);
  CHECK(j["mean"].get<double>() < 0.630);
  CHECK(j["details"]["lag_corrected_mu_s"].get<double>() == Approx(0.62).margin(0.003));
}
