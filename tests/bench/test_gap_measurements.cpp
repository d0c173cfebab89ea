// The gap diagnosis's measurement files (bench/gap/measurements.hpp), the observables read from a
// lab test's result.json (bench/gap/observables.hpp) and where a gap lies (bench/gap/where.hpp).
#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "bench/gap/consistency.hpp"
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
  CHECK_THAT(error_of("[rolling.rolling_friction]\nmean = 0.1\nsd = 0.01\nstandard_error = 0.001\n"),
             Contains("m.toml:4") && Contains("rolling.rolling_friction.standard_error") && Contains("not both"));
  CHECK_THAT(error_of("[rolling.rolling_friction]\nmean = 0.1\nsd = 0.01\nn = 4\ndof = 3\n"),
             Contains("m.toml:5") && Contains("rolling.rolling_friction.dof") && Contains("only with standard_error"));
  CHECK_THAT(error_of("[rolling.rolling_friction]\nmean = 0.1\nstandard_error = 0.001\ndof = 0.5\n"),
             Contains("rolling.rolling_friction.dof"));
}

TEST_CASE("A fitted quantity's standard error and dof are read as given, and sd over n repeats has n - 1 dof", "[unit]") {
  const auto set = parse(
      "[rolling.rolling_friction]\nmean = 0.11\nstandard_error = 0.002\ndof = 14\n"
      "[rolling.intercept]\nmean = 0.3\nstandard_error = 0.01\n"
      "[incline.static_friction]\nmean = 0.62\nsd = 0.03\nn = 10\n"
      "[incline.slip_angle]\nmean = 32.0\nsd = 1.0\n");
  CHECK(*set.find("rolling", "rolling_friction")->standard_error() == 0.002);
  CHECK(*set.find("rolling", "rolling_friction")->degrees_of_freedom() == 14.0);
  CHECK(*set.find("rolling", "intercept")->standard_error() == 0.01);
  CHECK(!set.find("rolling", "intercept")->degrees_of_freedom());  // unknown: taken as exact
  CHECK(*set.find("incline", "static_friction")->standard_error() == Approx(0.03 / std::sqrt(10.0)));
  CHECK(*set.find("incline", "static_friction")->degrees_of_freedom() == 9.0);
  CHECK(!set.find("incline", "slip_angle")->degrees_of_freedom());  // sd from elsewhere, no n
  const auto back = parse(gap::format_measurements(set, ""));
  CHECK(back.find("rolling", "rolling_friction")->se == 0.002);
  CHECK(back.find("rolling", "rolling_friction")->se_dof == 14.0);
  CHECK(!back.find("rolling", "intercept")->se_dof);
}

TEST_CASE("A written measurement file reads back to the same numbers exactly", "[unit]") {
  gap::MeasurementSet set;
  set.material = "cotton_stalk";
  set.description = "a \"quoted\" description";
  set.measurements.push_back({"repose", "angle", "deg", 0.1 + 0.2, 1.0 / 3.0, 20, "ours", "", std::nullopt, std::nullopt});
  set.measurements.push_back({"rolling", "intercept", "1", -1e-17, std::nullopt, std::nullopt, "", "", std::nullopt, std::nullopt});
  set.measurements.push_back({"density", "particle_density", "kg/m^3", 326.0, std::nullopt, 4, "", "", std::nullopt, std::nullopt});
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
  CHECK(!by_name.at("rolling_friction").value->standard_error);  // one repeat, no fitted slope
  CHECK(*by_name.at("intercept").value->dof == 14.0);              // a line through 16 points

  // With the fitted slope, mu_r is the pooled fit's slope with its regression se (n - 2 dof),
  // not the repeats' spread.
  nlohmann::json fitted = rolling;
  fitted["n"] = 2;
  fitted["sd"] = 1e-5;
  fitted["details"]["fit"]["slope"] = 0.21;
  fitted["details"]["fit"]["slope_standard_error"] = 0.003;
  for (const auto& o : gap::simulated_observables(fitted)) by_name[o.spec->name] = o;
  CHECK(by_name.at("rolling_friction").value->value == 0.21);
  CHECK(*by_name.at("rolling_friction").value->standard_error == 0.003);
  CHECK(*by_name.at("rolling_friction").value->dof == 14.0);
}

TEST_CASE("Standardised residuals combine both standard errors, and a test is implausible past 3", "[unit]") {
  const auto measured = parse(
      "[repose.angle]\nmean = 26.0\nsd = 2.0\nn = 4\n"          // se 1
      "[repose.angle_x]\nmean = 40.0\n"                         // no sd: simulation's only
      "[incline.static_friction]\nmean = 0.70\nsd = 0.4\nn = 400\n"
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
  // t over the measurement's se alone (the simulation's is 0, with 2 dof), nu its n - 1; z its normal score.
  CHECK(*in.residuals[0].t == Approx((0.70 - 0.62) / 0.02));
  CHECK(*in.residuals[0].dof == Approx(399.0));
  CHECK(*in.residuals[0].z == Approx(gap::normal_score(4.0, 399.0)));
  CHECK(*in.residuals[0].z < 4.0);
  CHECK(in.implausible());
  const auto& re = report.tests[1];
  REQUIRE(re.residuals.size() == 2);
  CHECK(*re.residuals[0].t == Approx(-4.0 / 2.0));  // sqrt(1 + 3) = 2
  // Welch: se^2 1 (dof 3) and 3 (dof 1): (1 + 3)^2 / (1/3 + 9/1).
  CHECK(*re.residuals[0].dof == Approx(16.0 / (1.0 / 3.0 + 9.0)));
  CHECK(*re.residuals[0].z == Approx(gap::normal_score(-2.0, 16.0 / (1.0 / 3.0 + 9.0))));
  CHECK(*re.residuals[1].t == Approx((40.0 - 32.0) / 1.0));  // angle_x: se of 31, 33 is 1, one dof
  // One degree of freedom is Cauchy: P(T > 8) = 1/2 - atan(8)/pi = 0.0396, whose normal score is 1.755.
  CHECK(*re.residuals[1].z == Approx(1.7549).margin(1e-3));
  // No sd in the measurement: an upper bound on |z|, left out of the implausibility.
  CHECK_THAT(re.residuals[1].note, Contains("measurement has no sd"));
  CHECK(re.residuals[0].counted);
  CHECK(!re.residuals[1].counted);
  CHECK(*re.implausibility == Approx(std::abs(*re.residuals[0].z)));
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
  CHECK_THAT(gap::where_table(report), Contains("IMPLAUSIBLE (worst: static_friction)") && Contains("+1.76*") && Contains("dof"));
}

TEST_CASE("A residual's normal score matches Student's t tables, and Welch's degrees of freedom combine two ses",
          "[statistics]") {
  // Two-sided 95 % points of Student's t (any table): their normal score is 1.960.
  CHECK(gap::normal_score(4.303, 2.0) == Approx(1.960).margin(1e-3));
  CHECK(gap::normal_score(2.776, 4.0) == Approx(1.960).margin(1e-3));
  CHECK(gap::normal_score(-2.776, 4.0) == Approx(-1.960).margin(1e-3));
  CHECK(gap::normal_score(2.086, 20.0) == Approx(1.960).margin(1e-3));
  // 99.9 % one-sided at 10 dof: t = 4.144, z = 3.090.
  CHECK(gap::normal_score(4.144, 10.0) == Approx(3.090).margin(2e-3));
  CHECK(gap::normal_score(3.0, std::nullopt) == 3.0);
  CHECK(gap::normal_score(0.0, 3.0) == 0.0);
  // Far in the tail (the t distribution's tail underflows): finite, growing, below t.
  const double far = gap::normal_score(1e200, 2.0), farther = gap::normal_score(1e250, 2.0);
  CHECK(std::isfinite(far));
  CHECK(farther > far);
  CHECK(far > 38.0);
  // The slope dz/dt, against a finite difference.
  for (double t : {0.5, 3.0, 40.0}) {
    const double h = 1e-5 * t;
    CHECK(gap::normal_score_slope(t, 3.0) ==
          Approx((gap::normal_score(t + h, 3.0) - gap::normal_score(t - h, 3.0)) / (2 * h)).epsilon(1e-4));
  }
  CHECK(gap::welch_dof(1.0, 3.0, 0.0, std::nullopt) == Approx(3.0));
  CHECK(gap::welch_dof(1.0, 9.0, 1.0, 9.0) == Approx(18.0));
  CHECK(!gap::welch_dof(0.5, std::nullopt, 1.0, std::nullopt));
  CHECK(gap::welch_dof(1.0, std::nullopt, 1.0, 4.0) == Approx(16.0));  // (1 + 1)^2 / (0 + 1/4)
}

TEST_CASE("The parameter check: a calibrated value against its independent measurement, a set one by the "
          "round trip through its test's virtual twin, stalk-stalk ones as not measured",
          "[unit]") {
  const auto measured = parse(
      "[incline.static_friction]\nmean = 0.62\nsd = 0.02\nn = 4\n"  // se 0.01
      "[rolling.rolling_friction]\nmean = 0.16\n"                   // no sd
      "[compression.youngs_modulus]\nmean = 4.34e9\n"
      "[restitution.restitution]\nmean = 0.56\nsd = 0.05\nn = 25\n");
  const nlohmann::json repose = {
      {"test", "repose"},
      {"inputs",
       {{"stalk_stalk", {{"restitution", 0.45}, {"static_friction", 0.47}, {"rolling_friction", 0.16}}},
        {"stalk_steel", {{"restitution", 0.56}, {"static_friction", 0.66}, {"rolling_friction", 0.16}}},
        {"stalk_youngs_modulus", 1e7}}}};
  const nlohmann::json rolling = {{"test", "rolling"}, {"mean", 0.111}, {"standard_error", 0.004}, {"n", 16}, {"sd", 0.016},
                                  {"details", {{"fit", {{"slope", 0.111}, {"slope_standard_error", 0.004}, {"n", 16}}}}}};
  const nlohmann::json restitution = {{"test", "restitution"}, {"mean", 0.50}, {"standard_error", 0.005}, {"n", 10}, {"sd", 0.0158}};
  const auto where = gap::locate_gap(measured, {{"rolling", rolling}, {"restitution", restitution}});
  // The campaign calibrated the stalk-steel static friction (to 0.66) and X2.
  const auto checks = gap::check_parameters(
      repose, {"contact.stalk_steel.static_friction", "contact.stalk_stalk.static_friction"}, measured, where);
  std::map<std::string, gap::ParameterCheck> by;
  for (const auto& c : checks) by[c.parameter] = c;
  REQUIRE(checks.size() == 7);  // density and Poisson's ratio are not among these inputs
  CHECK(by.at("contact.stalk_stalk.static_friction").role == "calibrated");
  CHECK(by.at("contact.stalk_stalk.static_friction").verdict == "not measured independently (calibrated only)");
  CHECK(by.at("contact.stalk_stalk.restitution").role == "set");
  CHECK(by.at("contact.stalk_stalk.restitution").verdict == "not measured independently");
  // Calibrated 0.66 against 0.62 +- 0.01: z = 4, inconsistent.
  const auto& mu = by.at("contact.stalk_steel.static_friction");
  CHECK(mu.role == "calibrated");
  CHECK(*mu.z == Approx(4.0));
  CHECK_THAT(mu.verdict, Contains("inconsistent"));
  // Set to the measurement, and its virtual test returns 0.111: a bound only (no measured sd).
  const auto& mur = by.at("contact.stalk_steel.rolling_friction");
  CHECK(mur.role == "set");
  CHECK(*mur.returned == 0.111);
  CHECK(mur.z_is_bound);
  CHECK_THAT(mur.verdict, Contains("undetermined (no measured sd") && Contains("returns 0.111") && Contains("-30.6 %"));
  // Restitution: returned 0.50 against 0.56 +- 0.01 (and the simulation's 0.005): counted, inconsistent.
  const auto& e = by.at("contact.stalk_steel.restitution");
  CHECK(!e.z_is_bound);
  CHECK(*e.z > 3.0);  // z = (measured - simulated) / se
  CHECK_THAT(e.verdict, Contains("inconsistent"));
  CHECK_THAT(by.at("particles.youngs_modulus").verdict, Contains("reduced on purpose") && Contains("0.0023"));
  const auto j = gap::consistency_json(checks);
  CHECK(j.size() == 7);
  CHECK(j[0].contains("verdict"));
  CHECK_THAT(gap::consistency_table(checks), Contains("contact.stalk_steel.rolling_friction"));
  CHECK(gap::check_parameters(nullptr, {}, measured, where).empty());
}
