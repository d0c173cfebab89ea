// `calbench peer export liggghts`: the repose test written as a LIGGGHTS 3.8 input. The numbers are
// parsed back from the text and compared with what the repose test itself computes from the same
// config (the time step, the pair table, the size classes, the count, the lift speed); LIGGGHTS
// itself is not needed.
#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench/config/strict_toml.hpp"
#include "bench/io/files.hpp"
#include "bench/lab/lab_test.hpp"
#include "bench/lab/repose.hpp"
#include "bench/peers/liggghts_repose.hpp"
#include "dem/integrate/time_step.hpp"
#include "dem/particle/stalk.hpp"
#include "tests/support/run_command.hpp"

namespace {

namespace fs = std::filesystem;
using calbench::test::run_calbench;
using calbench::test::TemporaryFolder;

std::string quote(const fs::path& p) {
  std::string s(1, '"');
  s.append(p.string()).push_back('"');
  return s;
}

// The input's commands, continuation lines ('&') joined, comments dropped, split into words.
std::vector<std::vector<std::string>> commands(const std::string& text) {
  std::vector<std::vector<std::string>> out;
  std::istringstream in(text);
  std::string line, joined;
  while (std::getline(in, line)) {
    if (const auto hash = line.find('#'); hash != std::string::npos && line.find('"') == std::string::npos)
      line.erase(hash);
    const auto last = line.find_last_not_of(" \t");
    if (last != std::string::npos && line[last] == '&') {
      joined += line.substr(0, last) + ' ';
      continue;
    }
    joined += line;
    std::istringstream words(joined);
    std::vector<std::string> w;
    for (std::string word; words >> word;) w.push_back(word);
    if (!w.empty()) out.push_back(w);
    joined.clear();
  }
  return out;
}

// The first command whose leading words are `head`, or an empty one.
std::vector<std::string> find(const std::vector<std::vector<std::string>>& cmds, const std::vector<std::string>& head) {
  for (const auto& c : cmds)
    if (c.size() >= head.size() && std::equal(head.begin(), head.end(), c.begin())) return c;
  return {};
}

// The repose setup as `calbench run repose --quick` reads it.
calbench::lab::repose::Setup quick_setup() {
  auto document = calbench::config::Document::parse(calbench::lab::default_config_text("repose"), "embedded");
  document.take_section("quick", true);
  return calbench::lab::repose::read_setup(document.root());
}

}  // namespace

TEST_CASE("calbench peer export liggghts writes the quick repose test with calbench's numbers", "[cli]") {
  TemporaryFolder folder;
  const fs::path dir = folder.path / "peer";
  const auto r = run_calbench("peer export liggghts repose --quick --seed 3 --json --out " + quote(dir));
  INFO(r.err);
  REQUIRE(r.status == 0);
  const auto j = nlohmann::json::parse(r.out);
  REQUIRE(fs::exists(dir / "in.repose"));
  REQUIRE(fs::exists(dir / "cylinder.stl"));
  CHECK(j["files"] == nlohmann::json::array({"in.repose", "cylinder.stl"}));
  const auto text = calbench::io::read_file(dir / "in.repose");
  const auto cmds = commands(text);
  const auto setup = quick_setup();

  // The time step: 0.2 x the Rayleigh time of the smallest sphere any stalk can have.
  const auto unit = calbench::dem::particle::build_stalk(setup.stalk_template, setup.stalk_template.level("coarse"));
  const double unit_smallest = *std::min_element(unit.shape.radii.begin(), unit.shape.radii.end());
  const double unit_largest = *std::max_element(unit.shape.radii.begin(), unit.shape.radii.end());
  const double dt = 0.2 * calbench::dem::integrate::rayleigh_time(0.5 * unit_smallest, 326.0, setup.stalk.shear_modulus(),
                                                                  setup.stalk.poisson_ratio);
  const auto timestep = find(cmds, {"timestep"});
  REQUIRE(timestep.size() == 2);
  CHECK(std::stod(timestep[1]) == Approx(dt).epsilon(1e-9));
  CHECK(j["time_step_s"].get<double>() == Approx(dt).epsilon(1e-12));

  // Materials (Table 1, the quick stalk's reduced modulus) and the pair table (1-1 stalk-stalk, 1-2 stalk-steel).
  const auto youngs = find(cmds, {"fix", "m1", "all", "property/global", "youngsModulus", "peratomtype"});
  REQUIRE(youngs.size() == 8);
  CHECK(std::stod(youngs[6]) == 2.0e6);
  CHECK(std::stod(youngs[7]) == Approx(setup.steel.youngs_modulus));
  auto pair = [&](const std::string& name) {
    for (const auto& cmd : cmds)
      if (cmd.size() == 11 && cmd[4] == name && cmd[5] == "peratomtypepair" && cmd[6] == "2")
        return std::vector<double>{std::stod(cmd[7]), std::stod(cmd[8]), std::stod(cmd[9]), std::stod(cmd[10])};
    return std::vector<double>{};
  };
  CHECK(pair("coefficientRestitution") == std::vector<double>{0.45, 0.56, 0.56, 0.56});
  CHECK(pair("coefficientFriction") == std::vector<double>{0.47, 0.62, 0.62, 0.62});
  CHECK(pair("coefficientRollingFriction") == std::vector<double>{0.16, 0.16, 0.16, 0.16});
  CHECK(!find(cmds, {"pair_style", "gran", "model", "hertz", "tangential", "history", "rolling_friction", "cdt"}).empty());
  CHECK(text.find("liggghts_cdt") != std::string::npos);
  CHECK(text.find("apparatus.chassis=none") != std::string::npos);

  // K = 5 templates whose spheres span 0.5-1 x the unit stalk's, combined with equal number weights.
  std::vector<double> largest;
  for (const auto& c : cmds) {
    if (c.size() < 4 || c[3] != "particletemplate/multisphere") continue;
    const auto at = std::find(c.begin(), c.end(), "spheres") - c.begin();
    const auto n = std::stoi(*(std::find(c.begin(), c.end(), "nspheres") + 1));
    REQUIRE(n == static_cast<int>(unit.shape.radii.size()));
    double biggest = 0.0;
    for (int k = 0; k < n; ++k) biggest = std::max(biggest, std::stod(c[static_cast<std::size_t>(at + 4 + 4 * k)]));
    largest.push_back(biggest);
  }
  REQUIRE(largest.size() == 5);
  std::sort(largest.begin(), largest.end());
  CHECK(largest.front() == Approx(0.5 * unit_largest).epsilon(1e-8));
  CHECK(largest.back() == Approx(unit_largest).epsilon(1e-8));
  CHECK(largest[2] == Approx(0.75 * unit_largest).epsilon(1e-8));
  const auto pdd = find(cmds, {"fix", "pdd", "all", "particledistribution/discrete/numberbased"});
  REQUIRE(pdd.size() == 6 + 10);
  CHECK(pdd[5] == "5");
  for (int k = 0; k < 5; ++k) CHECK(std::stod(pdd[static_cast<std::size_t>(7 + 2 * k)]) == Approx(0.2));
  CHECK(!find(cmds, {"fix", "ms", "all", "multisphere"}).empty());

  // The factory's count, the cylinder's lift speed and the final dump.
  CHECK(find(cmds, {"variable", "COUNT", "equal"}) == std::vector<std::string>{"variable", "COUNT", "equal", "300"});
  const auto lift = find(cmds, {"fix", "lift", "all", "move/mesh", "mesh", "cyl", "linear"});
  REQUIRE(lift.size() == 10);
  CHECK(std::stod(lift[9]) == 0.05);
  CHECK(std::stod(lift[7]) == 0.0);
  const auto dump = find(cmds, {"write_dump"});
  REQUIRE(dump.size() >= 10);
  CHECK(std::vector<std::string>(dump.begin(), dump.begin() + 10) ==
        std::vector<std::string>{"write_dump", "all", "custom", "final.dump", "id", "type", "x", "y", "z", "radius"});
  // Steps: 1.8 s settling in 0.1 s batches, then 3.2 s of lift.
  CHECK(j["batches"] == 18);
  CHECK(j["settle_steps"].get<long long>() * dt == Approx(1.8).margin(1e-3));
  CHECK(find(cmds, {"variable", "LIFT_STEPS", "index"}).at(3) == std::to_string(std::llround(3.2 / dt)));

  // The cylinder: a tube of 96 facets, two triangles each, 0.1 m across and 0.2 m high.
  const auto stl = calbench::io::read_file(dir / "cylinder.stl");
  std::size_t facets = 0;
  for (auto at = stl.find("facet normal"); at != std::string::npos; at = stl.find("facet normal", at + 1)) ++facets;
  CHECK(facets == 2 * 96);
  CHECK(stl.find("vertex") != std::string::npos);
}

TEST_CASE("calbench peer export liggghts takes --size-classes and refuses a bad --set naming the key", "[cli]") {
  TemporaryFolder folder;
  SECTION("three classes") {
    const auto r = run_calbench("peer export liggghts --quick --size-classes 3 --set particles.count=120 --json --out " +
                                quote(folder.path / "three"));
    INFO(r.err);
    REQUIRE(r.status == 0);
    const auto j = nlohmann::json::parse(r.out);
    CHECK(j["size_factors"] == nlohmann::json::array({0.5, 0.75, 1.0}));
    CHECK(j["count"] == 120);
    const auto text = calbench::io::read_file(folder.path / "three" / "in.repose");
    CHECK(text.find("variable        COUNT equal 120\n") != std::string::npos);
  }
  SECTION("an unknown key") {
    const auto r = run_calbench("peer export liggghts --quick --set particles.cuont=5 --out " + quote(folder.path / "bad"));
    CHECK(r.status == 2);
    CHECK(r.err.find("particles.cuont") != std::string::npos);
    CHECK(!fs::exists(folder.path / "bad" / "in.repose"));
  }
  SECTION("a value out of range") {
    const auto r = run_calbench("peer export liggghts --set apparatus.lift_speed=-1 --out " + quote(folder.path / "bad"));
    CHECK(r.status == 2);
    CHECK(r.err.find("apparatus.lift_speed") != std::string::npos);
  }
}

TEST_CASE("peer export: LIGGGHTS seeds are distinct primes above 10000", "[unit]") {
  CHECK(calbench::peers::liggghts::next_prime(10000) == 10007);
  CHECK(calbench::peers::liggghts::next_prime(15485863) == 15485863);
  calbench::peers::liggghts::ReposeExportOptions options;
  options.seed = 7;
  const auto e = calbench::peers::liggghts::export_repose(quick_setup(), options);
  auto seeds = e.seeds;
  std::sort(seeds.begin(), seeds.end());
  CHECK(std::adjacent_find(seeds.begin(), seeds.end()) == seeds.end());
  for (const auto s : seeds) CHECK(calbench::peers::liggghts::next_prime(s) == s);
}
