// `calbench gap effects | observables | synth | diagnose` (bench/cli/cmd_gap.cpp).
#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "bench/gap/measurements.hpp"
#include "tests/support/run_command.hpp"

using namespace calbench;
using calbench::test::run_calbench;
using calbench::test::TemporaryFolder;
using Catch::Matchers::Contains;

namespace {

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

TEST_CASE("gap effects --json lists each effect's name, stage, parameter, neutral value, range and tests", "[cli]") {
  const auto r = run_calbench("gap effects --json");
  REQUIRE(r.status == 0);
  const auto j = nlohmann::json::parse(r.out);
  REQUIRE(j.is_array());
  bool found = false;
  for (const auto& e : j) {
    if (e["name"] != "moisture_cohesion") continue;
    found = true;
    CHECK(e["stage"] == "contact");
    CHECK(e["parameter"] == "surface_energy");
    CHECK(e["neutral"] == 0.0);
    CHECK(e["range"] == nlohmann::json::array({0.0, 0.015}));
    CHECK(e["tests"] == nlohmann::json::array({"rolling", "incline", "repose"}));
  }
  CHECK(found);
  const auto human = run_calbench("gap effects");
  CHECK(human.status == 0);
  CHECK_THAT(human.out, Contains("rolling_model [contact]") && Contains("one of edem_standard edem_element epsd"));
  // Every observable of the catalogue has a reader (bench/gap/observables.cpp): none is "not simulated".
  CHECK_THAT(run_calbench("gap observables").out, Contains("repose.pile_height [m]") && !Contains("not simulated"));
}

TEST_CASE("gap synth writes a measurement file that does not name its effect, and a control diagnoses consistent",
          "[cli]") {
  TemporaryFolder folder;
  const auto hidden = folder.path / "hidden.toml";
  const auto r = run_calbench("gap synth --tests incline --quick --seed 2 --effect tilt_rate=3 --out \"" +
                              hidden.string() + "\"");
  INFO(r.err);
  REQUIRE(r.status == 0);
  const std::string text = slurp(hidden);
  CHECK_THAT(text, !Contains("tilt") && !Contains("plate."));
  const auto set = gap::read_measurements(hidden);
  const auto* mu = set.find("incline", "static_friction");
  REQUIRE(mu);
  // Observables with simulated repeats are written as those repeats (each one physical repeat).
  REQUIRE(mu->n);
  CHECK(*mu->n >= 2);
  CHECK(mu->sd);
  CHECK(mu->degrees_of_freedom() == Approx(*mu->n - 1.0));
  CHECK(set.find("incline", "slip_angle"));

  // A fitted quantity keeps its fit's se and dof; one without any spread (R^2) is written without
  // an sd, so it is reported and not counted, unless a relative sd is claimed.
  const auto rolling = folder.path / "rolling.toml";
  REQUIRE(run_calbench("gap synth --tests rolling --quick --seed 2 --out \"" + rolling.string() + "\"").status == 0);
  const auto rolled = gap::read_measurements(rolling);
  const auto* slope = rolled.find("rolling", "rolling_friction");
  REQUIRE(slope);
  CHECK(slope->se);
  CHECK(slope->se_dof);
  CHECK(!slope->sd);
  REQUIRE(rolled.find("rolling", "linearity"));
  CHECK(!rolled.find("rolling", "linearity")->standard_error());
  const auto claimed = folder.path / "claimed.toml";
  REQUIRE(run_calbench("gap synth --tests rolling --quick --seed 2 --relative-sd 0.03 --out \"" + claimed.string() + "\"")
              .status == 0);
  const auto* r2 = gap::read_measurements(claimed).find("rolling", "linearity");
  REQUIRE(r2);
  CHECK(r2->n == 20);
  CHECK(*r2->sd == Approx(0.03 * std::abs(rolled.find("rolling", "linearity")->mean)).epsilon(0.01));

  const auto control = folder.path / "control.toml";
  REQUIRE(run_calbench("gap synth --tests incline --quick --seed 2 --out \"" + control.string() + "\"").status == 0);
  // Same seed, same simulation: only the hidden effect separates the two files.
  CHECK(gap::read_measurements(control).find("incline", "static_friction")->mean != mu->mean);
  // Diagnosed at another seed: the control is then another sample of the baseline model itself.
  const auto d = run_calbench("gap diagnose \"" + control.string() + "\" --quick --seed 3 --effects none --json");
  INFO(d.err);
  REQUIRE(d.status == 0);
  const auto j = nlohmann::json::parse(d.out);
  REQUIRE(j["where"].size() == 1);
  CHECK(j["where"][0]["test"] == "incline");
  CHECK(j["where"][0]["implausible"] == false);  // the control: one seed's repeats against another's
  CHECK(j["ranking"].empty());  // --effects none: the where-part only (ranking: test_gap_diagnose_cli.cpp)
}

TEST_CASE("gap diagnose compares the paper's measurements with given results and names what it cannot compare",
          "[cli]") {
  TemporaryFolder folder;
  std::filesystem::create_directories(folder.path / "repose");
  std::ofstream(folder.path / "repose" / "result.json")
      << R"({"test": "repose", "mean": 30.0, "sd": 1.0, "n": 5,
             "inputs": {"stalk_stalk": {"restitution": 0.45, "static_friction": 0.47, "rolling_friction": 0.16},
                        "stalk_steel": {"restitution": 0.56, "static_friction": 0.62, "rolling_friction": 0.16}}})";
  const auto r = run_calbench("gap diagnose paper --effects none --results \"" + folder.path.string() + "\"");
  INFO(r.err);
  REQUIRE(r.status == 0);
  CHECK_THAT(r.out, Contains("repose") && Contains("26.45") && Contains("IMPLAUSIBLE"));
  CHECK_THAT(r.out, Contains("compression.youngs_modulus") && Contains("incline.static_friction"));
  // The parameter check: the stalk-steel friction is Table 1's measurement, whose test was not run here.
  CHECK_THAT(r.out, Contains("the model's parameters against their independent measurements") &&
                        Contains("undetermined (the incline test was not run)"));
  const auto only = run_calbench("gap diagnose paper --effects none --tests repose --json --results \"" +
                                 folder.path.string() + "\"");
  REQUIRE(only.status == 0);
  // --tests leaves the other tests unsimulated, not unmeasured: Table 1 still counts as measured.
  const auto checks = nlohmann::json::parse(only.out)["consistency"];
  REQUIRE(checks.size() == 6);
  CHECK(checks[4]["parameter"] == "contact.stalk_steel.static_friction");
  CHECK(checks[4]["measured"] == 0.62);
  const auto bad = run_calbench("gap synth --effect wet=1 --out x.toml", {folder.path.string()});
  CHECK(bad.status == 2);
  CHECK_THAT(bad.err, Contains("no effect called 'wet'"));
}

TEST_CASE("gap diagnose --set overrides a test's runs, and a bad one is named before any simulation", "[cli]") {
  TemporaryFolder folder;
  const auto runs = (folder.path / "runs").string();
  const auto bad = run_calbench("gap diagnose paper --effects none --set compresion:repeats=2 --keep-runs \"" + runs + "\"");
  CHECK(bad.status == 2);
  CHECK_THAT(bad.err, Contains("--set 'compresion:repeats=2'") && Contains("no lab test called 'compresion'"));
  CHECK(!std::filesystem::exists(folder.path / "runs"));
  // The override reaches the baseline run: 4 incline repeats at --quick instead of its 3.
  const auto r = run_calbench("gap diagnose paper --tests incline --quick --effects none --set incline:repeats=4 --json "
                              "--keep-runs \"" + runs + "\"");
  INFO(r.err);
  REQUIRE(r.status == 0);
  const auto result = nlohmann::json::parse(slurp(folder.path / "runs" / "baseline" / "incline" / "result.json"));
  CHECK(result["n"] == 4);
  CHECK(result["sets"] == nlohmann::json::array({"repeats=4"}));
}
