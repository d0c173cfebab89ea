#include <catch2/catch.hpp>

#include "tests/support/run_command.hpp"

#include <sys/wait.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {
using Run = calbench::test::CommandResult;

Run run(const std::string& args) { return calbench::test::run_calbench(args); }

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  for (std::string cell; std::getline(ss, cell, ',');) out.push_back(cell);
  return out;
}

std::vector<std::vector<std::string>> data_rows(const std::string& csv) {
  std::vector<std::vector<std::string>> rows;
  bool header = true;
  for (const auto& line : lines(csv)) {
    if (line.empty() || line[0] == '#') continue;
    if (header) {
      header = false;
      continue;
    }
    rows.push_back(split(line));
  }
  return rows;
}

const std::string paper_factors = "--factors \"X1=0.16:0.48,X2=0.45:0.65,X3=0.10:0.20\"";
}  // namespace

TEST_CASE("rsm design ccd writes the paper's 20-run design with its coding in the header", "[cli]") {
  const Run r = run("rsm design ccd " + paper_factors + " --alpha rotatable --center 6");
  REQUIRE(r.status == 0);
  const auto all = lines(r.out);
  REQUIRE(all.size() >= 5);
  CHECK(all[0].rfind("# calbench rsm design ccd", 0) == 0);
  CHECK(all[0].find("alpha=1.68179") != std::string::npos);
  CHECK(all[1] == "# factor X1 low=0.16 high=0.48");
  CHECK(all[2] == "# factor X2 low=0.45 high=0.65");
  CHECK(all[3] == "# factor X3 low=0.1 high=0.2");
  CHECK(all[4] == "run_order,std_order,point_type,X1,X2,X3");
  const auto rows = data_rows(r.out);
  REQUIRE(rows.size() == 20);
  int factorial = 0, axial = 0, center = 0;
  for (const auto& row : rows) {
    REQUIRE(row.size() == 6);
    factorial += row[2] == "factorial";
    axial += row[2] == "axial";
    center += row[2] == "center";
  }
  CHECK(factorial == 8);
  CHECK(axial == 6);
  CHECK(center == 6);
  // Standard order without a seed; the axial X1 points are at 0.32 -+ 1.68179 * 0.16.
  CHECK(rows[0][0] == "1");
  CHECK(rows[8][2] == "axial");
  CHECK(std::stod(rows[8][3]) == Approx(0.32 - 0.16 * 1.6817928305).epsilon(1e-10));
  CHECK(std::stod(rows[9][3]) == Approx(0.32 + 0.16 * 1.6817928305).epsilon(1e-10));
  CHECK(rows[19][3] == "0.32");
}

TEST_CASE("rsm design randomises the run order by seed and writes the file atomically", "[cli]") {
  const auto dir = std::filesystem::temp_directory_path() / ("calbench_design_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto file = dir / "ccd.csv";
  const Run a = run("rsm design ccd " + paper_factors + " --seed 7 --out \"" + file.string() + "\"");
  REQUIRE(a.status == 0);
  CHECK(a.out.empty());
  std::ifstream in(file);
  std::ostringstream ss;
  ss << in.rdbuf();
  const std::string written = ss.str();
  const Run b = run("rsm design ccd " + paper_factors + " --seed 7");
  const Run c = run("rsm design ccd " + paper_factors + " --seed 8");
  CHECK(written == b.out);
  CHECK(b.out != c.out);
  const auto rows = data_rows(b.out);
  REQUIRE(rows.size() == 20);
  std::vector<int> run, std;
  for (const auto& row : rows) {
    run.push_back(std::stoi(row[0]));
    std.push_back(std::stoi(row[1]));
  }
  CHECK(std::is_sorted(run.begin(), run.end()));
  CHECK_FALSE(std::is_sorted(std.begin(), std.end()));
  std::sort(std.begin(), std.end());
  CHECK(std.front() == 1);
  CHECK(std.back() == 20);
  CHECK(std::adjacent_find(std.begin(), std.end()) == std.end());
  CHECK(lines(b.out)[0].find("run_order_seed=7") != std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST_CASE("rsm design covers every kind and --coded writes the coding as coding lines", "[cli]") {
  const Run bbd = run("rsm design bbd " + paper_factors + " --center 3");
  REQUIRE(bbd.status == 0);
  CHECK(data_rows(bbd.out).size() == 15);
  const Run pb = run("rsm design pb " + paper_factors + " --runs 12");
  REQUIRE(pb.status == 0);
  CHECK(data_rows(pb.out).size() == 12);
  const Run ff = run("rsm design factorial " + paper_factors + " --levels 3");
  REQUIRE(ff.status == 0);
  CHECK(data_rows(ff.out).size() == 27);
  const Run fr = run("rsm design fractional --factors \"A=0:1,B=0:1,C=0:1,D=0:1\" --generators D=ABC");
  REQUIRE(fr.status == 0);
  CHECK(data_rows(fr.out).size() == 8);
  CHECK(fr.out.find("resolution=IV") != std::string::npos);
  CHECK(fr.out.find("# defining relation I = ABCD") != std::string::npos);
  const Run lhs = run("rsm design lhs " + paper_factors + " --runs 10 --seed 1 --restarts 5");
  REQUIRE(lhs.status == 0);
  CHECK(data_rows(lhs.out).size() == 10);
  const Run sobol = run("rsm design sobol " + paper_factors + " --runs 4");
  REQUIRE(sobol.status == 0);
  const auto s = data_rows(sobol.out);
  REQUIRE(s.size() == 4);
  CHECK(std::stod(s[0][3]) == Approx(0.32));  // GSL's first Sobol point is the centre
  const Run coded = run("rsm design ccd " + paper_factors + " --coded");
  REQUIRE(coded.status == 0);
  CHECK(coded.out.find("# coding X1 low=0.16 high=0.48") != std::string::npos);
  CHECK(coded.out.find("# factor") == std::string::npos);
  CHECK(coded.out.find("values=coded") != std::string::npos);
  CHECK(std::stod(data_rows(coded.out)[8][3]) == Approx(-1.6817928305).epsilon(1e-10));
}

TEST_CASE("rsm design rejects bad input with status 2 and a message naming it", "[cli]") {
  const Run alpha = run("rsm design ccd " + paper_factors + " --alpha wide");
  CHECK(alpha.status == 2);
  CHECK(alpha.err.find("'wide'") != std::string::npos);
  const Run factors = run("rsm design ccd --factors \"X1=0.5:0.1\"");
  CHECK(factors.status == 2);
  CHECK(factors.err.find("X1") != std::string::npos);
  const Run gens = run("rsm design fractional " + paper_factors + " --generators \"C=AQ\"");
  CHECK(gens.status == 2);
  CHECK(gens.err.find("'Q'") != std::string::npos);
  const Run misplaced = run("rsm design bbd " + paper_factors + " --alpha face");
  CHECK(misplaced.status == 2);
  CHECK(misplaced.err.find("--alpha does not apply to a bbd design") != std::string::npos);
  const Run lhs = run("rsm design lhs " + paper_factors + " --runs 5");
  CHECK(lhs.status == 2);
  CHECK(lhs.err.find("--seed") != std::string::npos);
}
