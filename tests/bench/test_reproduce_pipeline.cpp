// `calbench reproduce` through all its stages. The default suite runs the chain on a small path (one
// lab test, a campaign over the cheapest lab test: the immersion half of `calbench run density`)
// and resumes it; the full `reproduce --quick` on the embedded repose CCD takes minutes and is [slow].
#include <catch2/catch.hpp>

#include <filesystem>

#include <nlohmann/json.hpp>

#include "bench/campaign/database.hpp"
#include "bench/io/files.hpp"
#include "tests/support/run_command.hpp"
#include "tests/support/small_campaign.hpp"

namespace fs = std::filesystem;
using calbench::test::run_calbench;
using calbench::test::TemporaryFolder;
namespace cp = calbench::campaign;

namespace {

// The tests' small campaign (tests/support/small_campaign.hpp), with a target and two verification runs.
calbench::test::SmallCampaign small_campaign() {
  calbench::test::SmallCampaign c;
  c.target = true;
  return c;
}

}  // namespace

TEST_CASE("reproduce runs a lab test, a campaign, its verification and the report, and a second run continues "
          "without redoing any of them",
          "[cli]") {
  TemporaryFolder tmp;
  const auto file = tmp.path / "small.toml";
  calbench::test::write_small_campaign(file, small_campaign());
  const auto out = tmp.path / "out";
  const std::string args = "reproduce --quick --json --no-pdf --no-progress --campaign \"" + file.string() +
                           "\" --lab-tests restitution --gap-effects drop_height --out \"" + out.string() + "\"";
  const auto first = run_calbench(args);
  INFO(first.err);
  REQUIRE(first.status == 0);
  const auto j = nlohmann::json::parse(first.out);
  // The statistics stage is what it was.
  CHECK(j["compared"].get<int>() > 70);
  CHECK(j["stages"] == nlohmann::json::array({"statistics", "lab", "campaign", "verification", "gap", "report"}));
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
  // gap: the paper's measurements against the lab result there is (restitution), written where the
  // report reads it; the measured tests this path did not simulate are listed as missing, not compared.
  // The one candidate effect (drop_height touches only restitution) is ranked, with the verdict. The
  // paper gives an sd for none of these two tests' measurements (Table 1 prints single values), so no
  // observable counts: the gap before is over 0 observables and the effect's score is the bare
  // penalty of its parameter, -2; the report says the implausibility is undetermined.
  const auto& g = j["gap"];
  CHECK(g["error"] == "");
  CHECK(g["file"] == (out / "campaign" / "gap" / "diagnosis.json").string());
  REQUIRE(fs::exists(out / "campaign" / "gap" / "diagnosis.json"));
  const auto diagnosis = nlohmann::json::parse(calbench::io::read_file(out / "campaign" / "gap" / "diagnosis.json"));
  // Two simulated tests the paper measured: the lab stage's restitution and the campaign's density
  // (at its calibrated point, from the verification runs), in the catalogue's order.
  REQUIRE(diagnosis["where"].size() == 2);
  CHECK(diagnosis["where"][0]["test"] == "density");
  CHECK(diagnosis["where"][1]["test"] == "restitution");
  std::size_t residuals = 0;
  for (const auto& t : diagnosis["where"]) residuals += t["residuals"].size();
  CHECK(residuals >= 2);
  CHECK(g["compared"].get<std::size_t>() == residuals);
  CHECK(g["missing"].get<std::size_t>() == diagnosis["missing"].size());
  CHECK(g["missing"].get<int>() > 0);
  CHECK(g["tests"].size() == 2);
  REQUIRE(g["ranking"].size() == 1);
  CHECK(g["ranking"][0]["effect"] == "drop_height");
  REQUIRE(diagnosis["ranking"].size() == 1);
  CHECK(diagnosis["ranking"][0]["effect"] == "drop_height");
  CHECK(diagnosis["verdict"] == g["verdict"]);
  CHECK(diagnosis["measurements"] == "embedded:gap/cotton_stalk_measurements.toml");
  CHECK(diagnosis["gap_before"]["n"].get<int>() == 0);
  CHECK(diagnosis["ranking"][0]["score"].get<double>() == -2.0);
  for (const auto& t : g["tests"]) CHECK(t["implausibility"].is_null());
  // The density campaign is the baseline of a test the paper measured (particle density).
  CHECK_THAT(g["campaign"].get<std::string>(), Catch::Contains("campaign small"));
  // report: written, not comparable with the paper's design, the lab test's and the gap's sections in it
  CHECK(j["report"]["error"] == "");
  CHECK(fs::exists(out / "report.html"));
  for (const char* id : {"lab", "gap"}) {
    INFO(id);
    CHECK(std::find(j["report"]["sections"].begin(), j["report"]["sections"].end(), id) != j["report"]["sections"].end());
  }
  CHECK_THAT(calbench::io::read_file(out / "report.html"),
             Catch::Contains("Verdict: ") && Catch::Contains("Undetermined: no measured observable with an sd") &&
                 Catch::Contains("drop_height"));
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
  CHECK(k["gap"]["error"] == "");
  CHECK(k["gap"]["tests"] == g["tests"]);
  CHECK(k["gap"]["ranking"] == g["ranking"]);

  // The campaign folder reproduce leaves works with the campaign commands directly: its analysis is
  // stored as `campaign analyze` stores it (the same bytes), verify finds its runs done, status counts them.
  const fs::path campaign = out / "campaign";
  const std::string stored = calbench::io::read_file(campaign / "analysis.json");
  const auto verify = run_calbench("campaign verify \"" + campaign.string() + "\" --json --no-progress");
  INFO(verify.err);
  REQUIRE(verify.status == 0);
  const auto vj = nlohmann::json::parse(verify.out);
  CHECK(vj["done"].get<int>() == 2);
  CHECK(vj["mean"].get<double>() == Approx(v["mean"].get<double>()));
  CHECK(cp::Database::open(campaign / "campaign.sqlite").runs("verification").size() == 2);
  const auto status = run_calbench("campaign status \"" + campaign.string() + "\" --json");
  REQUIRE(status.status == 0);
  const auto sj = nlohmann::json::parse(status.out);
  CHECK(sj["counts"]["design"]["done"].get<int>() == 5);
  CHECK(sj["counts"]["verification"]["done"].get<int>() == 2);
  const auto analyze = run_calbench("campaign analyze \"" + campaign.string() + "\" --json");
  REQUIRE(analyze.status == 0);
  CHECK(analyze.out == stored);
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
  CHECK(j["gap"]["error"] == "");
  CHECK(j["gap"]["tests"].size() >= 3);
  CHECK(j["report"]["error"] == "");
  const auto& sections = j["report"]["sections"];
  for (const char* id : {"design", "anova", "residuals", "single-factor", "interactions", "imaging", "optimum", "lab", "gap"})
    CHECK(std::find(sections.begin(), sections.end(), id) != sections.end());
  for (const auto& note : j["report"]["notes"]) CHECK(note.get<std::string>().find("Figure 6") == std::string::npos);
  CHECK(fs::exists(out / "report.html"));
}
