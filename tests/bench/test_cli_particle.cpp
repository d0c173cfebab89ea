// `calbench particle build`: the JSON keys, and the VTK it writes read back against them.
#include <catch2/catch.hpp>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include "tests/support/run_command.hpp"

using calbench::test::run_calbench;
using calbench::test::TemporaryFolder;

namespace {

// A minimal reader of the legacy VTK POLYDATA subset the writer promises: header, POINTS,
// VERTICES and SCALARS blocks; fails the test on anything else.
struct VtkSpheres {
  std::vector<std::array<double, 3>> points;
  std::size_t vertices = 0;
  std::map<std::string, std::vector<double>> scalars;
};

VtkSpheres read_vtk(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  REQUIRE(line == "# vtk DataFile Version 3.0");
  std::getline(in, line);  // title
  std::getline(in, line);
  REQUIRE(line == "ASCII");
  std::getline(in, line);
  REQUIRE(line == "DATASET POLYDATA");
  VtkSpheres v;
  std::string word;
  std::size_t n = 0;
  while (in >> word) {
    if (word == "POINTS") {
      std::string type;
      in >> n >> type;
      REQUIRE(type == "double");
      v.points.resize(n);
      for (auto& p : v.points) in >> p[0] >> p[1] >> p[2];
    } else if (word == "VERTICES") {
      std::size_t cells = 0, size = 0;
      in >> cells >> size;
      REQUIRE(size == 2 * cells);
      for (std::size_t i = 0; i < cells; ++i) {
        std::size_t one = 0, index = 0;
        in >> one >> index;
        REQUIRE(one == 1);
        REQUIRE(index == i);
      }
      v.vertices = cells;
    } else if (word == "POINT_DATA") {
      std::size_t m = 0;
      in >> m;
      REQUIRE(m == n);
    } else if (word == "SCALARS") {
      std::string name, type, lookup, table;
      int components = 0;
      in >> name >> type >> components >> lookup >> table;
      REQUIRE(type == "double");
      REQUIRE(components == 1);
      REQUIRE(lookup == "LOOKUP_TABLE");
      auto& values = v.scalars[name];
      values.resize(n);
      for (auto& x : values) in >> x;
    } else {
      FAIL("unexpected VTK keyword '" << word << "'");
    }
    REQUIRE_FALSE(in.fail());
  }
  return v;
}

}  // namespace

TEST_CASE("particle build writes a readable VTK whose spheres match the printed counts and JSON keys", "[cli]") {
  TemporaryFolder dir;
  const auto out = dir.path / "stalk.vtk";
  const auto r = run_calbench("particle build --level paper --out " + out.string() + " --json");
  INFO(r.err);
  REQUIRE(r.status == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j.at("level") == "paper");
  CHECK(j.at("scale") == 1.0);
  const auto& s = j.at("spheres");
  CHECK(s.at("epidermis").get<int>() + s.at("inner").get<int>() == s.at("total").get<int>());
  CHECK(s.at("inner") == 108);
  CHECK(j.at("mass_kg").get<double>() == Approx(326.0 * j.at("volume_m3").get<double>()).epsilon(1e-12));
  REQUIRE(j.at("principal_inertia_kg_m2").size() == 3);
  CHECK(j.at("epidermis_gap_m").get<double>() < 0.0);
  CHECK_THAT(j.at("provenance").get<std::string>(), Catch::Contains("612"));

  const auto v = read_vtk(out);
  CHECK(v.points.size() == s.at("total").get<std::size_t>());
  CHECK(v.vertices == v.points.size());
  REQUIRE(v.scalars.count("radius"));
  REQUIRE(v.scalars.count("tissue"));
  std::size_t epidermis = 0;
  for (std::size_t i = 0; i < v.points.size(); ++i) {
    const bool shell = v.scalars.at("tissue")[i] == 0.0;
    epidermis += shell;
    CHECK(v.scalars.at("radius")[i] == Approx(shell ? 1e-3 : 2e-3));
  }
  CHECK(epidermis == s.at("epidermis").get<std::size_t>());
}

TEST_CASE("particle build --scale scales the printed volume by the cube of the factor", "[cli]") {
  TemporaryFolder dir;
  const auto full = run_calbench("particle build --level coarse --out " + (dir.path / "a.vtk").string() + " --json");
  const auto small =
      run_calbench("particle build --level coarse --scale 0.8 --out " + (dir.path / "b.vtk").string() + " --json");
  REQUIRE(full.status == 0);
  REQUIRE(small.status == 0);
  const auto a = nlohmann::json::parse(full.out), b = nlohmann::json::parse(small.out);
  CHECK(b.at("scale") == 0.8);
  CHECK(b.at("spheres").at("total") == a.at("spheres").at("total"));
  CHECK(b.at("volume_m3").get<double>() / a.at("volume_m3").get<double>() == Approx(0.512).epsilon(1e-3));
  CHECK(std::abs(a.at("shape_error").at("volume_relative").get<double>()) < 1e-3);
}

TEST_CASE("particle build draws a size from the template's law with --seed, the same for the same seed",
          "[cli]") {
  TemporaryFolder dir;
  const std::string args = "particle build --level coarse --seed 42 --json --out " + (dir.path / "c.vtk").string();
  const auto first = run_calbench(args), second = run_calbench(args);
  REQUIRE(first.status == 0);
  const auto a = nlohmann::json::parse(first.out), b = nlohmann::json::parse(second.out);
  CHECK(a.at("diameter_factor") == b.at("diameter_factor"));
  CHECK(a.at("diameter_factor").get<double>() >= 0.5);
  CHECK(a.at("diameter_factor").get<double>() <= 1.0);
  CHECK(a.at("diameter_factor") == a.at("length_factor"));
}

TEST_CASE("particle build refuses an unknown level and a bad template with status 2 and a named cause",
          "[cli]") {
  TemporaryFolder dir;
  const auto r = run_calbench("particle build --level fine --out " + (dir.path / "d.vtk").string());
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Catch::Contains("no level 'fine'") && Catch::Contains("paper, medium, coarse"));
  const auto bad = dir.path / "bad.toml";
  std::ofstream(bad) << "name = \"x\"\nlength_mm = 20\ndiameter_mm = 10\ndensity = 300\nlenght_mm = 3\n"
                        "[[level]]\nname = \"coarse\"\nkind = \"layered_rings\"\nlayers = 4\n";
  const auto t = run_calbench("particle build --level coarse --template " + bad.string() + " --out " +
                              (dir.path / "e.vtk").string());
  CHECK(t.status == 2);
  CHECK_THAT(t.err, Catch::Contains("bad.toml:5") && Catch::Contains("did you mean 'length_mm'"));
  CHECK_FALSE(std::filesystem::exists(dir.path / "e.vtk"));
  const auto s = run_calbench("particle build --scale -1 --out " + (dir.path / "f.vtk").string());
  CHECK(s.status == 2);
  CHECK_THAT(s.err, Catch::Contains("--scale") && Catch::Contains("-1"));
}
