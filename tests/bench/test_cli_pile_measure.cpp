// `calbench pile measure`: a pile from a file measured by the repose test's own instrument
// (bench/lab/pile_file.hpp, repose::measure_pile). A repose run's spheres.csv, the same spheres as
// a LIGGGHTS dump and stalks from an EDEM particle export must give the numbers the repose test
// gives for the same spheres, to the last digit; bad files are errors naming file and line.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench/io/files.hpp"
#include "bench/lab/pile_file.hpp"
#include "bench/lab/repose.hpp"
#include "bench/particle/stalk_template.hpp"
#include "dem/particle/stalk.hpp"
#include "dem/vector.hpp"
#include "tests/support/run_command.hpp"

namespace {

namespace fs = std::filesystem;
using calbench::test::run_calbench;
using calbench::test::TemporaryFolder;
using nlohmann::json;

// Built by appending: GCC 12 warns falsely (-Wrestrict) on a string literal + std::string.
std::string quote(const fs::path& p) {
  std::string s(1, '"');
  s.append(p.string()).push_back('"');
  return s;
}

void write_text(const fs::path& file, const std::string& text) {
  std::ofstream out(file);
  out << text;
}

// One quick repose pile (about 12 s), made once and shared by the sections that measure it again.
struct QuickRun {
  TemporaryFolder folder;
  json result;
  QuickRun() {
    const auto r = run_calbench("run repose --quick --seed 1 --threads 1 --json --out " + quote(folder.path / "run"));
    INFO(r.err);
    REQUIRE(r.status == 0);
    result = json::parse(r.out);
  }
  fs::path dir() const { return folder.path / "run"; }
  const json& repeat() const { return result["details"]["repeats"][0]; }
};

const QuickRun& quick_run() {
  static const QuickRun run;
  return run;
}

json measure(const std::string& arguments) {
  const auto r = run_calbench("pile measure " + arguments + " --json");
  INFO("pile measure " << arguments << "\n" << r.err);
  REQUIRE(r.status == 0);
  return json::parse(r.out);
}

// The numbers the instrument gives, compared as doubles: to the last digit.
void check_same_measurement(const json& m, const json& repeat) {
  CHECK(m["angle_deg"].get<double>() == repeat["angle_deg"].get<double>());
  REQUIRE(m["views"].size() == repeat["views"].size());
  for (const auto& v : repeat["views"]) {
    INFO("view " << v["direction"]);
    CHECK(m["views"][v["direction"].get<std::string>()].get<double>() == v["angle_deg"].get<double>());
  }
  CHECK(m["geometric_deg"].get<double>() == repeat["geometric"]["angle_deg"].get<double>());
  CHECK(m["pile_height_m"].get<double>() == repeat["pile_height_m"].get<double>());
  CHECK(m["base_radius_m"].get<double>() == repeat["base_radius_m"].get<double>());
}

struct CsvSphere {
  double x, y, z, r;
  bool chassis;
};

std::vector<CsvSphere> read_calbench_csv(const fs::path& file) {
  std::ifstream in(file);
  std::vector<CsvSphere> out;
  std::string line;
  bool header = false;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (!header) {
      header = true;
      continue;
    }
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream row(line);
    CsvSphere s{};
    int chassis = 0;
    row >> s.x >> s.y >> s.z >> s.r >> chassis;
    s.chassis = chassis != 0;
    out.push_back(s);
  }
  return out;
}

// The spheres of a calbench CSV as a LIGGGHTS 3.8 `dump custom ... id type x y z vx vy vz radius`
// file of two snapshots: the first with every sphere moved 1 m up and to the side (it must not
// count), the second the pile; chassis spheres are type 2, the pile's type 1.
void write_liggghts_dump(const std::vector<CsvSphere>& spheres, const fs::path& file) {
  std::ofstream out(file);
  out << std::setprecision(17);
  for (int snapshot = 0; snapshot < 2; ++snapshot) {
    const double shift = snapshot == 0 ? 1.0 : 0.0;
    out << "ITEM: TIMESTEP\n" << (snapshot + 1) * 100000 << "\nITEM: NUMBER OF ATOMS\n" << spheres.size()
        << "\nITEM: BOX BOUNDS ff ff ff\n-0.2 0.2\n-0.2 0.2\n-0.01 0.3\n"
        << "ITEM: ATOMS id type x y z vx vy vz radius \n";
    for (std::size_t i = 0; i < spheres.size(); ++i) {
      const auto& s = spheres[i];
      out << i + 1 << ' ' << (s.chassis ? 2 : 1) << ' ' << s.x + shift << ' ' << s.y - shift << ' ' << s.z + shift
          << " 0 0 -1e-5 " << s.r << '\n';
    }
  }
}

// A small pile of stalks at known poses, as an EDEM export would list them: rings of lying
// stalks, each along its ring's tangent, layer above layer up a 32 deg cone; the bottom layer is
// the chassis (type "chassis"). Sizes 1, 0.9, 0.8 in turn.
struct StalkPose {
  calbench::dem::Vec3 position;      // [m] centre of mass
  calbench::dem::Quaternion orientation;
  double scale;
  bool chassis;
};

std::vector<StalkPose> stalk_pile() {
  using calbench::dem::Quaternion;
  using calbench::dem::Vec3;
  std::vector<StalkPose> stalks;
  const double top = 0.035, slope = std::tan(32.0 * M_PI / 180.0);
  int layer = 0;
  for (double z = 0.005; z < top; z += 0.0095, ++layer)
    for (double r = (top - z) / slope; r > 0.004; r -= 0.012) {
      const int n = std::max(1, static_cast<int>(2.0 * M_PI * r / 0.024));
      for (int k = 0; k < n; ++k) {
        const double phi = 2.0 * M_PI * (k + 0.5 * (layer % 2)) / n;
        // The template's axis (z) laid along x, then turned to the ring's tangent.
        const Quaternion q = Quaternion(Eigen::AngleAxisd(phi + M_PI / 2, Vec3::UnitZ())) *
                             Quaternion(Eigen::AngleAxisd(M_PI / 2, Vec3::UnitY()));
        stalks.push_back({Vec3(r * std::cos(phi), r * std::sin(phi), z), q, 1.0 - 0.1 * (stalks.size() % 3), layer == 0});
      }
    }
  return stalks;
}

// The EDEM-style export of the stalks, positions in millimetres: a row per particle at time 0.5 s
// (every stalk 1 m away: an earlier time, which must not count) and at 1.0 s.
void write_edem_csv(const std::vector<StalkPose>& stalks, const fs::path& file) {
  std::ofstream out(file);
  out << std::setprecision(17) << "Time,ID,Position X,Position Y,Position Z,Q0,Q1,Q2,Q3,Scale,Type\n";
  for (const double t : {0.5, 1.0})
    for (std::size_t i = 0; i < stalks.size(); ++i) {
      const auto& s = stalks[i];
      const auto p = (s.position + calbench::dem::Vec3::Constant(t == 0.5 ? 1.0 : 0.0)) * 1e3;
      const auto& q = s.orientation;
      out << t << ',' << i + 1 << ',' << p.x() << ',' << p.y() << ',' << p.z() << ',' << q.w() << ',' << q.x() << ','
          << q.y() << ',' << q.z() << ',' << s.scale << ',' << (s.chassis ? "chassis" : "stalk") << '\n';
    }
}

// The same stalks' spheres as a calbench spheres CSV, built here from the template: the coarse
// level, scaled as dem::particle::scaled scales it, its centre of mass at the position.
std::size_t write_stalks_as_calbench_csv(const std::vector<StalkPose>& stalks, const fs::path& file) {
  const auto tmpl = calbench::particle::load_stalk_template(calbench::particle::default_stalk_template);
  const auto unit = calbench::dem::particle::build_stalk(tmpl, tmpl.level("coarse"));
  const auto shape = calbench::lab::repose::contact_spheres(unit.shape, calbench::lab::repose::default_buried_margin);
  std::vector<calbench::lab::repose::PileSphere> spheres;
  for (const auto& s : stalks) {
    // The millimetres of the export, read back in metres, as the command reads them.
    const calbench::dem::Vec3 position = (s.position * 1e3) * 1e-3;
    for (std::size_t c = 0; c < shape.radii.size(); ++c) {
      const calbench::dem::Vec3 p = position + s.orientation.normalized() * (shape.centres[c] * s.scale - unit.mass.centre * s.scale);
      spheres.push_back({{{p.x(), p.y(), p.z()}, shape.radii[c] * s.scale}, s.chassis});
    }
  }
  std::ofstream out(file);
  // No base line: both files get their base by the same rule from the same spheres.
  const auto csv = calbench::lab::repose::spheres_csv(spheres, 0.0);
  out << csv.substr(csv.find('\n') + 1);
  return spheres.size();
}

}  // namespace

TEST_CASE("calbench pile measure gives back a quick repose pile's angles from its spheres.csv and from a LIGGGHTS dump",
          "[cli]") {
  const auto& run = quick_run();
  const auto& repeat = run.repeat();
  const fs::path csv = run.dir() / "spheres.csv";
  const auto spheres = read_calbench_csv(csv);
  REQUIRE(spheres.size() == repeat["pile_spheres"].get<std::size_t>() + repeat["chassis_spheres"].get<std::size_t>());

  SECTION("calbench format, the run's views (--quick)") {
    const json m = measure(quote(csv) + " --quick");
    CHECK(m["format"] == "calbench");
    CHECK(m["spheres"].get<std::size_t>() == spheres.size());
    CHECK(m["chassis_spheres"] == repeat["chassis_spheres"]);
    // The file records the run's base, the chassis top, to the last digit.
    CHECK(m["base_z_m"].get<double>() == repeat["chassis_top_m"].get<double>());
    check_same_measurement(m, repeat);
  }
  SECTION("--out holds the run's own pictures and profiles, and pile.json is what --json printed") {
    TemporaryFolder out;
    const json m = measure(quote(csv) + " --quick --out " + quote(out.path / "measured"));
    for (const char* f : {"view_plus_x.png", "view_plus_y.png", "view_plus_x.f_fit.png", "profile.csv",
                          "profile_positions.csv", "spheres.csv"}) {
      INFO(f);
      REQUIRE(fs::exists(out.path / "measured" / f));
      CHECK(calbench::io::read_file(out.path / "measured" / f) == calbench::io::read_file(run.dir() / f));
    }
    CHECK(json::parse(calbench::io::read_file(out.path / "measured" / "pile.json")) == m);
  }
  SECTION("a LIGGGHTS dump of the same spheres, its last snapshot, chassis as atom type 2") {
    TemporaryFolder out;
    const fs::path dump = out.path / "pile.liggghts";
    write_liggghts_dump(spheres, dump);
    std::ostringstream base;
    base << std::setprecision(17) << repeat["chassis_top_m"].get<double>();
    const json m = measure(quote(dump) + " --format liggghts --chassis-types 2 --quick --base-z " + base.str());
    CHECK(m["format"] == "liggghts");
    CHECK(m["snapshot"] == "timestep 200000 (line " + std::to_string(9 + spheres.size() + 1) + ")");
    CHECK(m["chassis_spheres"] == repeat["chassis_spheres"]);
    check_same_measurement(m, repeat);
    // Without --base-z the base is the chassis spheres' mean top: for the coarse stalk, a chain of
    // equal spheres lying flat, the run's chassis top up to rounding; the images do not use it.
    const json unbased = measure(quote(dump) + " --format liggghts --chassis-types 2 --quick");
    CHECK(unbased["base_z_m"].get<double>() == Approx(repeat["chassis_top_m"].get<double>()).epsilon(1e-12));
    CHECK(unbased["angle_deg"].get<double>() == repeat["angle_deg"].get<double>());
    CHECK(unbased["geometric_deg"].get<double>() == Approx(repeat["geometric"]["angle_deg"].get<double>()).epsilon(1e-9));
  }
}

TEST_CASE("calbench pile measure rebuilds an EDEM export's particles as stalks and measures them as their spheres",
          "[cli]") {
  TemporaryFolder folder;
  const auto stalks = stalk_pile();
  std::size_t chassis_stalks = 0;
  for (const auto& s : stalks) chassis_stalks += s.chassis ? 1 : 0;
  REQUIRE(chassis_stalks > 0);
  write_edem_csv(stalks, folder.path / "edem.csv");
  const std::size_t sphere_count = write_stalks_as_calbench_csv(stalks, folder.path / "spheres.csv");

  const json edem = measure(quote(folder.path / "edem.csv") + " --format edem-csv --length-unit mm --chassis-types chassis --quick");
  // The coarse stalk is a chain of 4 spheres, none buried.
  CHECK(edem["spheres_per_particle"] == 4);
  CHECK(sphere_count == 4 * stalks.size());
  CHECK(edem["particles"].get<std::size_t>() == stalks.size());
  CHECK(edem["chassis_particles"].get<std::size_t>() == chassis_stalks);
  CHECK(edem["spheres"].get<std::size_t>() == sphere_count);
  CHECK(edem["chassis_spheres"].get<std::size_t>() == 4 * chassis_stalks);

  const json spheres = measure(quote(folder.path / "spheres.csv") + " --quick");
  for (const char* key : {"angle_deg", "views", "geometric_deg", "pile_height_m", "base_radius_m", "base_z_m",
                          "spheres", "chassis_spheres"}) {
    INFO(key);
    CHECK(edem[key] == spheres[key]);
  }
  // A pile: both views measured, a cone a little below the stack's 32 deg (its steps are rounded).
  CHECK(edem["angle_deg"].get<double>() > 15.0);
  CHECK(edem["angle_deg"].get<double>() < 40.0);
}

TEST_CASE("calbench pile measure's EDEM reader puts each stalk at its row's position, orientation and scale", "[unit]") {
  TemporaryFolder folder;
  const fs::path file = folder.path / "poses.csv";
  // A row of an earlier time; the identity; 90 deg about x (the axis z turns to -y) at half size.
  write_text(file,
             "time,x,y,z,qw,qx,qy,qz,scale_factor\n"
             "0.0,9,9,9,1,0,0,0,1\n"
             "2.0,0.01,0.02,0.03,1,0,0,0,1\n"
             "2.0,-0.05,0.04,0.006,0.70710678118654757,0.70710678118654757,0,0,0.5\n");
  calbench::lab::pile::ReadOptions options;
  options.format = calbench::lab::pile::Format::edem_csv;
  options.stalk_template = calbench::particle::default_stalk_template;
  const auto pile = calbench::lab::pile::read_pile(file, options);
  REQUIRE(pile.particles == 2);
  REQUIRE(pile.spheres.size() == 8);

  const auto tmpl = calbench::particle::load_stalk_template(calbench::particle::default_stalk_template);
  const auto unit = calbench::dem::particle::build_stalk(tmpl, tmpl.level("coarse"));
  for (std::size_t c = 0; c < 4; ++c) {
    const auto offset = unit.shape.centres[c] - unit.mass.centre;  // along the stalk's axis, z
    const auto& a = pile.spheres[c].sphere;
    CHECK(a.centre[0] == Approx(0.01).margin(1e-12));
    CHECK(a.centre[1] == Approx(0.02).margin(1e-12));
    CHECK(a.centre[2] == Approx(0.03 + offset.z()).margin(1e-12));
    CHECK(a.radius == Approx(unit.shape.radii[c]).epsilon(1e-14));
    const auto& b = pile.spheres[4 + c].sphere;
    CHECK(b.centre[0] == Approx(-0.05).margin(1e-12));
    CHECK(b.centre[1] == Approx(0.04 - 0.5 * offset.z()).margin(1e-12));
    CHECK(b.centre[2] == Approx(0.006).margin(1e-12));
    CHECK(b.radius == Approx(0.5 * unit.shape.radii[c]).epsilon(1e-14));
    CHECK_FALSE(pile.spheres[c].chassis);
  }
}

TEST_CASE("calbench pile measure names the file, line and what was expected for a bad pile, and writes nothing",
          "[cli]") {
  TemporaryFolder folder;
  const fs::path out = folder.path / "out";
  auto fails = [&](const fs::path& file, const std::string& options, const std::string& expected) {
    const auto r = run_calbench("pile measure " + quote(file) + " " + options + " --out " + quote(out));
    INFO(r.err);
    CHECK(r.status == 2);
    CHECK_THAT(r.err, Catch::Contains(expected));
    CHECK_FALSE(fs::exists(out));
  };
  const std::string atoms_header = "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS pp pp ff\n0 1\n0 1\n0 1\n";

  SECTION("a dump without a radius column") {
    write_text(folder.path / "a.dump", atoms_header + "ITEM: ATOMS id type x y z\n1 1 0 0 0.01\n2 1 0 0 0.02\n");
    fails(folder.path / "a.dump", "--format liggghts",
          (folder.path / "a.dump").string() + ":9: the dump names no column 'radius': expected x y z radius");
  }
  SECTION("a number that is not one, in a dump and in a calbench file") {
    write_text(folder.path / "b.dump", atoms_header + "ITEM: ATOMS id type x y z radius\n1 1 0 0 0.01 0.002\n2 1 0 zero 0.02 0.002\n");
    fails(folder.path / "b.dump", "--format liggghts",
          (folder.path / "b.dump").string() + ":11: column 'y': 'zero' is not a number, expected a finite number");
    write_text(folder.path / "b.csv", "x_m,y_m,z_m,radius_m,chassis\n0,0,0.01,0.002,0\n0,0,abc,0.002,0\n");
    fails(folder.path / "b.csv", "", (folder.path / "b.csv").string() + ":3: column 'z_m': 'abc' is not a number");
  }
  SECTION("a missing radius column in a calbench file") {
    write_text(folder.path / "c.csv", "x_m,y_m,z_m,chassis\n0,0,0.01,0\n");
    fails(folder.path / "c.csv", "", (folder.path / "c.csv").string() + ": no column 'radius_m'");
  }
  SECTION("an empty last snapshot, and one cut short") {
    write_text(folder.path / "d.dump", atoms_header + "ITEM: ATOMS id type x y z radius\n1 1 0 0 0.01 0.002\n2 1 0 0 0.02 0.002\n" +
                                           "ITEM: TIMESTEP\n100\nITEM: NUMBER OF ATOMS\n0\nITEM: BOX BOUNDS pp pp ff\n0 1\n0 1\n0 1\n"
                                           "ITEM: ATOMS id type x y z radius\n");
    fails(folder.path / "d.dump", "--format liggghts",
          (folder.path / "d.dump").string() + ":12: the last snapshot, timestep 100, is empty");
    write_text(folder.path / "e.dump", atoms_header + "ITEM: ATOMS id type x y z radius\n1 1 0 0 0.01 0.002\n");
    fails(folder.path / "e.dump", "--format liggghts",
          "ends after 1 of its 2 atoms: expected one line per atom");
  }
  SECTION("an EDEM export without an orientation column, and chassis types without a type column") {
    write_text(folder.path / "f.csv", "x,y,z,q0,q1,q2,scale\n0,0,0.005,1,0,0,1\n");
    fails(folder.path / "f.csv", "--format edem-csv",
          (folder.path / "f.csv").string() + ": no column for q3 (named q3 or qz or orientation_z");
    write_text(folder.path / "g.dump", atoms_header + "ITEM: ATOMS id x y z radius\n1 0 0 0.01 0.002\n2 0 0 0.02 0.002\n");
    fails(folder.path / "g.dump", "--format liggghts --chassis-types 2", "no column 'type'");
  }
  SECTION("an unknown format, and keys the pile cannot have") {
    write_text(folder.path / "h.csv", "x_m,y_m,z_m,radius_m,chassis\n0,0,0.01,0.002,0\n");
    fails(folder.path / "h.csv", "--format edem", "--format edem: expected calbench, liggghts or edem-csv");
    fails(folder.path / "h.csv", "--set contact.stalk_stalk.restitution=0.3", "expected a key of [views] or [measurement]");
    fails(folder.path / "h.csv", "--set views.field_widht=0.3", "did you mean 'field_width'");
  }
}
