// `calbench gap diagnose` end to end (bench/gap/diagnose.hpp, bench/cli/cmd_gap.cpp): a blind
// check on the cheap lab tests at --quick, the run cache, and a campaign's calibrated point as the
// baseline (a fixture campaign whose responses are EDEM's Table 3 and verification values, Liu et
// al., cotton stalk DEM calibration, open access; no simulation).
#include <catch2/catch.hpp>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <numeric>

#include <nlohmann/json.hpp>

#include "bench/campaign/analysis.hpp"
#include "bench/campaign/runner.hpp"
#include "bench/gap/diagnose.hpp"
#include "bench/io/files.hpp"
#include "bench/paper/paper_data.hpp"
#include "calibration/table/data_table.hpp"
#include "tests/support/run_command.hpp"

namespace fs = std::filesystem;
namespace cp = calbench::campaign;
using calbench::test::run_calbench;
using calbench::test::TemporaryFolder;
using Catch::Matchers::Contains;

namespace {

void finish(cp::Database& db, const cp::RunRow& r, double y) {
  db.mark_running(r.run_id, cp::utc_timestamp(), "runs/none", "fixture");
  const nlohmann::json result{{"test", "repose"}, {"mean", y}, {"sd", nullptr}, {"n", 1}, {"samples", nlohmann::json::array({y})},
                              {"details", nlohmann::json::object()}};
  db.mark_finished(r.run_id, "done", y, result.dump(), cp::utc_timestamp(), 0.5, "");
}

// The paper's CCD with Table 3's Y as the responses, analysed; with `verify`, also its five
// verification values at the optimum.
fs::path fixture_campaign(const fs::path& dir, bool analyse, bool verify) {
  auto folder = cp::create_campaign_folder("campaigns/cotton_stalk_repose.toml", dir);
  const auto src = calbench::paper::paper_file("table3_ccd.csv");
  const auto t = calbench::calibration::DataTable::parse(src.text, src.name);
  std::vector<bool> used(t.rows(), false);
  auto r2 = [](double v) { return std::round(v * 100) / 100; };
  for (const auto& r : folder.db.runs("design")) {
    std::size_t k = 0;
    for (; k < t.rows(); ++k)
      if (!used[k] && r2(r.coded[0]) == std::stod(t.cell(k, t.column_index("X1"))) &&
          r2(r.coded[1]) == std::stod(t.cell(k, t.column_index("X2"))) &&
          r2(r.coded[2]) == std::stod(t.cell(k, t.column_index("X3"))))
        break;
    REQUIRE(k < t.rows());
    used[k] = true;
    finish(folder.db, r, std::stod(t.cell(k, t.column_index("Y"))));
  }
  if (!analyse) return dir;
  REQUIRE(run_calbench("campaign analyze \"" + dir.string() + "\"").status == 0);
  if (verify) {
    const auto ca = cp::analyze_campaign(folder);
    folder.db.insert_runs(cp::verification_rows(folder.campaign, ca.optimum.solutions.front().coded));
    const auto values = calbench::paper::load_paper_data().verification_deg;
    const auto rows = folder.db.runs("verification");
    REQUIRE(rows.size() == values.size());
    for (std::size_t i = 0; i < rows.size(); ++i) finish(folder.db, rows[i], values[i]);
  }
  return dir;
}

}  // namespace

TEST_CASE("A tilt rate hidden in synthetic incline and rolling data ranks first among cheap effects, and a re-run "
          "reuses every run",
          "[slow]") {  // 2 min 16 s of diagnosis with a cold cache on 2 cores
  TemporaryFolder folder;
  const auto hidden = folder.path / "hidden.toml";
  const auto s = run_calbench("gap synth --tests incline,rolling --quick --seed 11 --effect tilt_rate=4 --out \"" +
                              hidden.string() + "\"");
  INFO(s.err);
  REQUIRE(s.status == 0);
  const std::string command = "gap diagnose \"" + hidden.string() +
                              "\" --quick --effects moisture_cohesion,tilt_rate,rolling_model --confirm 1 --keep-runs \"" +
                              (folder.path / "runs").string() + "\" --json";
  const auto d = run_calbench(command);
  INFO(d.err);
  REQUIRE(d.status == 0);
  const auto j = nlohmann::json::parse(d.out);
  REQUIRE(j["ranking"].size() == 3);
  const auto& top = j["ranking"][0];
  CHECK(top["effect"] == "tilt_rate");
  CHECK(top["significant"] == true);
  CHECK(top["confirmed"] == true);
  CHECK(top["value"].get<double>() > 2.0);  // hidden: x4
  CHECK(top["gap_after"].get<double>() < 0.2 * top["gap_before"].get<double>());
  CHECK(j["gap_before"]["chi2"] == top["gap_before"]);
  CHECK(j["ranking"][1]["confirmed"] == false);
  CHECK_THAT(j["verdict"].get<std::string>(), Contains("tilt_rate") && Contains("explains the gap"));
  CHECK(j["signatures"]["tilt_rate"]["tests"] == nlohmann::json::array({"incline"}));
  CHECK(j["signatures"]["tilt_rate"]["probes"].size() == 5);  // neutral, x1/4, x4^(-1/3), x4^(1/3), x4
  CHECK(fs::exists(folder.path / "runs" / "signature" / "tilt_rate" / "4" / "incline" / "result.json"));
  // The residuals' baseline and the signatures' neutral twin are different runs: sharing one put the
  // baseline's scatter into every signature (the full validation suite's false alarm).
  CHECK(j["seed"] == 1);
  CHECK(j["baseline_seed"] == 2001);
  const auto seed_of = [&](const char* kind) {
    return nlohmann::json::parse(calbench::io::read_file(folder.path / "runs" / kind / "incline" / "result.json"))["seed"];
  };
  CHECK(seed_of("baseline") == 2001);
  CHECK(seed_of("neutral") == 1);

  // Every run is in the cache now: the same command again gives the same numbers without simulating.
  const auto start = std::chrono::steady_clock::now();
  const auto again = run_calbench(command);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  REQUIRE(again.status == 0);
  CHECK(nlohmann::json::parse(again.out)["ranking"] == j["ranking"]);
  CHECK(seconds < 5.0);
}

TEST_CASE("gap diagnose --campaign takes the campaign's verification runs at its optimum as the repose baseline",
          "[cli]") {
  TemporaryFolder folder;
  const auto dir = fixture_campaign(folder.path / "campaign", true, true);
  const auto b = calbench::gap::campaign_baseline(dir);
  CHECK(b.test == "repose");
  CHECK(b.verification_runs == 5);
  REQUIRE(b.verification);
  const auto values = calbench::paper::load_paper_data().verification_deg;
  const double mean = std::accumulate(values.begin(), values.end(), 0.0) / values.size();
  CHECK((*b.verification)["mean"].get<double>() == Approx(mean));
  // The optimum's three factors, as --set overrides of their config keys.
  int factor_sets = 0;
  for (const auto& s : b.sets) factor_sets += s.rfind("contact.", 0) == 0;
  CHECK(factor_sets == 3);

  const auto r = run_calbench("gap diagnose paper --campaign \"" + dir.string() + "\" --tests repose --effects none --json");
  INFO(r.err);
  REQUIRE(r.status == 0);
  const auto j = nlohmann::json::parse(r.out);
  REQUIRE(j["where"].size() == 1);
  CHECK(j["where"][0]["residuals"][0]["simulated"].get<double>() == Approx(mean));
  CHECK_THAT(j["campaign"].get<std::string>(), Contains("5 verification run"));
}

TEST_CASE("gap diagnose rejects a campaign that is not analysed, an unknown effect and a test that is not measured",
          "[cli]") {
  TemporaryFolder folder;
  const auto dir = fixture_campaign(folder.path / "campaign", false, false);
  const auto r = run_calbench("gap diagnose paper --campaign \"" + dir.string() + "\" --tests repose");
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Contains("not analysed") && Contains("campaign analyze"));
  const auto e = run_calbench("gap diagnose paper --effects wet --tests repose");
  CHECK(e.status == 2);
  CHECK_THAT(e.err, Contains("no effect called 'wet'"));
  const auto t = run_calbench("gap diagnose paper --effects none --tests bulk");
  CHECK(t.status == 2);
  CHECK_THAT(t.err, Contains("'bulk' is not in the measurement file"));
}
