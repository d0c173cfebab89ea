// The repose test's observables beyond the angle (bench/lab/repose.*; Liu et al., cotton stalk DEM
// calibration, open access, section 2.4.1 for the image route): pile height and base radius in
// metres from the views' pixels, the pile profile, and the config keys the gap diagnosis switches
// (cohesion, size law, camera tilt, threshold), whose defaults must leave the result as it was.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench/config/strict_toml.hpp"
#include "bench/gap/observables.hpp"
#include "bench/lab/lab_test.hpp"
#include "bench/lab/repose.hpp"
#include "imaging/repose_image.hpp"
#include "tests/bench/repose_cone.hpp"
#include "tests/support/run_command.hpp"

namespace {

using calbench::imaging::render::Sphere;
namespace repose = calbench::lab::repose;
using nlohmann::json;

calbench::config::Document default_document() {
  return calbench::config::Document::parse(calbench::lab::default_config_text("repose"), "embedded:lab/repose.toml");
}

std::vector<Sphere> cone(double angle_deg, double height, double sphere_radius, double cx = 0.0, double cy = 0.0,
                         double base = 0.0) {
  return calbench::test::repose_cone(angle_deg, height, sphere_radius, cx, cy, base);
}

struct Measured {
  calbench::imaging::ReposeImageResult image;
  repose::ViewGeometry geometry;
  double base_z = 0.0;  ///< [m] height of the base line the pipeline found (level camera)
};

Measured measure_cone(const repose::Setup& setup, const std::vector<Sphere>& spheres, const char* view) {
  calbench::imaging::ReposeImageOptions options;
  options.polarity = calbench::imaging::Polarity::dark;
  const auto camera = repose::view_camera(setup, view);
  const auto image = calbench::imaging::render::render(spheres, camera);
  Measured m;
  m.image = calbench::imaging::measure_repose_image(image, options, view);
  const double metres_per_px = setup.field_width / setup.width_px;
  m.geometry = repose::view_geometry(m.image, metres_per_px, setup.bin_width);
  m.base_z = camera.look_at[2] + (0.5 * setup.height_px - m.image.base_y_px) * metres_per_px;
  return m;
}

// A repose run cheap enough for the default suite (a few seconds): the --quick pile with fewer
// stalks on a smaller paved chassis. Every stage runs (fill, settle, lift, rest, views, fits).
const std::vector<std::string> cheap{"particles.count=150", "apparatus.chassis_diameter=0.22",
                                     "apparatus.chassis_attempts=4000", "views.field_width=0.2",
                                     "views.width_px=800", "views.height_px=300"};

json run_cheap(const std::vector<std::string>& extra, const std::string& label, calbench::test::TemporaryFolder& folder) {
  calbench::lab::LabRunOptions o;
  o.quick = true;
  o.seed = 3;
  o.sets = cheap;
  o.sets.insert(o.sets.end(), extra.begin(), extra.end());
  o.out = folder.path / label;
  o.show_progress = false;
  return calbench::lab::run_lab_test("repose", o);
}

// Timings and the typed overrides may differ between two runs of the same pile; nothing else.
void strip(json& j) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end();) {
      if (it.key().find("wall_seconds") != std::string::npos)
        it = j.erase(it);
      else
        strip(*it++);
    }
  } else if (j.is_array()) {
    for (auto& e : j) strip(e);
  }
}
json comparable(json r) {
  for (const char* k : {"out", "sets", "config_sources", "artefacts", "wall_seconds"}) r.erase(k);
  strip(r);
  return r;
}

}  // namespace

TEST_CASE("A rendered cone's height and base radius come back in metres from the views' pixels", "[unit]") {
  const auto setup = repose::read_setup(default_document().root());
  const double angle = 30.0, height = 0.06, slope = std::tan(angle * M_PI / 180.0);
  const auto spheres = cone(angle, height, 0.002);
  for (const char* view : {"+X", "+Y"}) {
    INFO(view);
    const auto m = measure_cone(setup, spheres, view);
    const auto& g = m.geometry;
    // Measured from the base line the pipeline found (the lowest pile row: the outer ring's sphere
    // bottoms, 1-3 mm below z = 0): the apex at `height`, the toe where the cone's surface meets that
    // line. 0.2 mm pixels (0.30 m over 1500 px); the toes are the fitted lines' and inherit the
    // angle's error (0.3 deg moves the toe of a 60 mm pile by 60 mm x 0.3 deg / sin^2(30 deg) ~ 1.3 mm).
    CHECK(m.base_z < 0.0);
    CHECK(m.base_z > -0.004);
    CHECK(g.pile_height == Approx(height - m.base_z).margin(0.0004));
    CHECK(g.base_radius == Approx((height - m.base_z) / slope).margin(0.002));
    // The profile: h(r) = H - r tan(theta) above the base line, along the flank (the cap and the toe left out).
    const auto p = repose::combine_profiles({g.left_profile, g.right_profile}, setup.bin_width);
    REQUIRE(p.radius.size() > 20);
    for (std::size_t i = 0; i < p.radius.size(); ++i) {
      if (p.radius[i] < 0.2 * g.base_radius || p.radius[i] > 0.8 * g.base_radius) continue;
      INFO("r = " << p.radius[i]);
      CHECK(p.height[i] == Approx(height - m.base_z - p.radius[i] * slope).margin(0.0015));
      CHECK(p.sd[i] < 0.0015);
    }
  }
}

TEST_CASE("A camera pitched down sees the near toe lower and the apex shortened by the cosine", "[unit]") {
  auto doc = default_document();
  doc.set("views.height_px=1000");  // 0.2 m of height: room for the raised cone below
  const auto level = repose::read_setup(doc.root());
  doc.set("views.tilt_deg=10");
  const auto tilted = repose::read_setup(doc.root());
  CHECK(level.view_tilt_deg == 0.0);
  const auto camera = repose::view_camera(level, "+X");
  CHECK(camera.direction[0] == 1.0);
  CHECK(camera.direction[2] == 0.0);
  const auto down = repose::view_camera(tilted, "+Y");
  CHECK(down.direction[1] == Approx(std::cos(10.0 * M_PI / 180.0)));
  CHECK(down.direction[2] == Approx(-std::sin(10.0 * M_PI / 180.0)));
  // Orthographic and pitched by a: a point at height z and depth x along the view is seen at
  // z cos a + x sin a. The apex (depth 0, H) and the near toe (depth -R) are then H cos a + R sin a
  // apart against H level: the nominal pixel scale reads a taller pile. The camera turns about the
  // picture's centre, so the cone stands 40 mm up here for its near toe to stay in the frame (the
  // test's own chassis is wider than the frame: its base strip sets the base line instead).
  const double angle = 30.0, height = 0.06, radius = height / std::tan(angle * M_PI / 180.0);
  const double a = 10.0 * M_PI / 180.0;
  const auto spheres = cone(angle, height, 0.002, 0.0, 0.0, 0.04);
  const double level_height = measure_cone(level, spheres, "+X").geometry.pile_height;
  const double tilted_height = measure_cone(tilted, spheres, "+X").geometry.pile_height;
  CHECK(tilted_height - level_height == Approx(height * (std::cos(a) - 1.0) + radius * std::sin(a)).margin(0.001));
}

TEST_CASE("The repose test's gap keys are read and checked, errors naming the key", "[unit]") {
  const auto base = repose::read_setup(default_document().root());
  CHECK(base.cohesion == "none");
  CHECK(base.stalk_stalk.surface_energy == 0.0);
  CHECK(base.stalk_steel.surface_energy == 0.0);
  CHECK(base.stalk_template.size_law.min_factor == 0.5);
  CHECK(base.threshold.method == calbench::imaging::Threshold::Method::otsu);
  auto doc = default_document();
  doc.set("contact.cohesion=\"jkr\"");
  doc.set("contact.surface_energy=0.05");
  doc.set("particles.size_min_factor=0.8");
  doc.set("measurement.threshold=\"96\"");
  const auto set = repose::read_setup(doc.root());
  CHECK(set.cohesion == "jkr");
  CHECK(set.stalk_stalk.surface_energy == 0.05);
  CHECK(set.stalk_steel.surface_energy == 0.05);  // the moisture wets every contact unless set apart
  CHECK(set.stalk_template.size_law.min_factor == 0.8);
  CHECK(set.threshold.method == calbench::imaging::Threshold::Method::fixed);
  CHECK(set.threshold.level_gray == 96.0);
  doc.set("contact.stalk_steel.surface_energy=0.01");
  CHECK(repose::read_setup(doc.root()).stalk_steel.surface_energy == 0.01);
  for (const char* bad : {"contact.cohesion=\"glue\"", "contact.surface_energy=-1", "particles.size_min_factor=1.5",
                          "views.tilt_deg=60", "measurement.threshold=\"bright\""}) {
    auto d = default_document();
    d.set(bad);
    const std::string key(bad, std::string(bad).find('='));
    INFO(bad);
    CHECK_THROWS_WITH(repose::read_setup(d.root()), Catch::Contains(key));
  }
}

TEST_CASE("A rolling arm factor brakes as the rolling friction times it: the same pile to the bit", "[unit]") {
  // 0.16 x 0.5 is 0.08 exactly in binary, so both runs give the pair table the same numbers.
  calbench::test::TemporaryFolder folder;
  const json scaled = run_cheap({"contact.rolling_arm_factor=0.5"}, "scaled", folder);
  const json halved = run_cheap({"contact.stalk_stalk.rolling_friction=0.08", "contact.stalk_steel.rolling_friction=0.08"},
                                "halved", folder);
  CHECK(scaled["samples"] == halved["samples"]);
  CHECK(scaled["inputs"]["rolling_arm_factor"] == 0.5);
  CHECK(scaled["inputs"]["stalk_stalk"]["rolling_friction"] == 0.16);
  const json plain = run_cheap({}, "plain", folder);
  CHECK(plain["samples"] != scaled["samples"]);
}

TEST_CASE("The repose gap keys at their defaults leave a pile's result.json as it was, and every observable is read",
          "[unit]") {
  calbench::test::TemporaryFolder folder;
  const json base = run_cheap({}, "base", folder);
  const json explicit_defaults =
      run_cheap({"contact.cohesion=\"none\"", "contact.surface_energy=0", "contact.stalk_steel.surface_energy=0",
                 "particles.size_min_factor=0.5", "views.tilt_deg=0", "measurement.threshold=\"otsu\""},
                "defaults", folder);
  CHECK(comparable(explicit_defaults) == comparable(base));

  const auto& rep = base["details"]["repeats"][0];
  for (const auto& view : rep["views"]) {
    CHECK(view["pile_height_m"].get<double>() ==
          Approx(view["pile_height_px"].get<double>() * 0.2 / 800).epsilon(1e-12));
    // A pile of 150 stalks: a few stalk diameters high, wider than the cylinder.
    CHECK(view["pile_height_m"].get<double>() > 0.015);
    CHECK(view["pile_height_m"].get<double>() < 0.1);
    CHECK(view["base_radius_m"].get<double>() > 0.05);
    CHECK(view["base_radius_m"].get<double>() < 0.11);
    // The cone the two fitted lines describe has its apex at R tan(angle); the pile's rounded or
    // flat top lies below it (measured on this pile, seed 3: H / R 0.52-0.59 against tan(angle) 0.76-1.05).
    const double cone_apex = view["base_radius_m"].get<double>() * std::tan(view["angle_deg"].get<double>() * M_PI / 180.0);
    CHECK(view["pile_height_m"].get<double>() < 1.05 * cone_apex);
    CHECK(view["pile_height_m"].get<double>() > 0.4 * cone_apex);
  }
  for (const char* key : {"profile_csv", "profile_positions_csv"}) {
    INFO(key);
    REQUIRE(rep[key].is_string());
    std::ifstream csv(folder.path / "base" / rep[key].get<std::string>());
    std::string header, line;
    std::getline(csv, header);
    CHECK(header == "radius_m,height_m,sd_m");
    int rows = 0;
    double first_height = -1.0, last_height = -1.0;
    while (std::getline(csv, line)) {
      const double h = std::stod(line.substr(line.find(',') + 1));
      if (rows++ == 0) first_height = h;
      last_height = h;
    }
    CHECK(rows > 10);
    CHECK(first_height > last_height);  // a pile: highest at its axis
  }
  for (const auto& o : calbench::gap::simulated_observables(base)) {
    INFO(o.spec->name << ": " << o.missing);
    CHECK(o.spec->read != nullptr);
    CHECK(o.value.has_value());
  }
}

TEST_CASE("A repose run of several piles plots the first pile's speed series from its own CSV", "[unit]") {
  calbench::test::TemporaryFolder folder;
  const json r = run_cheap({"repeats=2"}, "two", folder);
  REQUIRE(r["details"]["repeats"].size() == 2);
  for (const char* f : {"series_r1.csv", "series_r2.csv", "series.png"}) {
    INFO(f);
    REQUIRE(std::filesystem::exists(folder.path / "two" / f));
    CHECK(std::filesystem::file_size(folder.path / "two" / f) > 1000);
  }
}

TEST_CASE("The repose factory's stalks are a sample of the declared size law, reported with its KS distance",
          "[statistics]") {
  calbench::test::TemporaryFolder folder;
  const json r = run_cheap({}, "sizes", folder);
  const auto& rep = r["details"]["repeats"][0];
  const auto& d = rep["size_delivered"]["diameter_factor"];
  REQUIRE(rep["stalks_inserted"].get<int>() == 150);
  CHECK(d["n"].get<int>() == 150);
  CHECK(d["declared_low"].get<double>() == 0.5);
  CHECK(d["declared_high"].get<double>() == 1.0);
  // Uniform on [0.5, 1]: mean 0.75, sd 0.5 / sqrt(12); 4 standard errors of the mean of 150.
  CHECK(std::abs(d["mean"].get<double>() - 0.75) < 4.0 * 0.5 / std::sqrt(12.0 * 150.0));
  // The whole distribution: a KS test at the 0.1 % level (a sample of the law fails it 1 time in 1000).
  CHECK(d["ks_p_value"].get<double>() > 1e-3);
  CHECK(r["details"]["size_delivered"]["delivery"] == "as_drawn");
  std::ifstream histogram(folder.path / "sizes" / "size_histogram.csv");
  std::string header;
  std::getline(histogram, header);
  CHECK(header == "bin_low,bin_high,count,expected");
  // The recorded sizes come back when the pile is measured again.
  const json again = run_cheap({"measurement.piles_from=\"" + (folder.path / "sizes").string() + "\""}, "again", folder);
  CHECK(again["details"]["repeats"][0]["size_delivered"] == rep["size_delivered"]);
}
