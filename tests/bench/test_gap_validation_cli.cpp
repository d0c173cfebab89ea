// `calbench gap validate` (bench/cli/cmd_gap_validate.cpp) end to end on a small suite: the three
// cheap lab tests at --quick, three effects that touch them at full strength, and a control, each
// diagnosed blind against the same three candidates. The suite's figures are asserted, not only its
// shape: every case whose effect shows in the data (some test implausible) must be named, and an
// effect that does not show must not be named instead of "none".
//
// [slow], not [cli]: 79 s wall on an idle 2-core machine (8.7 min loaded), over the default suite's
// budget. History: at first it failed (top-1 1/3): the synthetic means carried the case's sampling
// noise while claiming sd/sqrt(20) (controls read rms z 2), residuals of 2-3 repeats were taken as
// normal, and moisture_cohesion's range reached 0.5 J/m^2, where no stalk slides, so its probes were
// empty. rolling_model = epsd is undetectable in these tests (steady rolling saturates the EPSD
// spring at the CDT torque): it stays in the suite as the case where "none" is the right answer.
#include <catch2/catch.hpp>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "tests/support/run_command.hpp"

using calbench::test::run_calbench;
using calbench::test::TemporaryFolder;
using Catch::Matchers::Contains;
namespace fs = std::filesystem;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

TEST_CASE("gap validate names each strong hidden effect blind, raises no false alarm, and resumes without rerunning",
          "[slow]") {
  TemporaryFolder folder;
  const auto out = folder.path / "validation";
  const std::string arguments =
      "gap validate --quick --tests restitution,incline,rolling --effects tilt_rate,moisture_cohesion,rolling_model "
      "--candidates tilt_rate,moisture_cohesion,rolling_model --strengths full --controls 1 --seed 3 --confirm 1 "
      "--jobs 2 --json --out \"" + out.string() + "\"";
  const auto r = run_calbench(arguments);
  INFO(r.err);
  REQUIRE(r.status == 0);
  const auto j = nlohmann::json::parse(r.out);

  // Structure: one case per full-strength number effect, one per non-neutral rolling model (EDEM's
  // law per element and EPSD), one control; each with its answer; the scores; every output file.
  REQUIRE(j["cases"].size() == 5);
  std::vector<std::string> ids;
  for (const auto& c : j["cases"]) {
    ids.push_back(c["id"]);
    CHECK(c.contains("answer"));
    CHECK(c["ranking"].size() == 3);
    CHECK(c["n_observables"].get<int>() > 0);
  }
  CHECK(ids == std::vector<std::string>{"moisture_cohesion=0.015", "rolling_model=edem_element", "rolling_model=epsd",
                                        "tilt_rate=4", "control-1"});
  CHECK(j["confusion"]["rows"] ==
        nlohmann::json::array({"moisture_cohesion", "rolling_model", "tilt_rate", "control"}));
  CHECK(j["confusion"]["columns"] ==
        nlohmann::json::array({"tilt_rate", "moisture_cohesion", "rolling_model", "none"}));
  for (const char* file : {"validation.json", "cases.csv", "confusion.csv", "summary.txt", "plan.json"})
    CHECK(fs::exists(out / file));
  if (std::system("which gnuplot > /dev/null 2>&1") == 0) CHECK(fs::exists(out / "confusion.png"));
  CHECK(nlohmann::json::parse(slurp(out / "validation.json")) == j);
  // What the diagnosis saw does not name the effect; the synthetic runs that do are gone.
  const std::string seen = slurp(out / "cases" / "tilt_rate=4" / "measurements.toml");
  CHECK_THAT(seen, !Contains("tilt") && !Contains("plate."));
  CHECK(!fs::exists(out / "synth" / "tilt_rate=4"));

  // The result: tilt_rate x4 and moisture at the top of its range move the incline and rolling
  // tests, so both must be named with most of their gap removed. tilt_rate shows in one test
  // (incline |z| > 3); moisture, whose 3 stalks scatter more as they stick, stays below 3 in each
  // test at 2 dof and is found by the ranking over all observables. Nothing may be named wrongly
  // where nothing shows, nor on the control.
  for (const auto& c : j["cases"]) {
    INFO(c["id"]);
    if (c["id"] == "tilt_rate=4" || c["id"] == "moisture_cohesion=0.015") {
      CHECK(c["answer"] == c["effect"]);
      CHECK(c["gap_removed"].get<double>() > 0.5);
    }
    if (c["id"] == "tilt_rate=4") CHECK(!c["implausible_tests"].empty());
  }
  CHECK(j["top1"].get<double>() >= 2.0 / 3.0);
  CHECK(j["detectable"]["cases"].get<int>() >= 1);
  CHECK(j["detectable"]["top1"] == 1.0);
  CHECK(j["detectable"]["undetectable_misattributed"] == 0);
  CHECK(j["false_alarms"] == 0);
  CHECK(j["confusion"]["counts"]["control"]["none"] == 1);

  // Resumed: every case is found done, nothing is simulated again, the figures are the same.
  const auto start = std::chrono::steady_clock::now();
  const auto again = run_calbench(arguments);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  INFO(again.err);
  REQUIRE(again.status == 0);
  CHECK_THAT(again.err, Contains("5 cases (5 done before)"));
  CHECK(nlohmann::json::parse(again.out) == j);
  CHECK(seconds < 10.0);

  // Other settings in the same folder are refused rather than mixed in.
  const auto other = run_calbench("gap validate --quick --tests restitution,incline,rolling --seed 4 --out \"" +
                                  out.string() + "\"");
  CHECK(other.status == 2);
  CHECK_THAT(other.err, Contains("plan.json") && Contains("other settings"));
}

TEST_CASE("gap validate refuses an effect that touches none of the measured tests, before any simulation", "[cli]") {
  TemporaryFolder folder;
  const auto r = run_calbench("gap validate --quick --tests incline --effects substrate --out \"" +
                              (folder.path / "v").string() + "\"");
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Contains("'substrate' touches none of the measured tests (incline)"));
  CHECK(!fs::exists(folder.path / "v" / "plan.json"));
}

TEST_CASE("gap validate --set names a bad override's test or form, before any simulation", "[cli]") {
  TemporaryFolder folder;
  const auto v = (folder.path / "v").string();
  const auto form = run_calbench("gap validate --quick --tests incline --set repeats=3 --out \"" + v + "\"");
  CHECK(form.status == 2);
  CHECK_THAT(form.err, Contains("--set 'repeats=3'") && Contains("TEST:KEY=VALUE"));
  const auto test = run_calbench("gap validate --quick --tests incline --set inclin:repeats=3 --out \"" + v + "\"");
  CHECK(test.status == 2);
  CHECK_THAT(test.err, Contains("inclin"));
  CHECK(!fs::exists(folder.path / "v" / "plan.json"));
}

TEST_CASE("gap validate --done-only runs nothing and scores the cases done so far, listing the rest", "[cli]") {
  TemporaryFolder folder;
  const auto v = (folder.path / "v").string();
  const auto r = run_calbench("gap validate --quick --tests incline --effects tilt_rate --strengths full --controls 1 "
                              "--done-only --json --out \"" + v + "\"");
  INFO(r.err);
  REQUIRE(r.status == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["cases"].empty());
  REQUIRE(j["failed"].size() == 2);  // tilt_rate=4 and control-1, neither run
  CHECK_THAT(j["failed"][0]["error"].get<std::string>(), Contains("not run (--done-only: 0 of 2 cases scored)"));
  CHECK(!fs::exists(folder.path / "v" / "runs"));  // nothing simulated
  CHECK_THAT(slurp(folder.path / "v" / "summary.txt"), Contains("cases without a score"));
}
