// The restitution drop test (bench/lab/restitution.hpp; paper section 2.3.3, eq. 7): the filmed
// and tracked drop gives back the contact's e where it should (a sphere, a stalk dropped flat),
// and random stalks give less, by an amount pinned in tests/bench/golden/.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <numeric>

#include "bench/lab/restitution.hpp"
#include "bench/particle/stalk_template.hpp"
#include "tests/support/golden.hpp"
#include "tests/support/run_command.hpp"

using namespace calbench::lab::restitution;
using calbench::test::run_calbench;
using calbench::test::TemporaryFolder;

namespace {

// The defaults of data/lab/restitution.toml (the struct's defaults are the file's).
Settings defaults() {
  Settings s;
  s.stalk = calbench::particle::load_stalk_template(calbench::particle::default_stalk_template);
  return s;
}

double mean(const std::vector<double>& v) { return std::accumulate(v.begin(), v.end(), 0.0) / v.size(); }

double dem_beta(double e) { return calbench::dem::material::damping_ratio_from_restitution(e); }

}  // namespace

TEST_CASE("Eq. (7) is the velocity ratio times sqrt((57 + l^2/r^2) / 48)", "[unit]") {
  CHECK(equation7(0.56, 1.0, 20.0, 5.0) == Approx(0.56 * std::sqrt(73.0 / 48.0)));
  CHECK(equation7(1.12, 2.0, 2.0, 1.0) == Approx(0.56 * std::sqrt(61.0 / 48.0)));
  // Only the aspect ratio matters (the paper's l and r in mm, ours in m).
  CHECK(equation7(0.5, 2.5, 0.02, 0.005) == Approx(equation7(0.5, 2.5, 20.0, 5.0)));
}

TEST_CASE("A sphere dropped on steel gives back the contact restitution through the camera", "[physics]") {
  auto s = defaults();
  s.shape = "sphere";
  s.sphere_radius = 5e-3;
  // At the paper's 20% of the Rayleigh time a 5 mm sphere's contact has only ~14 steps and the DEM
  // returns 0.5515 for 0.56 (measured; 0.5559 at 5%, 0.557 with the full modulus): a quarter of
  // the step isolates the camera from that discretisation error.
  s.time_step_fraction = 0.05;
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const Drop d = run_drop(s, seed);
    INFO("seed " << seed << ": camera V_i/V_0 " << d.camera_ratio << " (" << d.camera_rebound << " / "
                 << d.camera_approach << "), true " << d.true_ratio << ", frame phase " << d.frame_phase);
    CHECK(d.true_ratio == Approx(0.56).margin(0.006));  // gravity during the contact: -0.0013
    CHECK(d.rotation_share < 1e-6);
    // The camera: 0.2 mm pixels, 2 gray levels of noise, 10-frame fits at 510 fps, frame phase at
    // random. Measured errors of V_i/V_0 within 0.0015; the margin is four times that.
    CHECK(d.camera_ratio == Approx(d.true_ratio).margin(0.006));
    CHECK(d.camera_approach == Approx(std::sqrt(2 * 9.81 * 0.3)).epsilon(0.005));
    CHECK(d.camera_g_approach == Approx(9.81).epsilon(0.05));
    // Eq. (7) for a sphere (l = 2 r) reports 12.7% more than the ratio, by construction.
    CHECK(d.camera_e7 == Approx(d.camera_ratio * std::sqrt(61.0 / 48.0)));
  }
}

namespace {

// The coarse chain of full size dropped flat (it lands on its 4 spheres at once), and one sphere of
// restitution e dropped the same way; both at a fine step, so the step's error stays out.
Settings flat_coarse(calbench::dem::ClumpContactMass mass) {
  auto s = defaults();
  s.level = "coarse";
  s.orientation = "flat";
  s.random_size = false;
  s.time_step_fraction = 0.05;
  s.clump_mass = mass;
  return s;
}
Settings one_sphere(double restitution) {
  auto s = defaults();
  s.shape = "sphere";
  s.time_step_fraction = 0.05;
  s.pair.restitution = restitution;
  return s;
}

}  // namespace

TEST_CASE("A stalk dropped flat on N spheres rebounds like one sphere damped sqrt(N) times harder", "[physics]") {
  // Finding: each sphere-plate contact of a clump is damped with the whole clump's mass
  // (F_d = -2 sqrt(5/6) beta sqrt(S_n m*) v, m* = clump mass), so N contacts that land at once act
  // as one contact on M/N with beta x sqrt(N). The coarse chain dropped flat lands on its 4
  // spheres: its e is that of one sphere with beta' = 2 beta(0.56), i.e. an input restitution
  // exp(beta' pi / sqrt(1 - beta'^2)) = 0.294 - not 0.56. (LIGGGHTS's multisphere does the same;
  // contact.clump_mass = "share" is the alternative, below.)
  const Drop flat = run_drop(flat_coarse(calbench::dem::ClumpContactMass::body), 11);
  const double beta = 2.0 * dem_beta(0.56);
  const double e_in = std::exp(beta * M_PI / std::sqrt(1.0 - beta * beta));
  const Drop sphere = run_drop(one_sphere(e_in), 11);
  INFO("flat chain: camera " << flat.camera_ratio << ", true " << flat.true_ratio << " on " << flat.max_sphere_contacts
                             << " spheres; sphere with e_in = " << e_in << ": true " << sphere.true_ratio);
  CHECK(flat.max_sphere_contacts == 4);
  CHECK(flat.rotation_share < 1e-3);
  CHECK(flat.true_ratio < 0.35);
  CHECK(flat.true_ratio == Approx(sphere.true_ratio).margin(0.01));
  CHECK(flat.camera_ratio == Approx(flat.true_ratio).margin(0.006));
}

TEST_CASE("With contact masses shared by volume, a stalk dropped flat rebounds at the contact restitution", "[physics]") {
  // contact.clump_mass = "share": each of the N contacts carries M/N (equal spheres), so each is the
  // contact of a sphere of mass M/N and the flat landing returns the pair's restitution, as one
  // sphere dropped on the plate does (the damping of eq. 3-4 returns e whatever the mass).
  const Drop flat = run_drop(flat_coarse(calbench::dem::ClumpContactMass::share), 11);
  const Drop sphere = run_drop(one_sphere(0.56), 11);
  INFO("flat chain, shared masses: true " << flat.true_ratio << " on " << flat.max_sphere_contacts
                                          << " spheres; one sphere: true " << sphere.true_ratio);
  CHECK(flat.max_sphere_contacts == 4);
  CHECK(flat.rotation_share < 1e-3);
  CHECK(flat.true_ratio == Approx(sphere.true_ratio).margin(0.01));
  CHECK(flat.true_ratio > 0.5);
}

TEST_CASE("Randomly oriented stalks give back less than the contact restitution as velocity ratio, by the pinned amount", "[regression]") {
  auto s = defaults();
  s.level = "coarse";
  std::vector<double> ratio, energy, e7, camera_ratio;
  for (std::uint64_t seed = 100; seed < 108; ++seed) {
    try {
      const Drop d = run_drop(s, seed);
      ratio.push_back(d.true_ratio);
      energy.push_back(d.true_energy_e);
      e7.push_back(d.camera_e7);
      camera_ratio.push_back(d.camera_ratio);
    } catch (const Unmeasured&) {
    }
  }
  REQUIRE(ratio.size() >= 6);
  const auto standard_error = [](const std::vector<double>& v) {
    double ss = 0.0;
    for (double x : v) ss += std::pow(x - mean(v), 2);
    return std::sqrt(ss / (v.size() - 1) / v.size());
  };
  const double se = standard_error(ratio), se_camera = standard_error(camera_ratio);
  INFO("velocity ratio " << mean(ratio) << " (se " << se << "), camera " << mean(camera_ratio) << " (se " << se_camera
                         << "), energy e " << mean(energy) << ", eq. (7) camera " << mean(e7));
  // The camera's V_i/V_0 (picture plane) lies well below the input.
  CHECK(mean(camera_ratio) + 2.0 * se_camera < 0.56);
  // By how much is the particle's shape, with no closed form: the means of these 8 drops (coarse
  // level, default camera), measured by this case, are pinned in tests/bench/golden/ within four
  // standard errors: camera 0.424, the true 3D speed ratio 0.515 (sd 0.07: some drops rebound above
  // 0.56 with the horizontal speed friction gives them).
  const auto pins = calbench::test::golden_file("bench", "random_stalk_drops.txt");
  CHECK(mean(camera_ratio) ==
        Approx(calbench::test::golden_number(pins, "camera_velocity_ratio", mean(camera_ratio))).margin(4.0 * se_camera));
  CHECK(mean(ratio) == Approx(calbench::test::golden_number(pins, "true_velocity_ratio", mean(ratio))).margin(4.0 * se));
}

TEST_CASE("calbench run restitution --quick writes a result with the camera and the true routes", "[cli]") {
  TemporaryFolder out;
  const auto r = run_calbench("run restitution --quick --json --out \"" + out.path.string() + "\"");
  INFO(r.err);
  REQUIRE(r.status == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["test"] == "restitution");
  CHECK(j["equation"] == "eq. (7)");
  CHECK(j["n"] == 3);
  CHECK(j["input"].get<double>() == Approx(0.56));
  const double e = j["mean"].get<double>();
  // eq. (7) on a stalk: the velocity ratio (0.3-0.56) times 1.233. An elastic or a dead model falls out.
  CHECK(e > 0.35);
  CHECK(e < 0.75);
  const auto& d = j["details"];
  for (const char* key : {"camera_velocity_ratio", "true_velocity_ratio", "true_equation7", "true_energy_restitution",
                          "rotation_share_of_rebound_energy", "camera_error_equation7", "equation7_factor"})
    CHECK(d.contains(key));
  CHECK(d["true_velocity_ratio"]["mean"].get<double>() < 0.56);
  CHECK(d["equation7_factor"].get<double>() == Approx(std::sqrt(73.0 / 48.0)));
  CHECK(std::filesystem::exists(out.path / "drops.csv"));
  CHECK(std::filesystem::exists(out.path / "tracks.csv"));
  CHECK(std::filesystem::exists(out.path / "montage.png"));
  CHECK(std::filesystem::exists(out.path / "result.json"));
}

TEST_CASE("calbench run restitution refuses an unknown key and a bad choice before simulating", "[cli]") {
  TemporaryFolder out;
  const auto typo = run_calbench("run restitution --quick --set camera.frame_rat=500 --out \"" + out.path.string() + "\"");
  CHECK(typo.status == 2);
  CHECK_THAT(typo.err, Catch::Contains("frame_rat"));
  const auto bad = run_calbench("run restitution --quick --set particle.orientation=sideways --out \"" +
                                out.path.string() + "\"");
  CHECK(bad.status == 2);
  CHECK_THAT(bad.err, Catch::Contains("orientation"));
}
