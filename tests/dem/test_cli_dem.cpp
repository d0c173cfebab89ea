// `calbench dem run` and `calbench dem bench` as a user meets them: bad scenario files are
// refused with the file line, the key and what was expected.
#include <sys/wait.h>

#include <catch2/catch.hpp>

#include "tests/support/run_command.hpp"
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <vector>
#include <string>

namespace {

struct Result {
  int status;
  std::string output;  ///< stdout and stderr together
};

Result run(const std::string& arguments) {
  const auto r = calbench::test::run_calbench(arguments, {{}, true});
  return {r.status, r.out};
}

std::string example() {
  std::ifstream in(std::string(CALBENCH_SOURCE_DIR) + "/bench/scenario/examples/settle_in_cylinder.toml");
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::string write_case(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::temp_directory_path() / "calbench_dem_cli";
  std::filesystem::create_directories(dir);
  const auto path = dir / name;
  std::ofstream(path) << text;
  return path.string();
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  REQUIRE(at != std::string::npos);
  return text.replace(at, from.size(), to);
}

}  // namespace

TEST_CASE("dem run refuses an unknown key with its line and a did-you-mean", "[cli]") {
  const auto path = write_case("typo.toml", replaced(example(), "sliding_friction = 0.47", "sliding_fricton = 0.47"));
  const auto r = run("dem run " + path + " --quiet");
  CHECK(r.status == 2);
  CHECK_THAT(r.output, Catch::Contains("typo.toml:29"));  // the [[pair]] that lacks the key
  CHECK_THAT(r.output, Catch::Contains("sliding_fricton"));
}

TEST_CASE("dem run refuses a negative radius naming the key and the range", "[cli]") {
  const auto path = write_case("radius.toml", replaced(example(), "radius = 0.0025", "radius = -0.0025"));
  const auto r = run("dem run " + path + " --quiet");
  CHECK(r.status == 2);
  CHECK_THAT(r.output, Catch::Contains("radius.toml:"));
  CHECK_THAT(r.output, Catch::Contains("insert[0].radius"));
}

TEST_CASE("dem run refuses a pair table with a missing pair, naming the pair", "[cli]") {
  auto text = example();
  const auto from = text.find("[[pair]]\nmaterials = [\"stalk\", \"steel\"]");
  const auto to = text.find("[[pair]]", from + 1);
  text.erase(from, to - from);
  const auto r = run("dem run " + write_case("pairs.toml", text) + " --quiet");
  CHECK(r.status == 2);
  CHECK_THAT(r.output, Catch::Contains("'stalk'-'steel'"));
}

TEST_CASE("dem run refuses a time step above the stability limit and says why", "[cli]") {
  const auto path = write_case("step.toml", replaced(example(), "time_step_fraction = 0.2", "time_step_fraction = 1.5"));
  const auto r = run("dem run " + path + " --quiet");
  CHECK(r.status == 2);
  CHECK_THAT(r.output, Catch::Contains("step.toml:5"));
  CHECK_THAT(r.output, Catch::Contains("150% of the Rayleigh time"));
}

TEST_CASE("dem run writes probes, VTK frames and a manifest", "[cli]") {
  auto text = replaced(example(), "duration = 0.3 ", "duration = 0.02 ");
  text = replaced(text, "count = 500", "count = 50");
  const auto path = write_case("short.toml", text);
  const auto out = std::filesystem::temp_directory_path() / "calbench_dem_cli" / "short-out";
  std::filesystem::remove_all(out);
  const auto r = run("dem run " + path + " --quiet --out " + out.string());
  REQUIRE(r.status == 0);
  CHECK(std::filesystem::exists(out / "manifest.json"));
  CHECK(std::filesystem::exists(out / "vtk" / "spheres_00000.vtk"));
  std::ifstream probes(out / "probes.csv");
  std::string header;
  std::getline(probes, header);
  CHECK_THAT(header, Catch::StartsWith("time,spheres,kinetic_energy,coordination_number"));
  std::ifstream vtk(out / "vtk" / "spheres_00000.vtk");
  std::string first;
  std::getline(vtk, first);
  CHECK(first == "# vtk DataFile Version 3.0");
}

TEST_CASE("dem bench prints the JSON keys of the benchmark", "[cli]") {
  const auto r = run("dem bench --n 200 --threads 1 --steps 50 --settle-time 0.02 --json");
  REQUIRE(r.status == 0);
  CHECK(std::regex_search(r.output, std::regex("\"settle\": \\{[^}]*\"particle_steps_per_s\": [0-9.e+]+")));
  CHECK(std::regex_search(r.output, std::regex("\"bed\": \\{[^}]*\"particle_steps_per_s\": [0-9.e+]+")));
  CHECK_THAT(r.output, Catch::Contains("\"peak_rss_bytes\""));
}

TEST_CASE("OpenMP threads wait passively unless the user chose how they wait", "[cli]") {
  // Spinning waits cost a 2-thread pile ten times its CPU on a shared machine (docs/performance.md).
  unsetenv("OMP_WAIT_POLICY");
  unsetenv("GOMP_SPINCOUNT");
  const auto passive = run("dem bench --n 20 --steps 5 --settle-time 0.001 --json");
  REQUIRE(passive.status == 0);
  CHECK_THAT(passive.output, Catch::Contains("\"omp_wait_policy\": \"PASSIVE\""));
  setenv("OMP_WAIT_POLICY", "ACTIVE", 1);
  const auto active = run("dem bench --n 20 --steps 5 --settle-time 0.001 --json");
  unsetenv("OMP_WAIT_POLICY");
  REQUIRE(active.status == 0);
  CHECK_THAT(active.output, Catch::Contains("\"omp_wait_policy\": \"ACTIVE\""));
}

TEST_CASE("dem bench runs a bed of rigid stalks of a template level and names a wrong level", "[cli]") {
  const auto r = run("dem bench --clumps coarse --n 20 --steps 20 --settle-time 0.005 --json");
  REQUIRE(r.status == 0);
  CHECK_THAT(r.output, Catch::Contains("\"clumps\": \"coarse\"") && Catch::Contains("\"spheres\": 80"));
  CHECK(std::regex_search(r.output, std::regex("\"bed\": \\{[^}]*\"sphere_steps_per_s\": [0-9.e+]+")));
  const auto bad = run("dem bench --clumps fine --n 20 --steps 5");
  CHECK(bad.status != 0);
  CHECK_THAT(bad.output, Catch::Contains("--clumps fine") && Catch::Contains("coarse"));
}

TEST_CASE("dem run reads an STL floor (ASCII and binary) and the spheres come to rest on it", "[cli]") {
  // A 0.2 m square of two triangles at z = 0, in mm as CAD files are, scaled by 1e-3.
  const std::string ascii =
      "solid floor\n"
      "facet normal 0 0 1\n outer loop\n  vertex -100 -100 0\n  vertex 100 -100 0\n  vertex 100 100 0\n endloop\nendfacet\n"
      "facet normal 0 0 1\n outer loop\n  vertex -100 -100 0\n  vertex 100 100 0\n  vertex -100 100 0\n endloop\nendfacet\n"
      "endsolid floor\n";
  std::string binary(80, ' ');
  const std::uint32_t count = 2;
  binary.append(reinterpret_cast<const char*>(&count), 4);
  const float triangles[2][12] = {{0, 0, 1, -100, -100, 0, 100, -100, 0, 100, 100, 0},
                                  {0, 0, 1, -100, -100, 0, 100, 100, 0, -100, 100, 0}};
  for (const auto& t : triangles) {
    binary.append(reinterpret_cast<const char*>(t), sizeof t);
    binary.append(2, '\0');
  }
  for (const auto& [name, contents] : {std::pair{std::string("floor_ascii.stl"), ascii},
                                       std::pair{std::string("floor_binary.stl"), binary}}) {
    const auto stl = write_case(name, contents);
    auto text = example();
    text = replaced(text, "type = \"plane\"", "type = \"mesh\"\nfile = \"" + stl + "\"\nscale = 1e-3");
    text = replaced(text, "point = [0.0, 0.0, 0.0]\nnormal = [0.0, 0.0, 1.0]\n", "");
    text = replaced(text, "duration = 0.3 ", "duration = 1.0 ");  // falls 0.16 s, bounces (e = 0.56) ~0.4 s
    text = replaced(text, "count = 500", "count = 5");
    const auto out = std::filesystem::temp_directory_path() / "calbench_dem_cli" / (name + "-out");
    const auto r = run("dem run " + write_case(name + ".toml", text) + " --quiet --out " + out.string());
    INFO(r.output);
    REQUIRE(r.status == 0);
    std::ifstream probes(out / "probes.csv");
    std::string line, last;
    while (std::getline(probes, line)) last = line;
    // columns: time, spheres, kinetic_energy, ..., wall0_fz is the 9th
    std::vector<double> values;
    std::stringstream row(last);
    for (std::string cell; std::getline(row, cell, ',');) values.push_back(std::stod(cell));
    REQUIRE(values.size() > 8);
    CHECK(values[1] == 5);
    CHECK(values[2] < 1e-6);      // at rest
    CHECK(values[8] < 0.0);       // the mesh floor is pushed down: it carries the spheres
  }
}
