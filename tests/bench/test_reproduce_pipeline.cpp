// `calbench reproduce` through all its stages. The default suite runs the chain on a small path (one
// lab test, a campaign over the cheapest lab test: the immersion half of `calbench run density`)
// and resumes it; the full `reproduce --quick` on the embedded repose CCD takes minutes and is [slow].
#include <catch2/catch.hpp>

#include <filesystem>

#include <nlohmann/json.hpp>

#include "bench/campaign/database.hpp"
#include "bench/io/files.hpp"
#include "tests/support/run_command.hpp"

namespace fs = std::filesystem;
using calbench::test::run_calbench;
using calbench::test::TemporaryFolder;

namespace {

// Particle density by immersion at the lowest fidelity: the response is the measured density minus
// the input density, a few seconds a run.
const char* const small_campaign = R"(
[campaign]
name = "small"
test = "density"
response = "difference"
response_name = "Y"
quick = true
sets = ["bulk.enabled=false", "particle.level=coarse", "samples=2", "immersion.cells_per_diameter=20"]
[design]
kind = "factorial"
levels = 2
center_points = 1
[[factor]]
symbol = "A"
key = "material.particle_density"
low = 300
high = 350
[[factor]]
symbol = "B"
key = "material.plate_density"
low = 7000
high = 8000
[analysis]
model = "linear"
[target]
value = 10.0
[verification]
runs = 2
seed = 500
)";

}  // namespace

TEST_CASE("reproduce runs a lab test, a campaign, its verification and the report, and a second run continues "
          "without redoing any of them",
          "[cli]") {
  TemporaryFolder tmp;
  const auto file = tmp.path / "small.toml";
  calbench::io::write_file_atomically(file, small_campaign);
  const auto out = tmp.path / "out";
  const std::string args = "reproduce --quick --json --no-pdf --no-progress --campaign \"" + file.string() +
                           "\" --lab-tests restitution --out \"" + out.string() + "\"";
  const auto first = run_calbench(args);
  INFO(first.err);
  REQUIRE(first.status == 0);
  const auto j = nlohmann::json::parse(first.out);
  // The statistics stage is what it was.
  CHECK(j["compared"].get<int>() > 70);
  CHECK(j["stages"] == nlohmann::json::array({"statistics", "lab", "campaign", "verification", "report"}));
  // lab
  REQUIRE(j["lab"]["tests"].size() == 1);
  CHECK(j["lab"]["tests"][0]["name"] == "restitution");
  CHECK(j["lab"]["tests"][0]["status"] == "done");
  CHECK(j["lab"]["tests"][0]["mean"].is_number());
  CHECK(fs::exists(out / "lab" / "restitution" / "result.json"));
  // campaign: 4 factorial points and a centre point
  CHECK(j["campaign"]["error"] == "");
  CHECK(j["campaign"]["counts"]["done"].get<int>() == 5);
  CHECK(j["campaign"]["launched"].get<int>() == 5);
  // verification: the optimum of the fit, two runs there, relative errors against the target
  const auto& v = j["verification"];
  CHECK(v["error"] == "");
  CHECK(v["analysed"] == true);
  REQUIRE(v["runs"].size() == 2);
  for (const auto& r : v["runs"])
    CHECK(r["relative_error"].get<double>() == Approx((r["response"].get<double>() - 10.0) / 10.0));
  const auto db_runs = calbench::campaign::Database::open(out / "campaign" / "campaign.sqlite").runs("verification");
  REQUIRE(db_runs.size() == 2);
  CHECK(db_runs[0].actual[0] == Approx(v["optimum"]["factors"]["A"].get<double>()));
  // report: written, not comparable with the paper's design, the lab test's section in it
  CHECK(j["report"]["error"] == "");
  CHECK(fs::exists(out / "report.html"));
  CHECK(std::find(j["report"]["sections"].begin(), j["report"]["sections"].end(), "lab") != j["report"]["sections"].end());
  CHECK(fs::exists(out / "summary.txt"));
  CHECK(fs::exists(out / "reproduce.json"));
  CHECK_THAT(first.err, Catch::Contains("The report is " + (out / "report.html").string()));

  const auto lab_time = fs::last_write_time(out / "lab" / "restitution" / "result.json");
  const auto second = run_calbench(args);
  INFO(second.err);
  REQUIRE(second.status == 0);
  const auto k = nlohmann::json::parse(second.out);
  CHECK(k["lab"]["tests"][0]["status"] == "kept");
  CHECK(fs::last_write_time(out / "lab" / "restitution" / "result.json") == lab_time);
  CHECK(k["campaign"]["launched"].get<int>() == 0);
  CHECK(k["verification"]["launched"].get<int>() == 0);
  CHECK(k["verification"]["mean"].get<double>() == Approx(v["mean"].get<double>()));
}

TEST_CASE("reproduce names an unknown lab test before it simulates anything", "[cli]") {
  TemporaryFolder tmp;
  const auto r = run_calbench("reproduce --lab-tests density,nosuch --out \"" + (tmp.path / "out").string() + "\"");
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Catch::Contains("nosuch"));
  CHECK_FALSE(fs::exists(tmp.path / "out" / "lab"));
}

TEST_CASE("reproduce --quick runs the paper end to end on the embedded default: every lab test, the repose CCD, "
          "five verification runs and the report with the pile's image stages",
          "[slow]") {
  TemporaryFolder tmp;
  const auto out = tmp.path / "out";
  const auto r = run_calbench("reproduce --quick --json --no-progress --out \"" + out.string() + "\"");
  INFO(r.err);
  REQUIRE(r.status == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["lab"]["failed"].get<int>() == 0);
  for (const auto& t : j["lab"]["tests"]) CHECK(t["name"] != "repose");
  CHECK(j["lab"]["tests"].size() >= 4);
  CHECK(j["campaign"]["counts"]["total"].get<int>() == 20);
  CHECK(j["campaign"]["counts"]["done"].get<int>() >= 18);
  CHECK(j["verification"]["runs"].size() == 5);
  CHECK(j["verification"]["done"].get<int>() >= 4);
  CHECK(j["report"]["error"] == "");
  const auto& sections = j["report"]["sections"];
  for (const char* id : {"design", "anova", "residuals", "single-factor", "interactions", "imaging", "optimum", "lab"})
    CHECK(std::find(sections.begin(), sections.end(), id) != sections.end());
  for (const auto& note : j["report"]["notes"]) CHECK(note.get<std::string>().find("Figure 6") == std::string::npos);
  CHECK(fs::exists(out / "report.html"));
}
