// The virtual cylinder-lifting repose test (bench/lab/repose.*; Liu et al., cotton stalk DEM
// calibration, section 2.4).
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench/config/strict_toml.hpp"
#include "bench/lab/lab_test.hpp"
#include "bench/lab/repose.hpp"
#include "bench/paper/paper_data.hpp"
#include "imaging/repose_image.hpp"
#include "tests/bench/repose_cone.hpp"
#include "tests/support/run_command.hpp"

namespace {

using calbench::imaging::render::Sphere;
namespace repose = calbench::lab::repose;

calbench::config::Document default_document() {
  return calbench::config::Document::parse(calbench::lab::default_config_text("repose"), "embedded:lab/repose.toml");
}

std::vector<Sphere> cone(double angle_deg, double height, double sphere_radius, double cx = 0.0, double cy = 0.0,
                         double base = 0.0) {
  return calbench::test::repose_cone(angle_deg, height, sphere_radius, cx, cy, base);
}

}  // namespace

TEST_CASE("The repose config's stalk-steel contact is Table 1's and its stalk-stalk defaults are the paper's optimum",
          "[unit]") {
  const auto setup = repose::read_setup(default_document().root());
  const auto paper = calbench::paper::load_paper_data();
  CHECK(setup.stalk_steel.restitution == paper.table1.stalk_steel_restitution);
  CHECK(setup.stalk_steel.sliding_friction == paper.table1.stalk_steel_static_friction);
  CHECK(setup.stalk_steel.rolling_friction == paper.table1.stalk_steel_rolling_friction);
  REQUIRE(paper.optimum.size() == 3);
  CHECK(setup.stalk_stalk.restitution == paper.optimum[0]);
  CHECK(setup.stalk_stalk.sliding_friction == paper.optimum[1]);
  CHECK(setup.stalk_stalk.rolling_friction == paper.optimum[2]);
  CHECK(setup.stalk.density == paper.table1.stalk_density);
  CHECK(setup.cylinder_diameter == Approx(0.100));
  CHECK(setup.cylinder_height == Approx(0.200));
  CHECK(setup.lift_speed == Approx(0.050));
  CHECK(setup.settle_time == Approx(1.8));
  CHECK(setup.total_time == Approx(5.0));
  CHECK(setup.time_step_fraction == Approx(0.2));
}

TEST_CASE("A repose config value out of range is an error naming the key", "[unit]") {
  auto doc = default_document();
  doc.set("contact.stalk_stalk.static_friction=-0.1");
  CHECK_THROWS_WITH(repose::read_setup(doc.root()), Catch::Contains("contact.stalk_stalk.static_friction"));
  auto odd = default_document();
  odd.set("measurement.sectors=7");
  CHECK_THROWS_WITH(repose::read_setup(odd.root()), Catch::Contains("measurement.sectors"));
  auto view = default_document();
  view.set("views.directions=[\"+Z\"]");
  CHECK_THROWS_WITH(repose::read_setup(view.root()), Catch::Contains("views.directions"));
  auto tube = default_document();
  tube.set("apparatus.lifted_cylinder=cone");
  CHECK_THROWS_WITH(repose::read_setup(tube.root()), Catch::Contains("apparatus.lifted_cylinder"));
}

TEST_CASE("The repose apparatus lifts the exact two-sided cylinder by default, the sectored mesh on request", "[unit]") {
  CHECK(repose::read_setup(default_document().root()).lifted_cylinder == "two_sided");
  auto doc = default_document();
  doc.set("apparatus.lifted_cylinder=mesh");
  CHECK(repose::read_setup(doc.root()).lifted_cylinder == "mesh");
}

TEST_CASE("The geometric angle of a cone of spheres is the cone's angle, off-centre too", "[unit]") {
  const calbench::imaging::SideBand band;
  for (double angle : {20.0, 26.45, 35.0}) {
    const auto spheres = cone(angle, 0.06, 0.002, 0.013, -0.007);
    const auto g = repose::geometric_angle(spheres, 0.0, 8, 0.002, band);
    CHECK(g.angle_deg == Approx(angle).margin(0.3));
    CHECK(g.pairs.size() == 4);
    for (const char* d : {"+X", "+Y"}) CHECK(repose::silhouette_angle(spheres, d, 0.0, 0.002, band).angle_deg() ==
                                             Approx(angle).margin(0.3));
  }
}

TEST_CASE("A rendered cone seen along +X and +Y measures its own angle through the image pipeline", "[unit]") {
  auto doc = default_document();
  doc.set("views.field_width=0.30");
  const auto setup = repose::read_setup(doc.root());
  const auto spheres = cone(26.45, 0.06, 0.002);
  calbench::imaging::ReposeImageOptions options;
  options.polarity = calbench::imaging::Polarity::dark;
  for (const char* d : {"+X", "+Y"}) {
    const auto image = calbench::imaging::render::render(spheres, repose::view_camera(setup, d));
    const auto measured = calbench::imaging::measure_repose_image(image, options, d);
    CHECK(measured.angle_deg() == Approx(26.45).margin(0.5));
  }
}

TEST_CASE("calbench run repose --quick --json makes a pile with a physically possible angle and both views",
          "[cli]") {
  calbench::test::TemporaryFolder out;
  const auto r = calbench::test::run_calbench("run repose --quick --json --threads 1 --out \"" + out.path.string() + "\"");
  INFO(r.err);
  REQUIRE(r.status == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["test"] == "repose");
  CHECK(j["unit"] == "deg");
  REQUIRE(j["samples"].size() == 2);
  // A pile of frictional stalks with rolling resistance stands between 15 and 50 deg (the quick
  // pile of 300 stalks is small and steep, 33-40 deg); frictionless or exploding stalks would spread
  // flat (a few degrees) or fail the image pipeline; stalks that never left the cylinder would stand
  // as a column (near 90 deg, or the pile would touch the frame top).
  CHECK(j["mean"].get<double>() > 15.0);
  CHECK(j["mean"].get<double>() < 50.0);
  const auto& rep = j["details"]["repeats"][0];
  for (const auto& v : rep["views"]) {
    CHECK(v["left"]["r2"].get<double>() > 0.8);
    CHECK(v["right"]["r2"].get<double>() > 0.8);
    CHECK(std::filesystem::exists(out.path / v["image"].get<std::string>()));
  }
  CHECK(std::filesystem::exists(out.path / "view_plus_x.f_fit.png"));
  CHECK(std::filesystem::exists(out.path / "result.json"));
  const double geometric = rep["geometric"]["angle_deg"].get<double>();
  CHECK(geometric > 10.0);
  CHECK(geometric < 45.0);
  // Nearly every stalk made is in the pile: the chassis is wider than the pile.
  CHECK(rep["stalks_inserted"].get<int>() == rep["stalks_requested"].get<int>());
  CHECK(rep["stalks_removed"].get<int>() <= rep["stalks_inserted"].get<int>() / 20);
  CHECK(rep["cylinder_cleared_s"].get<double>() > rep["settle_end_s"].get<double>());
  CHECK(j["details"]["paper"]["physical"]["mean_deg"].get<double>() == Approx(26.45));
  CHECK(j["details"]["paper"]["edem_verification_deg"].size() == 5);
}

TEST_CASE("A higher stalk-stalk rolling friction makes a steeper pile at quick fidelity", "[slow]") {
  // Table 3 of the paper: X3 from 0.07 to 0.23 raises the angle from 23.7 to 31.5 deg; the ends of
  // a wider range are compared here, so one pile's scatter (a few degrees) cannot reverse them.
  auto angle = [](double rolling) {
    calbench::test::TemporaryFolder out;
    const auto r = calbench::test::run_calbench("run repose --quick --json --threads 1 --set contact.stalk_stalk.rolling_friction=" +
                                                std::to_string(rolling) + " --out \"" + out.path.string() + "\"");
    INFO(r.err);
    REQUIRE(r.status == 0);
    return nlohmann::json::parse(r.out)["mean"].get<double>();
  };
  const double low = angle(0.02), high = angle(0.30);
  INFO("rolling friction 0.02: " << low << " deg, 0.30: " << high << " deg");
  CHECK(high > low + 2.0);
}
