// The campaign file, its design rows and the database, without running any lab test.
#include <catch2/catch.hpp>

#include <sqlite3.h>

#include <cmath>
#include <string>

#include "bench/campaign/campaign.hpp"
#include "bench/campaign/database.hpp"
#include "bench/campaign/runner.hpp"
#include "bench/config/strict_toml.hpp"
#include "bench/io/files.hpp"
#include "data/embedded.hpp"
#include "tests/support/run_command.hpp"
#include "tests/support/small_campaign.hpp"

namespace cp = calbench::campaign;

namespace {

// The tests' small campaign as a plain file: no fidelity sets, the default (quadratic) model, no target.
const std::string small_campaign = [] {
  calbench::test::SmallCampaign c;
  c.response = "mean";
  c.response_name = false;
  c.lowest_fidelity = false;
  c.linear = false;
  return calbench::test::small_campaign_toml(c);
}();

}  // namespace

TEST_CASE("The embedded default campaign is the paper's rotatable CCD of Table 3 over Table 2's levels", "[unit]") {
  const std::string text(calbench::data::require_embedded_file(cp::default_campaign_path));
  const auto c = cp::parse_campaign(text, "embedded", ".");
  CHECK(c.test == "repose");
  REQUIRE(c.factors.size() == 3);
  REQUIRE(c.target);
  CHECK(*c.target == 26.45);  // section 3.2
  CHECK(c.verification_runs == 5);
  const auto d = cp::make_design(c);
  REQUIRE(d.runs() == 20);  // 8 factorial + 6 axial + 6 centre (section 2.5.2)
  int factorial = 0, axial = 0, center = 0;
  for (auto t : d.point_types) {
    factorial += t == calbench::calibration::PointType::factorial;
    axial += t == calbench::calibration::PointType::axial;
    center += t == calbench::calibration::PointType::center;
  }
  CHECK(factorial == 8);
  CHECK(axial == 6);
  CHECK(center == 6);
  CHECK(d.alpha == Approx(1.68179).epsilon(1e-5));

  // Every actual level the design uses is one of Table 2's printed levels (to the paper's 2
  // decimals; X2 at +alpha is 0.718, printed 0.71: data/cotton_stalk/paper.toml notes it).
  auto paper = calbench::config::Document::parse(
      std::string(calbench::data::require_embedded_file("cotton_stalk/paper.toml")), "paper.toml");
  const auto levels = paper.root().table("table2").tables("factor");
  const Eigen::MatrixXd actual = d.actual();
  for (int f = 0; f < 3; ++f) {
    const auto printed = levels[static_cast<std::size_t>(f)].numbers("levels");
    for (Eigen::Index r = 0; r < actual.rows(); ++r) {
      double nearest = 1e9;
      for (double p : printed) nearest = std::min(nearest, std::abs(p - actual(r, f)));
      INFO("factor " << f << " run " << r << " value " << actual(r, f));
      CHECK(nearest < 0.0085);
    }
  }
}

TEST_CASE("A campaign file with an unknown key, a bad symbol, an empty range or wrong bounds is rejected by name", "[unit]") {
  const std::string base = small_campaign;
  CHECK_THROWS_WITH(cp::parse_campaign(base + "[verification]\nrun = 5\n", "c.toml", "."),
                    Catch::Contains("c.toml") && Catch::Contains("verification.run") && Catch::Contains("did you mean"));
  std::string bad_symbol = base;
  bad_symbol.replace(bad_symbol.find("symbol = \"A\""), 12, "symbol = \"A-1\"");
  CHECK_THROWS_WITH(cp::parse_campaign(bad_symbol, "c.toml", "."), Catch::Contains("A-1") && Catch::Contains("symbol"));
  std::string empty_range = base;
  empty_range.replace(empty_range.find("high = 350"), 10, "high = 290");
  CHECK_THROWS_WITH(cp::parse_campaign(empty_range, "c.toml", "."), Catch::Contains("low < high"));
  CHECK_THROWS_WITH(cp::parse_campaign(base + "[target]\nvalue = 1\nbounds = [0, 1]\n", "c.toml", "."),
                    Catch::Contains("target.bounds") && Catch::Contains("expected 4 numbers"));
  std::string bbd = base;
  bbd.replace(bbd.find("kind = \"factorial\""), 18, "kind = \"bbd\"");
  bbd.erase(bbd.find("levels = 2\n"), 11);
  CHECK_THROWS_AS(cp::parse_campaign(bbd, "c.toml", "."), std::invalid_argument);  // BBD needs 3 or more factors
}

TEST_CASE("A new campaign folder holds every design run once, pending, with its coded and actual values and seed", "[unit]") {
  calbench::test::TemporaryFolder tmp;
  const auto file = tmp.path / "small.toml";
  calbench::io::write_file_atomically(file, small_campaign);
  auto folder = cp::create_campaign_folder(file.string(), tmp.path / "camp");
  const auto runs = folder.db.runs();
  REQUIRE(runs.size() == 5);  // 2^2 + 1 centre
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const auto& r = runs[i];
    CHECK(r.status == "pending");
    CHECK(r.attempts == 0);
    CHECK(r.seed == 1 + i);
    CHECK(r.actual[0] == Approx(325 + 25 * r.coded[0]));
    CHECK(r.actual[1] == Approx(7500 + 500 * r.coded[1]));
  }
  CHECK(runs.back().point_type == "center");

  // The same file again resumes the folder; a different one is refused.
  auto again = cp::create_campaign_folder(file.string(), tmp.path / "camp");
  CHECK(again.db.runs().size() == 5);
  calbench::io::write_file_atomically(tmp.path / "other.toml", std::string(small_campaign) + "[verification]\nruns = 2\n");
  CHECK_THROWS_WITH(cp::create_campaign_folder((tmp.path / "other.toml").string(), tmp.path / "camp"),
                    Catch::Contains("different campaign"));

  // A row a killed runner left 'running' goes back to pending; a finished one keeps its values.
  folder.db.mark_running(runs[0].run_id, "t0", "runs/run_0001", "v");
  folder.db.mark_running(runs[1].run_id, "t1", "runs/run_0002", "v");
  folder.db.mark_finished(runs[1].run_id, "done", 12.5, "{\"mean\": 12.5}", "t2", 1.5, "");
  CHECK(folder.db.reset_running() == 1);
  const auto after = folder.db.runs();
  CHECK(after[0].status == "pending");
  CHECK(after[0].attempts == 1);
  CHECK(after[1].status == "done");
  CHECK(after[1].response == Approx(12.5));
  CHECK(after[1].finished == "t2");
  CHECK(folder.db.counts().done == 1);
  CHECK(folder.db.counts().pending == 4);

  // A user can query the table by the factor symbols.
  sqlite3* db = nullptr;
  REQUIRE(sqlite3_open_v2((tmp.path / "camp" / "campaign.sqlite").c_str(), &db, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK);
  sqlite3_stmt* st = nullptr;
  REQUIRE(sqlite3_prepare_v2(db, "SELECT A, B_coded, response FROM runs WHERE status = 'done'", -1, &st, nullptr) ==
          SQLITE_OK);
  REQUIRE(sqlite3_step(st) == SQLITE_ROW);
  CHECK(sqlite3_column_double(st, 0) == Approx(runs[1].actual[0]));
  CHECK(sqlite3_column_double(st, 2) == Approx(12.5));
  sqlite3_finalize(st);
  sqlite3_close(db);
}

TEST_CASE("The response is read from a dotted key of the result JSON and must be a number", "[unit]") {
  const std::string j = R"({"mean": 26.4, "details": {"geometric": {"mean": 25.0}, "name": "x"}})";
  CHECK(cp::response_value(j, "mean") == Approx(26.4));
  CHECK(cp::response_value(j, "details.geometric.mean") == Approx(25.0));
  CHECK_FALSE(cp::response_value(j, "details.name"));
  CHECK_FALSE(cp::response_value(j, "details.missing"));
  CHECK_FALSE(cp::response_value("not json", "mean"));
}

TEST_CASE("A second runner cannot take a campaign folder that one holds", "[unit]") {
  calbench::test::TemporaryFolder tmp;
  cp::CampaignLock first(tmp.path);
  CHECK_THROWS_WITH(cp::CampaignLock(tmp.path), Catch::Contains("another"));
}
