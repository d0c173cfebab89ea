// The rolling-friction test on an inclined plane (bench/lab/rolling.hpp, section 2.3.5 and eq. (9)
// of Liu et al.): for a smooth roller the paper's C_f, which leaves the rotational energy out, is
// 1 - k (1 - mu_r cot(theta)) with k the translational share of the kinetic energy; with the
// rotational energy in, the slope is mu_r itself.
#include <catch2/catch.hpp>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "bench/lab/lab_test.hpp"
#include "bench/lab/rolling.hpp"
#include "tests/support/run_command.hpp"

using namespace calbench;
using calbench::test::run_calbench;
using calbench::test::TemporaryFolder;

namespace {

lab::rolling::Settings quick_settings(const std::vector<std::string>& sets) {
  auto document = config::Document::parse(lab::default_config_text("rolling"), "embedded:lab/rolling.toml");
  document.take_section("quick", true);
  for (const auto& s : sets) document.set(s);
  const auto root = document.root();
  auto settings = lab::rolling::read_settings(root);
  root.finish_all();
  return settings;
}

struct Series {
  std::vector<double> cot, loss, loss_with_rotation;
};

// EDEM's standard law on a chain of equal spheres lying on the plane: each touches it below its
// centre, at sqrt(x_k^2 + r^2) from the chain's centre of mass (x_k its offset along the axis), and
// carries an equal share of the load; the mean of those distances is the arm the law brakes with.
double chain_contact_arm(const dem::particle::StalkParticle& unit) {
  const double sphere = unit.shape.radii.front();
  double arm = 0.0;
  for (const auto& c : unit.shape.centres) arm += std::hypot((c - unit.mass.centre).norm(), sphere);
  return arm / static_cast<double>(unit.shape.centres.size());
}

Series roll_at(const lab::rolling::Settings& s, const std::vector<double>& angles_deg) {
  Series out;
  for (double a : angles_deg) {
    const auto t = lab::rolling::run_trial(s, a * M_PI / 180.0, 11, 1);
    REQUIRE(t.reached);
    out.cot.push_back(1.0 / std::tan(a * M_PI / 180.0));
    out.loss.push_back(t.loss_ratio);
    out.loss_with_rotation.push_back(t.loss_ratio_with_rotation);
  }
  return out;
}

}  // namespace

TEST_CASE("A straight line through exact points is fitted exactly, with R^2 = 1 and no standard error", "[unit]") {
  const auto f = lab::rolling::fit_line({1, 2, 3, 4}, {2.5, 4.0, 5.5, 7.0});
  CHECK(f.slope == Approx(1.5));
  CHECK(f.intercept == Approx(1.0));
  CHECK(f.r2 == Approx(1.0));
  CHECK(f.slope_standard_error == Approx(0.0).margin(1e-12));
  CHECK_THROWS_AS(lab::rolling::fit_line({1, 1, 1}, {1, 2, 3}), std::invalid_argument);
  CHECK_THROWS_AS(lab::rolling::fit_line({1, 2}, {1, 2}), std::invalid_argument);
}

TEST_CASE("The coarse chain rolls as a smooth roller: eq. (9) gives k mu_r and 1 - k, with rotation mu_r and 0",
          "[physics]") {
  // mu_r = 0.1, not the paper's 0.16; full size, so k is that of the unit particle.
  const auto s = quick_settings({"contact.rolling_friction=0.1", "particle.random_size=false", "contact.rolling=\"cdt\""});
  const auto series = roll_at(s, {20.0, 35.0, 50.0});
  const auto& unit = s.setup.unit;
  const double sphere = unit.shape.radii.front();  // every sphere of the chain has this radius
  const auto expected = lab::rolling::predict_smooth_roller(unit.mass.mass, unit.mass.principal_moments(0), sphere,
                                                            0.1, sphere);
  const auto paper = lab::rolling::fit_line(series.cot, series.loss);
  const auto full = lab::rolling::fit_line(series.cot, series.loss_with_rotation);
  INFO("k = " << expected.translational_share << "; eq. (9) fit " << paper.slope << " cot + " << paper.intercept
              << "; with rotation " << full.slope << " cot + " << full.intercept);
  CHECK(expected.translational_share == Approx(1.0 / 1.4).epsilon(0.05));  // nearly a sphere's 5/7
  CHECK(paper.slope == Approx(expected.slope).epsilon(0.03));
  CHECK(paper.intercept == Approx(expected.intercept).epsilon(0.02));
  CHECK(full.slope == Approx(0.1).epsilon(0.03));
  CHECK(std::abs(full.intercept) < 0.01);
}

TEST_CASE("Under EDEM's standard law the coarse chain is braked at its contacts' distance from its centre",
          "[physics]") {
  // Each of the chain's equal spheres touches the plane below its centre, at sqrt(x_k^2 + r^2)
  // from the chain's centre of mass (x_k its offset along the axis), and carries an equal share of
  // the load, so eq. (9) with rotation has the slope mu_r R / r, R the mean of those distances.
  const auto s = quick_settings({"contact.rolling_friction=0.1", "particle.random_size=false",
                                 "contact.rolling=\"edem_standard\""});
  const auto series = roll_at(s, {20.0, 35.0, 50.0});
  const auto& unit = s.setup.unit;
  const double sphere = unit.shape.radii.front();
  const double arm = chain_contact_arm(unit);
  REQUIRE(arm > 1.25 * sphere);  // 1.32 for the coarse chain: the laws differ measurably
  const auto expected = lab::rolling::predict_smooth_roller(unit.mass.mass, unit.mass.principal_moments(0), sphere,
                                                            0.1, arm);
  const auto paper = lab::rolling::fit_line(series.cot, series.loss);
  const auto full = lab::rolling::fit_line(series.cot, series.loss_with_rotation);
  INFO("R / r = " << arm / sphere << "; eq. (9) fit " << paper.slope << " cot + " << paper.intercept
              << "; with rotation " << full.slope << " cot + " << full.intercept);
  CHECK(paper.slope == Approx(expected.slope).epsilon(0.03));
  CHECK(full.slope == Approx(0.1 * arm / sphere).epsilon(0.03));
  CHECK(std::abs(full.intercept) < 0.01);
}

TEST_CASE("Without rolling resistance a rolling stalk keeps its energy: C_f is its rotational share at every angle",
          "[physics]") {
  const auto s = quick_settings({"contact.rolling=\"none\""});
  const auto series = roll_at(s, {15.0, 45.0});
  for (std::size_t k = 0; k < series.cot.size(); ++k) {
    INFO("cot " << series.cot[k] << ": C_f " << series.loss[k] << ", with rotation " << series.loss_with_rotation[k]);
    CHECK(std::abs(series.loss_with_rotation[k]) < 0.005);
    CHECK(series.loss[k] == Approx(series.loss[0]).epsilon(0.01));
    CHECK(series.loss[k] > 0.25);  // the rotational share eq. (9) counts as loss
  }
}

TEST_CASE("calbench run rolling --quick reports the slope, intercept and R^2 of C_f against cot(theta)", "[cli]") {
  TemporaryFolder out;
  const auto r = run_calbench("run rolling --quick --json --out \"" + out.path.string() + "\"");
  INFO(r.err);
  REQUIRE(r.status == 0);
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"quantity", "mean", "sd", "n", "samples", "input", "difference", "inputs", "details",
                          "seed", "version", "artefacts"})
    CHECK(j.contains(key));
  CHECK(j["n"] == 2);  // one slope per repeat series
  CHECK(j["details"]["reached"] == 16);
  const auto& fit = j["details"]["fit"];
  CHECK(fit["r2"].get<double>() > 0.99);
  // The coarse chain under EDEM's standard law (the config's): slope k mu_r R / r and intercept
  // 1 - k from the chain's own mass, inertia and contact arm (k = 0.69, R = 1.32 r: 0.146 and 0.31);
  // with the rotational energy mu_r R / r.
  const auto unit = quick_settings({}).setup.unit;
  const double sphere = unit.shape.radii.front(), arm = chain_contact_arm(unit);
  const auto expected =
      lab::rolling::predict_smooth_roller(unit.mass.mass, unit.mass.principal_moments(0), sphere, 0.16, arm);
  CHECK(fit["slope"].get<double>() == Approx(expected.slope).epsilon(0.05));
  CHECK(fit["intercept"].get<double>() == Approx(expected.intercept).epsilon(0.05));
  CHECK(j["details"]["fit_with_rotation"]["slope"].get<double>() == Approx(0.16 * arm / sphere).epsilon(0.03));
  CHECK(j["mean"].get<double>() == Approx(fit["slope"].get<double>()).epsilon(0.01));
  CHECK(std::filesystem::exists(out.path / "rolling_trials.csv"));
}

TEST_CASE("The rolling test (medium stalk, 80 rolls) braking at the spheres' radius gives mu_r about 0.11 for the "
          "input 0.16",
          "[slow]") {
  // Pinned from the default run with rolling = "cdt" (seed 1): slope 0.111 +- 0.004, intercept 0.294 +- 0.007,
  // R^2 0.92; with the rotational energy slope 0.14 and intercept 0.05. The paper's E_k leaves
  // out about 30 % of the energy (the intercept), and the ring spheres' bumps lose energy at
  // every angle (the intercept that remains with the rotation included). Limits: 4 standard errors.
  TemporaryFolder out;
  const auto r = run_calbench("run rolling --json --set contact.rolling=cdt --out \"" + out.path.string() + "\"");
  INFO(r.err);
  REQUIRE(r.status == 0);
  const auto j = nlohmann::json::parse(r.out);
  const auto& fit = j["details"]["fit"];
  CHECK(j["details"]["reached"] == 80);
  CHECK(fit["slope"].get<double>() > 0.096);
  CHECK(fit["slope"].get<double>() < 0.126);
  CHECK(fit["intercept"].get<double>() > 0.264);
  CHECK(fit["intercept"].get<double>() < 0.324);
  CHECK(fit["r2"].get<double>() > 0.85);
  CHECK(j["details"]["fit_with_rotation"]["intercept"].get<double>() > 0.02);
  CHECK(j["details"]["fit_with_rotation"]["slope"].get<double>() < 0.16);
}
