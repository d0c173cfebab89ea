// `calbench pile measure FILE`: a pile of spheres made by any code (calbench's spheres.csv, a
// LIGGGHTS dump, an EDEM particle export rebuilt as stalks: bench/lab/pile_file.hpp) measured by
// the repose test's own instrument, repose::measure_pile: the +X and +Y views through the image
// pipeline of section 2.4.1, their mean as the angle of repose, and the sector angle from positions.
// The cameras and rules are data/lab/repose.toml's [views] and [measurement], with --config, --set
// and --quick as `calbench run repose` takes them. Everything is measured before anything is
// written, so bad input (exit status 2, the file and line named) leaves --out as it was.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include <nlohmann/json.hpp>

#include "bench/cli/command.hpp"
#include "bench/config/strict_toml.hpp"
#include "bench/lab/lab_test.hpp"
#include "bench/lab/pile_file.hpp"
#include "bench/lab/repose.hpp"
#include "bench/particle/stalk_template.hpp"
#include "imaging/repose_image.hpp"

namespace calbench::cli {
namespace {

using ojson = nlohmann::ordered_json;
namespace repose = lab::repose;

struct Options {
  std::string file, format = "calbench", chassis_types, stalk_template = particle::default_stalk_template;
  std::string level = "coarse", length_unit = "m", config_file, out;
  std::vector<std::string> sets;
  double base_z = std::nan("");
  bool quick = false, json = false;
  // which of the format-bound options were given
  bool template_given = false, level_given = false, chassis_given = false, unit_given = false;
};

std::vector<std::string> split_list(const std::string& list) {
  std::vector<std::string> out;
  std::string item;
  for (const char c : list + ",") {
    if (c == ',') {
      const auto a = item.find_first_not_of(' '), b = item.find_last_not_of(' ');
      if (a != std::string::npos) out.push_back(item.substr(a, b - a + 1));
      item.clear();
    } else {
      item.push_back(c);
    }
  }
  return out;
}

// [views] and [measurement] of the repose test's config, with the user's file, --quick and --set
// layered as `calbench run repose` layers them. Only these two tables apply: the pile is given.
repose::Observation read_settings(const Options& o) {
  const std::string source = "embedded:" + lab::find_lab_test("repose").default_config;
  auto document = config::Document::parse(lab::default_config_text("repose"), source);
  auto only_observation = [](const std::string& key) { return key == "views" || key == "measurement"; };
  if (!o.config_file.empty()) {
    auto user = config::Document::parse_file(o.config_file);
    for (const auto& key : user.root().keys())
      if (!only_observation(key))
        throw InputError(user.root().where(key) + ": key '" + key + "': expected only [views] and [measurement] " +
                         "(pile measure photographs a pile it is given; the rest of a repose config is the simulation's)");
    document.overlay(user);
  }
  document.take_section("quick", o.quick);
  for (const auto& s : o.sets) {
    const auto key = s.substr(0, s.find('='));
    if (key.rfind("views.", 0) != 0 && key.rfind("measurement.", 0) != 0)
      throw InputError("--set " + s + ": expected a key of [views] or [measurement] (e.g. views.field_width=0.3); " +
                       "the rest of a repose config is the simulation's");
    document.set(s);
  }
  const auto root = document.root();
  if (root.table("measurement").contains("piles_from"))
    throw InputError(root.table("measurement").where("piles_from") + ": key 'measurement.piles_from': " +
                     "expected none: pile measure measures FILE");
  auto observation = repose::read_observation(root);
  root.table("views").finish_all();
  root.table("measurement").finish_all();
  return observation;
}

ojson side_json(const imaging::SideFit& s) {
  return {{"angle_deg", s.angle_deg}, {"r2", s.line.r_squared}, {"points", s.line.points}};
}

std::string fixed(double value, int digits) {
  char buffer[48];
  std::snprintf(buffer, sizeof buffer, "%.*f", digits, value);
  return buffer;
}

void measure(const Options& o) {
  lab::pile::Format format;
  try {
    format = lab::pile::parse_format(o.format);
  } catch (const std::invalid_argument&) {
    throw InputError("--format " + o.format + ": expected calbench, liggghts or edem-csv");
  }
  const bool edem = format == lab::pile::Format::edem_csv, calbench = format == lab::pile::Format::calbench;
  if (!edem && (o.template_given || o.level_given))
    throw InputError("--template and --level rebuild the particles of --format edem-csv, not of " + o.format);
  if (calbench && o.chassis_given)
    throw InputError("--chassis-types: a calbench file marks its chassis spheres in its chassis column");
  if (calbench && o.unit_given && o.length_unit != "m")
    throw InputError("--length-unit " + o.length_unit + ": a calbench file is in metres (x_m, ..., radius_m)");
  lab::pile::ReadOptions read;
  read.format = format;
  if (o.length_unit == "m")
    read.length_unit = 1.0;
  else if (o.length_unit == "mm")
    read.length_unit = 1e-3;
  else
    throw InputError("--length-unit " + o.length_unit + ": expected m or mm");
  read.chassis_types = split_list(o.chassis_types);
  read.stalk_template = o.stalk_template;
  read.level = o.level;

  const auto observation = read_settings(o);
  const auto pile = lab::pile::read_pile(o.file, read);
  double base_z = pile.base_z;
  std::string base_from = "the file's base_z_m line";
  if (!std::isnan(o.base_z)) {
    base_z = o.base_z;
    base_from = "--base-z";
  } else if (std::isnan(base_z)) {
    base_z = lab::pile::base_from_spheres(pile.spheres, base_from);
  }
  for (const auto& t : pile.unmatched_chassis_types)
    std::cerr << "calbench: warning: " << o.file << ": no sphere or particle has chassis type " << t << '\n';

  repose::PileMeasurement m;
  try {
    m = repose::measure_pile(pile.spheres, base_z, observation, !o.out.empty());
  } catch (const repose::ViewUnmeasurable& e) {
    // The pipeline's reason names the view ("view +X: ...").
    throw InputError(o.file + ": the image pipeline could not measure " + e.reason +
                     " (the cameras look at the repose test's frame: z up, the plate at z = 0, the cylinder's axis "
                     "at x = y = 0; the views' field is views.field_width wide)");
  } catch (const std::invalid_argument& e) {
    throw InputError(o.file + ": " + e.what());
  }

  std::size_t chassis = 0;
  for (const auto& s : pile.spheres) chassis += s.chassis ? 1 : 0;
  ojson views = ojson::object(), details = ojson::array();
  for (const auto& v : m.views) {
    views[v.direction] = v.measured.angle_deg();
    details.push_back({{"direction", v.direction},
                       {"angle_deg", v.measured.angle_deg()},
                       {"left", side_json(v.measured.left)},
                       {"right", side_json(v.measured.right)},
                       {"pile_height_m", v.geometry.pile_height},
                       {"base_radius_m", v.geometry.base_radius},
                       {"silhouette_from_positions_deg",
                        v.silhouette ? ojson(v.silhouette->angle_deg()) : ojson(nullptr)}});
  }
  ojson j;
  j["format"] = lab::pile::to_string(format);
  j["file"] = o.file;
  j["spheres"] = pile.spheres.size();
  j["chassis_spheres"] = chassis;
  j["pile_spheres"] = pile.spheres.size() - chassis;
  j["particles"] = edem ? ojson(pile.particles) : ojson(nullptr);
  j["chassis_particles"] = edem ? ojson(pile.chassis_particles) : ojson(nullptr);
  j["spheres_per_particle"] = edem ? ojson(pile.spheres_per_particle) : ojson(nullptr);
  j["snapshot"] = pile.snapshot.empty() ? ojson(nullptr) : ojson(pile.snapshot);
  j["base_z_m"] = base_z;
  j["base_from"] = base_from;
  j["angle_deg"] = m.angle_deg;
  j["views"] = views;
  j["geometric_deg"] = m.geometric ? ojson(m.geometric->angle_deg) : ojson(nullptr);
  j["geometric_sd_deg"] = m.geometric ? ojson(m.geometric->sd_deg) : ojson(nullptr);
  if (!m.geometric) j["geometric_error"] = m.geometric_error;
  j["pile_height_m"] = m.pile_height;
  j["base_radius_m"] = m.base_radius;
  j["view_details"] = details;
  j["quick"] = o.quick;
  j["config"] = o.config_file.empty() ? ojson(nullptr) : ojson(o.config_file);
  j["sets"] = o.sets;
  j["out"] = o.out.empty() ? ojson(nullptr) : ojson(o.out);

  std::vector<std::string> artefacts;
  if (!o.out.empty()) {
    namespace fs = std::filesystem;
    const fs::path dir(o.out);
    fs::create_directories(dir);
    auto write = [&](const std::string& name, const std::string& contents) {
      write_file_atomically(dir / name, contents);
      artefacts.push_back(name);
    };
    for (const auto& v : m.views) {
      std::vector<unsigned char> png;
      cv::imencode(".png", v.image, png);
      write(repose::view_stem(v.direction) + ".png", std::string(png.begin(), png.end()));
      if (v.has_stages)
        for (const auto& path : imaging::write_stages(v.stages, dir, repose::view_stem(v.direction)))
          artefacts.push_back(path.filename().string());
    }
    // The pile as calbench's own file, so that it can be measured again alone; not over the file
    // being measured.
    std::error_code same;
    if (!(fs::exists(dir / "spheres.csv") && fs::equivalent(dir / "spheres.csv", o.file, same)))
      write("spheres.csv", repose::spheres_csv(pile.spheres, base_z));
    write("profile.csv", repose::profile_csv(m.profile));
    if (m.geometric)
      write("profile_positions.csv", repose::profile_csv({m.geometric->profile_radius, m.geometric->profile_height,
                                                          m.geometric->profile_sd}));
    artefacts.push_back("pile.json");
    j["artefacts"] = artefacts;
    write_file_atomically(dir / "pile.json", j.dump(2) + "\n");
  } else {
    j["artefacts"] = artefacts;
  }

  if (o.json) {
    std::cout << j.dump(2) << '\n';
    return;
  }
  std::cout << o.file << " (" << lab::pile::to_string(format) << "): " << pile.spheres.size() - chassis
            << " pile spheres on " << chassis << " chassis spheres";
  if (edem) std::cout << ", rebuilt from " << pile.particles << " " << o.level << " stalks";
  if (!pile.snapshot.empty()) std::cout << ", " << pile.snapshot;
  std::cout << '\n';
  for (const auto& v : m.views)
    std::cout << "  view " << v.direction << ": " << fixed(v.measured.angle_deg(), 2) << " deg (left "
              << fixed(v.measured.left.angle_deg, 2) << ", right " << fixed(v.measured.right.angle_deg, 2) << ")\n";
  std::cout << "  angle of repose (mean of the views): " << fixed(m.angle_deg, 2) << " deg\n";
  if (m.geometric)
    std::cout << "  sector angle from positions: " << fixed(m.geometric->angle_deg, 2) << " deg (sd "
              << fixed(m.geometric->sd_deg, 2) << " over the sectors' sides)\n";
  else
    std::cout << "  sector angle from positions: none (" << m.geometric_error << ")\n";
  std::cout << "  pile height " << fixed(1e3 * m.pile_height, 1) << " mm, base radius " << fixed(1e3 * m.base_radius, 1)
            << " mm (from the views), heights from z = " << fixed(1e3 * base_z, 2) << " mm (" << base_from << ")\n";
  if (!o.out.empty()) std::cout << "  wrote " << o.out << "/: " << artefacts.size() << " files, pile.json last\n";
}

void add(CLI::App& root) {
  auto& pile = group(root, "pile", "Piles of spheres from any DEM code, measured as the repose test measures its own");
  auto* cmd = pile.add_subcommand("measure", "Measure a pile's angle of repose with the repose test's cameras and image pipeline");
  static Options o;
  cmd->add_option("FILE", o.file, "The pile: spheres.csv (calbench), a LIGGGHTS dump or an EDEM particle CSV")->required();
  cmd->add_option("--format", o.format, "calbench | liggghts | edem-csv")->capture_default_str();
  auto* types = cmd->add_option("--chassis-types", o.chassis_types,
                                "liggghts, edem-csv: atom or particle types that are chassis (fixed on the plate), e.g. 2,3 (default none)");
  auto* stalk = cmd->add_option("--template", o.stalk_template, "edem-csv: the particles' template (TOML), or an embedded path")
      ->capture_default_str();
  auto* level = cmd->add_option("--level", o.level, "edem-csv: level of the template (paper, medium, coarse)")->capture_default_str();
  auto* unit = cmd->add_option("--length-unit", o.length_unit, "liggghts, edem-csv: m | mm, the file's unit of length")
      ->capture_default_str();
  cmd->add_option("--base-z", o.base_z,
                  "[m] height the profiles from positions start from (default: the file's base_z_m line, else the "
                  "chassis spheres' mean top, else the plate, 0)");
  cmd->add_option("--config", o.config_file, "TOML file of [views] and [measurement] layered over the repose test's");
  cmd->add_option("--set", o.sets, "Override one key of [views] or [measurement], e.g. --set views.field_width=0.3 (repeatable)");
  cmd->add_flag("--quick", o.quick, "The views of the repose config's [quick] section, as `calbench run repose --quick`");
  cmd->add_option("--out", o.out, "Folder for the views, the image stages of views.save_stages, the profiles, spheres.csv and pile.json");
  cmd->add_flag("--json", o.json, "Print JSON instead of the summary");
  cmd->footer("The pile must stand in the repose test's frame: z up, the steel plate at z = 0, the cylinder's axis "
              "at x = y = 0. File formats and columns: docs/cli.md#calbench-pile-measure.");
  cmd->callback([types, stalk, level, unit] {
    o.chassis_given = types->count() > 0;
    o.template_given = stalk->count() > 0;
    o.level_given = level->count() > 0;
    o.unit_given = unit->count() > 0;
    measure(o);
  });
}

const CommandRegistration registration{72, add};

}  // namespace
}  // namespace calbench::cli
