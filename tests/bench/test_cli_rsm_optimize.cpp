#include <catch2/catch.hpp>

#include "tests/support/run_command.hpp"

#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

namespace {
using Run = calbench::test::CommandResult;

Run run(const std::string& args) { return calbench::test::run_calbench(args, {CALBENCH_SOURCE_DIR, false}); }

const std::string table3 =
    "rsm optimize data/cotton_stalk/table3_ccd.csv --response Y --coded "
    "--ranges \"X1=0.16:0.48,X2=0.45:0.65,X3=0.10:0.20\" --alpha-snap 1.68179";

// Eq. (10) as printed (paper.toml [eq10]), in actual units.
double eq10(double x1, double x2, double x3) {
  return 57.52 - 71.21 * x1 - 70.51 * x2 - 97.98 * x3 + 63.98 * x1 * x2 + 189.84 * x1 * x3 - 19.75 * x2 * x3 +
         21.18 * x1 * x1 + 53.51 * x2 * x2 + 311.63 * x3 * x3;
}
}  // namespace

TEST_CASE("rsm optimize on Table 3 reports distinct settings at 26.45 deg on a 2-D surface", "[cli]") {
  const Run r = run(table3 + " --target 26.45 --json");
  INFO(r.err);
  REQUIRE(r.status == 0);
  const auto j = nlohmann::json::parse(r.out);
  const auto& sols = j.at("solutions");
  REQUIRE(sols.size() >= 5);
  const char* names[] = {"X1", "X2", "X3"};
  const double lo[] = {0.16, 0.45, 0.10}, hi[] = {0.48, 0.65, 0.20};
  for (const auto& s : sols) {
    CHECK(s.at("predicted").get<double>() == Approx(26.45).margin(0.01));
    CHECK(s.at("desirability").get<double>() > 0.99);
    for (int i = 0; i < 3; ++i) {
      const double x = s.at("factors").at(names[i]).get<double>();
      CHECK(x >= lo[i]);
      CHECK(x <= hi[i]);
      CHECK(s.at("coded").at(names[i]).get<double>() == Approx(2 * (x - lo[i]) / (hi[i] - lo[i]) - 1).margin(1e-9));
    }
    // The model refitted from Table 3 is the paper's eq. (10) (to its printed 4 digits).
    const auto& f = s.at("factors");
    CHECK(eq10(f.at("X1").get<double>(), f.at("X2").get<double>(), f.at("X3").get<double>()) ==
          Approx(26.45).margin(0.02));
  }
  // Distinct: no two solutions share their settings.
  for (std::size_t a = 0; a < sols.size(); ++a)
    for (std::size_t b = a + 1; b < sols.size(); ++b)
      CHECK(sols[a].at("factors") != sols[b].at("factors"));
  const auto& surface = j.at("surface");
  CHECK(surface.at("is_surface").get<bool>());
  CHECK(surface.at("dimension").get<int>() == 2);
  const auto& ranges = surface.at("factor_ranges");
  // The 26.45 deg surface crosses the whole X1 and X2 ranges; X3 stays above about 0.107.
  CHECK(ranges.at("X1").at("low").get<double>() == Approx(0.16).margin(0.005));
  CHECK(ranges.at("X1").at("high").get<double>() == Approx(0.48).margin(0.005));
  CHECK(ranges.at("X2").at("low").get<double>() == Approx(0.45).margin(0.005));
  CHECK(ranges.at("X2").at("high").get<double>() == Approx(0.65).margin(0.005));
  CHECK(ranges.at("X3").at("low").get<double>() > 0.10);
  CHECK(ranges.at("X3").at("low").get<double>() < 0.115);
  CHECK(ranges.at("X3").at("high").get<double>() == Approx(0.20).margin(0.005));
  CHECK(j.at("goal").at("lower").get<double>() == Approx(23.43));
  CHECK(j.at("goal").at("upper").get<double>() == Approx(33.76));
  CHECK_FALSE(j.at("extrapolation").get<bool>());
}

TEST_CASE("rsm optimize is reproducible by seed and narrows to given bounds", "[cli]") {
  const Run a = run(table3 + " --target 26.45 --json --seed 5 --starts 16");
  const Run b = run(table3 + " --target 26.45 --json --seed 5 --starts 16");
  REQUIRE(a.status == 0);
  CHECK(a.out == b.out);
  const Run narrow = run(table3 + " --target 26.45 --json --bounds \"X1=0.40:0.48,X3=0.15:0.17\"");
  REQUIRE(narrow.status == 0);
  const auto j = nlohmann::json::parse(narrow.out);
  for (const auto& s : j.at("solutions")) {
    CHECK(s.at("factors").at("X1").get<double>() >= 0.40);
    CHECK(s.at("factors").at("X3").get<double>() <= 0.17);
    CHECK(s.at("predicted").get<double>() == Approx(26.45).margin(0.01));
  }
  CHECK(j.at("bounds").at("X1").at("low").get<double>() == 0.40);
  const Run text = run(table3 + " --target 26.45");
  REQUIRE(text.status == 0);
  CHECK(text.out.find("2-D set") != std::string::npos);
}

TEST_CASE("rsm optimize rejects a missing goal and unknown bounds with status 2", "[cli]") {
  const Run none = run(table3);
  CHECK(none.status == 2);
  CHECK(none.err.find("--target") != std::string::npos);
  const Run bounds = run(table3 + " --target 26.45 --bounds \"X9=0:1\"");
  CHECK(bounds.status == 2);
  CHECK(bounds.err.find("'X9'") != std::string::npos);
  const Run far = run(table3 + " --target 80");
  CHECK(far.status == 0);  // reachable nowhere: reported with D < 1, not an error
  const auto j = nlohmann::json::parse(run(table3 + " --target 80 --json").out);
  CHECK(j.at("solutions").at(0).at("desirability").get<double>() < 0.5);
  CHECK_FALSE(j.at("surface").at("is_surface").get<bool>());
}

namespace {
// Writes an `rsm design ccd` file (actual or --coded values) with eq. (10) appended as column Y.
std::filesystem::path design_with_eq10(const std::filesystem::path& dir, bool coded) {
  const auto design = dir / (coded ? "coded.csv" : "actual.csv");
  const Run d = run("rsm design ccd --factors \"X1=0.16:0.48,X2=0.45:0.65,X3=0.10:0.20\" --seed 3" +
                         std::string(coded ? " --coded" : "") + " --out \"" + design.string() + "\"");
  REQUIRE(d.status == 0);
  const double low[] = {0.16, 0.45, 0.10}, high[] = {0.48, 0.65, 0.20};
  std::ifstream in(design);
  std::ostringstream filled;
  filled.precision(17);
  int rows = 0;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') {
      filled << line << '\n';
    } else if (line.rfind("run_order", 0) == 0) {
      filled << line << ",Y\n";
    } else {
      std::stringstream ss(line);
      std::string cell;
      std::vector<std::string> cells;
      while (std::getline(ss, cell, ',')) cells.push_back(cell);
      REQUIRE(cells.size() == 6);
      double x[3];
      for (int i = 0; i < 3; ++i) {
        x[i] = std::stod(cells[static_cast<std::size_t>(3 + i)]);
        if (coded) x[i] = low[i] + (x[i] + 1) / 2 * (high[i] - low[i]);
      }
      filled << line << ',' << eq10(x[0], x[1], x[2]) << '\n';
      ++rows;
    }
  }
  CHECK(rows == 20);
  const auto data = dir / (coded ? "coded_y.csv" : "actual_y.csv");
  std::ofstream(data) << filled.str();
  return data;
}
}  // namespace

TEST_CASE("a design file of rsm design, with eq. (10) as its response, optimises from its own coding", "[cli]") {
  // Round trip through both commands: the design's `# factor` (actual values) or `# coding`
  // (--coded values) lines are the only coding given.
  const auto dir = std::filesystem::temp_directory_path() / ("calbench_optimize_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  for (bool coded : {false, true}) {
    INFO((coded ? "coded" : "actual") << " design file");
    const auto data = design_with_eq10(dir, coded);
    const Run r = run("rsm optimize \"" + data.string() + "\" --response Y --target 26.45 --json --solutions 20");
    INFO(r.err);
    REQUIRE(r.status == 0);
    const auto j = nlohmann::json::parse(r.out);
    CHECK(j.at("solutions").size() == 20);
    for (const auto& s : j.at("solutions")) {
      const auto& f = s.at("factors");
      // An exact quadratic is fitted exactly, so the model's 26.45 is eq. (10)'s 26.45.
      CHECK(eq10(f.at("X1").get<double>(), f.at("X2").get<double>(), f.at("X3").get<double>()) ==
            Approx(26.45).margin(1e-4));
    }
    CHECK(j.at("surface").at("dimension").get<int>() == 2);
    CHECK(j.at("bounds").at("X3").at("high").get<double>() == 0.2);
  }
  std::filesystem::remove_all(dir);
}
