#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "tests/support/run_command.hpp"

using calbench::test::run_calbench;
using calbench::test::TemporaryFolder;

TEST_CASE("calbench reproduce reproduces every number of Table 4, its fit statistics and eq. (10)", "[cli]") {
  TemporaryFolder dir;
  const auto r = run_calbench("reproduce --stages statistics --json --out " + dir.path.string());
  REQUIRE(r.status == 0);
  const auto j = nlohmann::json::parse(r.out);
  int table4 = 0, fit = 0, eq10 = 0;
  for (const auto& c : j["comparisons"]) {
    const std::string where = c["where"];
    INFO(where << ": " << c["item"] << " printed " << c["printed"] << ", computed " << c["computed"]);
    if (where == "Table 4" || where == "Table 4 fit" || where == "eq. (10)") CHECK(c["agrees"] == true);
    table4 += where == "Table 4";
    fit += where == "Table 4 fit";
    eq10 += where == "eq. (10)";
  }
  CHECK(table4 == 63);  // 14 rows of Table 4: ss, ms, F, p and df where printed or implied
  CHECK(fit == 5);
  CHECK(eq10 == 10);
  CHECK(std::filesystem::exists(dir.path / "summary.txt"));
  CHECK(std::filesystem::exists(dir.path / "paper_statistics.json"));
  // Only the statistics stage ran: the simulation stages are there as keys, and null.
  CHECK(j["stages"] == nlohmann::json::array({"statistics"}));
  for (const char* stage : {"lab", "campaign", "verification", "gap", "report"}) CHECK(j[stage].is_null());
  CHECK_FALSE(std::filesystem::exists(dir.path / "campaign"));
}

TEST_CASE("calbench reproduce reports the paper's Figure 9 minimum as a difference, not a match", "[cli]") {
  // The X1 curve of eq. (10) at X2 = X3 = 0 has its minimum at -b1 / (2 b11) = -0.888 in coded units;
  // the paper prints -0.899 (its minimum value, 24.94, agrees). Pinned so the finding cannot drift.
  TemporaryFolder dir;
  const auto r = run_calbench("reproduce --stages statistics --json --out " + dir.path.string());
  REQUIRE(r.status == 0);
  const auto j = nlohmann::json::parse(r.out);
  bool seen = false;
  for (const auto& c : j["comparisons"])
    if (c["item"] == "X1 level at the minimum") {
      seen = true;
      CHECK(c["agrees"] == false);
      CHECK(c["computed"].get<double>() == Approx(-0.8878).margin(0.0005));
    }
  CHECK(seen);
  CHECK(j["optimization"]["surface"]["is_surface"] == true);
  CHECK(j["paper_optimum_prediction_deg"].get<double>() == Approx(26.46).margin(0.005));
}

TEST_CASE("calbench reproduce with a data folder that lacks the paper's files fails and writes nothing", "[cli]") {
  TemporaryFolder dir;
  const auto r = run_calbench("reproduce --data /nonexistent --out " + (dir.path / "out").string());
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Catch::Contains("/nonexistent/paper.toml"));
  CHECK_FALSE(std::filesystem::exists(dir.path / "out"));
}
