#include "bench/particle/stalk_template.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "bench/config/strict_toml.hpp"
#include "data/embedded.hpp"

namespace calbench::particle {
namespace {

constexpr double mm = 1e-3;

dem::particle::Level read_level(const config::Table& t) {
  dem::particle::Level level;
  level.name = t.string("name");
  level.kind = t.choice("kind", {"shell_and_core", "layered_rings"}, "shell_and_core");
  if (level.kind == "shell_and_core") {
    auto& m = level.shell_and_core;
    m.epidermis_radius = t.number_in("epidermis_radius_mm", 1e-6, 1e6) * mm;
    m.epidermis_spacing = t.number_in("epidermis_spacing_mm", 1e-6, 1e6) * mm;
    m.inner_radius = t.number_in("inner_radius_mm", 1e-6, 1e6) * mm;
    m.inner_grid_spacing = t.number_in("inner_grid_spacing_mm", 1e-6, 1e6) * mm;
    m.inner_layer_spacing = t.number_in("inner_layer_spacing_mm", 1e-6, 1e6) * mm;
  } else {
    auto& m = level.layered_rings;
    m.layers = static_cast<int>(t.integer("layers"));
    if (m.layers < 1 || m.layers > 10000)
      throw std::invalid_argument(t.where("layers") + ": key 'layers': expected 1 to 10000, got " +
                                  std::to_string(m.layers));
    m.ring_spheres = static_cast<int>(t.integer("ring_spheres", 0));
    if (m.ring_spheres < 0 || m.ring_spheres > 10000)
      throw std::invalid_argument(t.where("ring_spheres") + ": key 'ring_spheres': expected 0 to 10000, got " +
                                  std::to_string(m.ring_spheres));
    m.axial = t.boolean("axial", true);
    m.match_transverse_inertia = t.boolean("match_transverse_inertia", false);
    // Optional without ring spheres (it is then unused), so switching rings off needs no other edit.
    m.ring_radius_fraction = m.ring_spheres > 0 ? t.number_in("ring_radius_fraction", 1e-3, 0.999)
                                                : t.number_in("ring_radius_fraction", 1e-3, 0.999, 0.5);
  }
  return level;
}

}  // namespace

dem::particle::StalkTemplate parse_stalk_template(const std::string& text, const std::string& source) {
  const auto document = config::Document::parse(text, source);
  const auto root = document.root();
  dem::particle::StalkTemplate stalk;
  stalk.name = root.string("name");
  stalk.length = root.number_in("length_mm", 1e-3, 1e5) * mm;
  stalk.diameter = root.number_in("diameter_mm", 1e-3, 1e5) * mm;
  stalk.density = root.number_in("density", 1.0, 1e5);
  stalk.provenance = root.string("provenance", "");
  if (const auto size = root.optional_table("size")) {
    stalk.size_law.min_factor = size->number_in("min_factor", 1e-3, 1e3, 1.0);
    stalk.size_law.max_factor = size->number_in("max_factor", 1e-3, 1e3, 1.0);
    if (stalk.size_law.max_factor < stalk.size_law.min_factor) {
      std::ostringstream s;
      s << size->where("max_factor") << ": key 'size.max_factor': expected at least min_factor = "
        << stalk.size_law.min_factor << ", got " << stalk.size_law.max_factor;
      throw std::invalid_argument(s.str());
    }
    stalk.size_law.independent = size->boolean("independent", false);
  } else {
    stalk.size_law = {1.0, 1.0, false};
  }
  for (const auto& t : root.tables("level")) {
    auto level = read_level(t);
    for (const auto& other : stalk.levels)
      if (other.name == level.name)
        throw std::invalid_argument(t.where("name") + ": key 'level.name': level '" + level.name +
                                    "' is defined twice");
    stalk.levels.push_back(std::move(level));
  }
  if (stalk.levels.empty()) throw std::invalid_argument(source + ": expected at least one [[level]] table");
  root.ignore("bond");  // the bonded form's bond: read strictly by bench/lab/compression.cpp
  root.finish_all();
  return stalk;
}

dem::particle::StalkTemplate load_stalk_template(const std::string& path_or_embedded) {
  namespace fs = std::filesystem;
  if (fs::exists(path_or_embedded)) {
    std::ifstream in(path_or_embedded);
    if (!in) throw std::invalid_argument(path_or_embedded + ": cannot be read");
    std::ostringstream s;
    s << in.rdbuf();
    return parse_stalk_template(s.str(), path_or_embedded);
  }
  if (const auto embedded = data::embedded_file(path_or_embedded))
    return parse_stalk_template(std::string(*embedded), "embedded:" + path_or_embedded);
  throw std::invalid_argument("particle template '" + path_or_embedded +
                              "': no such file (nor an embedded one, see `calbench data list`)");
}

}  // namespace calbench::particle
