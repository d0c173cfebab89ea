// The gap diagnosis's measurement files (bench/gap/measurements.hpp), the observables read from a
// lab test's result.json (bench/gap/observables.hpp) and where a gap lies (bench/gap/where.hpp).
#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "bench/gap/measurements.hpp"
#include "bench/gap/observables.hpp"
#include "bench/gap/where.hpp"
#include "bench/paper/paper_data.hpp"
#include "tests/support/run_command.hpp"

using namespace calbench;
using Catch::Matchers::Contains;

namespace {

gap::MeasurementSet parse(const std::string& text) { return gap::parse_measurements(text, "m.toml", "."); }

std::string error_of(const std::string& text) {
  try {
    parse(text);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

TEST_CASE("The paper's measurement file gives the paper's numbers from their one source", "[unit]") {
  const auto set = gap::paper_measurements();
  const auto paper = paper::load_paper_data();
  const auto* repose = set.find("repose", "angle");
  REQUIRE(repose);
  CHECK(repose->mean == paper.repose_angle.mean);  // 26.45 deg, Liu et al. 2.4.1
  REQUIRE(repose->sd);
  CHECK(*repose->sd == paper.repose_angle.sd);
  REQUIRE(repose->n);
  CHECK(*repose->n == 20);
  CHECK(repose->unit == "deg");
  CHECK(*repose->standard_error() == Approx(0.57 / std::sqrt(20.0)).epsilon(1e-12));
  CHECK_THAT(repose->source, Contains("2.4.1"));

  const auto* incline = set.find("incline", "static_friction");
  REQUIRE(incline);
  CHECK(incline->mean == paper.table1.stalk_steel_static_friction);
  CHECK(!incline->sd);  // the paper prints no sd for it: no invented uncertainty
  CHECK(!incline->standard_error());
  CHECK(set.find("rolling", "rolling_friction")->mean == paper.table1.stalk_steel_rolling_friction);
  CHECK(set.find("restitution", "restitution")->mean == paper.table1.stalk_steel_restitution);
  CHECK(set.find("density", "particle_density")->mean == paper.table1.stalk_density);
  CHECK(set.find("compression", "youngs_modulus")->mean == paper.table1.stalk_youngs_modulus);
  CHECK(set.measurements.size() == 7);
}

TEST_CASE("A measurement file is read strictly, errors naming the file line and the key", "[unit]") {
  CHECK_THAT(error_of("[repose.angel]\nmean = 30.0\n"), Contains("m.toml:1") && Contains("did you mean 'angle'"));
  CHECK_THAT(error_of("[reposse.angle]\nmean = 30.0\n"), Contains("did you mean 'repose'"));
  CHECK_THAT(error_of("[repose.angle]\nmean = 30.0\nsdev = 1.0\n"),
             Contains("m.toml:3") && Contains("repose.angle.sdev") && Contains("did you mean 'sd'"));
  CHECK_THAT(error_of("[repose.angle]\nmean = 30.0\nunit = \"rad\"\n"),
             Contains("m.toml:3") && Contains("expected 'deg'"));
  CHECK_THAT(error_of("[repose.angle]\nsd = 1.0\n"), Contains("repose.angle.mean"));
  CHECK_THAT(error_of("[repose.angle]\nmean = 30.0\nn = 0\n"), Contains("repose.angle.n"));
  CHECK_THAT(error_of("[repose.angle]\nmean = 30.0\nsd = -1.0\n"), Contains("repose.angle.sd"));
  CHECK_THAT(error_of("[repose.angle]\npaper = \"repose_angle\"\nmean = 3.0\n"), Contains("not both"));
  CHECK_THAT(error_of("[repose.angle]\npaper = \"repose_angel\"\n"),
             Contains("m.toml:2") && Contains("did you mean 'repose_angle'"));
  CHECK_THAT(error_of("[incline.static_friction]\npaper = \"repose_angle\"\n"), Contains("is in 'deg'"));
  CHECK_THAT(error_of("material = \"x\"\n"), Contains("no measurement"));
}

TEST_CASE("A written measurement file reads back to the same numbers exactly", "[unit]") {
  gap::MeasurementSet set;
  set.material = "cotton_stalk";
  set.description = "a \"quoted\" description";
  set.measurements.push_back({"repose", "angle", "deg", 0.1 + 0.2, 1.0 / 3.0, 20, "ours", ""});
  set.measurements.push_back({"rolling", "intercept", "1", -1e-17, std::nullopt, std::nullopt, "", ""});
  set.measurements.push_back({"density", "particle_density", "kg/m^3", 326.0, std::nullopt, 4, "", ""});
  const std::string text = gap::format_measurements(set, "made by a test\n\nsecond line");
  CHECK_THAT(text, Contains("# made by a test\n#\n# second line\n"));
  const auto back = parse(text);
  REQUIRE(back.measurements.size() == 3);
  CHECK(back.description == set.description);
  for (const auto& m : set.measurements) {
    const auto* b = back.find(m.test, m.observable);
    REQUIRE(b);
    CHECK(b->mean == m.mean);  // bit for bit
    CHECK(b->sd == m.sd);
    CHECK(b->n == m.n);
  }
}

TEST_CASE("A measured curve is read from the CSV beside the file, bad cells named by line", "[unit]") {
  test::TemporaryFolder folder;
  std::ofstream(folder.path / "profile.csv") << "radius_m,height_m\n0.0,0.06\n0.02,0.05\n0.05,0.0\n";
  std::ofstream(folder.path / "bad.csv") << "radius_m,height_m\n0.0,0.06\n0.02,x\n";
  std::ofstream(folder.path / "m.toml") << "[repose.angle]\nmean = 30.0\n[repose.profile]\ncsv = \"profile.csv\"\n";
  const auto set = gap::read_measurements(folder.path / "m.toml");
  REQUIRE(set.curves.size() == 1);
  CHECK(set.curves[0].x == std::vector<double>{0.0, 0.02, 0.05});
  CHECK(set.curves[0].y == std::vector<double>{0.06, 0.05, 0.0});
  std::ofstream(folder.path / "b.toml") << "[repose.profile]\ncsv = \"bad.csv\"\n";
  CHECK_THROWS_WITH(gap::read_measurements(folder.path / "b.toml"), Contains("bad.csv:3") && Contains("'x'"));
  std::ofstream(folder.path / "c.toml") << "[repose.profile]\ncsv = \"none.csv\"\n";
  CHECK_THROWS_WITH(gap::read_measurements(folder.path / "c.toml"), Contains("repose.profile.csv"));
}

TEST_CASE("Observables are read from a lab test's result.json, and the ones it lacks are named", "[unit]") {
  const nlohmann::json repose = {
      {"test", "repose"}, {"mean", 30.0}, {"sd", 2.0}, {"n", 2}, {"standard_error", std::sqrt(2.0)},
      {"details",
       {{"repeats",
         {{{"views",
            {{{"direction", "+X"}, {"angle_deg", 29.0}, {"left", {{"angle_deg", 28.0}}}, {"right", {{"angle_deg", 30.0}}}},
             {{"direction", "+Y"}, {"angle_deg", 31.0}, {"left", {{"angle_deg", 32.0}}}, {"right", {{"angle_deg", 30.0}}}}}}},
          {{"views", {{{"direction", "+X"}, {"angle_deg", 33.0}, {"left", {{"angle_deg", 31.0}}}}}}}}}}}};
  std::map<std::string, gap::SimulatedObservable> by_name;
  for (const auto& o : gap::simulated_observables(repose)) by_name[o.spec->name] = o;
  REQUIRE(by_name.at("angle").value);
  CHECK(by_name.at("angle").value->value == 30.0);
  CHECK(*by_name.at("angle").value->standard_error == Approx(std::sqrt(2.0)));
  const auto& x = *by_name.at("angle_x").value;  // two repeats of the +X view: 29 and 33
  CHECK(x.value == Approx(31.0));
  CHECK(x.n == 2);
  CHECK(*x.sd == Approx(std::sqrt(8.0)));
  CHECK(*x.standard_error == Approx(2.0));
  CHECK(by_name.at("left_angle_x").value->value == Approx(29.5));
  const auto& y = *by_name.at("right_angle_y").value;  // one repeat: no spread
  CHECK(y.value == 30.0);
  CHECK(!y.sd);
  CHECK(!y.standard_error);
  // Observables the fixture's result.json lacks are named as such, not silently dropped.
  CHECK(!by_name.at("pile_height").value);
  CHECK_THAT(by_name.at("pile_height").missing, Contains("not in this result.json"));
  CHECK(!by_name.at("profile").value);
  CHECK_THAT(by_name.at("profile").missing, Contains("not in this result.json"));

  const nlohmann::json rolling = {{"test", "rolling"},
                                  {"mean", 0.2},
                                  {"n", 1},
                                  {"sd", nullptr},
                                  {"details", {{"fit", {{"intercept", 0.3}, {"intercept_standard_error", 0.01},
                                                         {"r2", 0.9}, {"n", 16}}}}}};
  for (const auto& o : gap::simulated_observables(rolling)) by_name[o.spec->name] = o;
  CHECK(by_name.at("intercept").value->value == 0.3);
  CHECK(*by_name.at("intercept").value->standard_error == 0.01);
  CHECK(by_name.at("linearity").value->value == 0.9);
  CHECK(!by_name.at("linearity").value->standard_error);
  CHECK(!by_name.at("rolling_friction").value->standard_error);  // one repeat
}

TEST_CASE("Standardised residuals combine both standard errors, and a test is implausible past 3", "[unit]") {
  const auto measured = parse(
      "[repose.angle]\nmean = 26.0\nsd = 2.0\nn = 4\n"          // se 1
      "[repose.angle_x]\nmean = 40.0\n"                         // no sd: simulation's only
      "[incline.static_friction]\nmean = 0.70\nsd = 0.04\nn = 4\n"
      "[compression.youngs_modulus]\nmean = 4.34e9\n");
  const nlohmann::json repose = {{"test", "repose"}, {"mean", 30.0}, {"standard_error", std::sqrt(3.0)},
                                 {"n", 2}, {"sd", std::sqrt(6.0)},
                                 {"details", {{"repeats", {{{"views", {{{"direction", "+X"}, {"angle_deg", 31.0}}}}},
                                                            {{"views", {{{"direction", "+X"}, {"angle_deg", 33.0}}}}}}}}}};
  const nlohmann::json incline = {{"test", "incline"}, {"mean", 0.62}, {"standard_error", 0.0}, {"n", 3}, {"sd", 0.0}};
  const auto report = gap::locate_gap(measured, {{"repose", repose}, {"incline", incline}});
  REQUIRE(report.tests.size() == 2);
  const auto& in = report.tests[0];  // catalogue order: incline before repose
  REQUIRE(in.test == "incline");
  CHECK(*in.residuals[0].z == Approx((0.70 - 0.62) / 0.02));
  CHECK(in.implausible());
  const auto& re = report.tests[1];
  REQUIRE(re.residuals.size() == 2);
  CHECK(*re.residuals[0].z == Approx(-4.0 / 2.0));  // sqrt(1 + 3) = 2
  CHECK(*re.residuals[1].z == Approx((40.0 - 32.0) / 1.0));  // angle_x: se of 31, 33 is 1
  // No sd in the measurement: an upper bound on |z|, left out of the implausibility.
  CHECK_THAT(re.residuals[1].note, Contains("measurement has no sd"));
  CHECK(re.residuals[0].counted);
  CHECK(!re.residuals[1].counted);
  CHECK(*re.implausibility == Approx(2.0));
  CHECK(re.worst == "angle");
  CHECK(!re.implausible());
  REQUIRE(report.missing.size() == 1);
  CHECK_THAT(report.missing[0], Contains("compression.youngs_modulus") && Contains("no simulation of this test"));

  const auto j = gap::where_json(report);
  CHECK(j["where"].size() == 2);
  CHECK(j["where"][0]["implausible"] == true);
  CHECK(j["where"][1]["implausible"] == false);
  CHECK(j["where"][1]["residuals"][1]["counted"] == false);
  CHECK(j["cutoff"] == 3.0);
  CHECK(!j.contains("ranking"));
  CHECK_THAT(gap::where_table(report), Contains("IMPLAUSIBLE (worst: static_friction)") && Contains("+8.00*"));
}
