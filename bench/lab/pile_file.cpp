#include "bench/lab/pile_file.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>
#include <string_view>

#include "bench/io/files.hpp"
#include "bench/particle/stalk_template.hpp"
#include "calibration/table/data_table.hpp"
#include "dem/particle/stalk.hpp"
#include "dem/vector.hpp"

namespace calbench::lab::pile {
namespace {

using repose::PileSphere;

std::string_view trimmed(std::string_view s) {
  const auto a = s.find_first_not_of(" \t\r");
  if (a == std::string_view::npos) return {};
  return s.substr(a, s.find_last_not_of(" \t\r") - a + 1);
}

std::vector<std::string_view> words(std::string_view s) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
    const std::size_t start = i;
    while (i < s.size() && !std::isspace(static_cast<unsigned char>(s[i]))) ++i;
    if (i > start) out.push_back(s.substr(start, i - start));
  }
  return out;
}

// A line quoted in an error, cut short if long.
std::string quoted(std::string_view line) {
  const auto t = trimmed(line);
  return "'" + std::string(t.substr(0, 60)) + (t.size() > 60 ? "...'" : "'");
}

std::string joined(const std::vector<std::string>& v, const std::string& sep = ", ") {
  std::string out;
  for (const auto& s : v) out.append(out.empty() ? "" : sep).append(s);
  return out;
}

// Chassis types: a type matches when its text is one of them, or when both read as the same number
// ("2" and "2.0").
class TypeMatcher {
 public:
  explicit TypeMatcher(const std::vector<std::string>& types) {
    for (const auto& t : types) {
      const std::string s(trimmed(t));
      texts_.insert(s);
      double v = 0.0;
      if (calibration::parse_number(s, v)) numbers_[v] = s;
    }
  }
  bool empty() const { return texts_.empty(); }
  /// Whether `type` is a chassis type; remembers which ones were seen.
  bool operator()(std::string_view type) {
    const std::string s(trimmed(type));
    if (texts_.count(s)) {
      seen_.insert(s);
      return true;
    }
    double v = 0.0;
    if (calibration::parse_number(s, v))
      if (const auto it = numbers_.find(v); it != numbers_.end()) {
        seen_.insert(it->second);
        return true;
      }
    return false;
  }
  std::vector<std::string> unmatched() const {
    std::vector<std::string> out;
    for (const auto& t : texts_)
      if (!seen_.count(t)) out.push_back(t);
    return out;
  }

 private:
  std::set<std::string> texts_, seen_;
  std::map<double, std::string> numbers_;
};

// ---- calbench ----------------------------------------------------------------------------------

PileFile read_calbench(const std::filesystem::path& file) {
  PileFile out;
  out.spheres = repose::read_spheres_csv(file, out.base_z);
  return out;
}

// ---- LIGGGHTS dump custom ----------------------------------------------------------------------

// "ITEM: NAME rest": the rest after NAME when `line` is that item, else nullopt.
std::optional<std::string_view> item(std::string_view line, std::string_view name) {
  auto t = trimmed(line);
  if (t.substr(0, 5) != "ITEM:") return std::nullopt;
  t = trimmed(t.substr(5));
  if (t.substr(0, name.size()) != name) return std::nullopt;
  const auto rest = t.substr(name.size());
  if (!rest.empty() && !std::isspace(static_cast<unsigned char>(rest.front()))) return std::nullopt;
  return trimmed(rest);
}

PileFile read_liggghts(const std::filesystem::path& file, const ReadOptions& o) {
  const std::string text = io::read_file(file);
  std::vector<std::string_view> lines;
  for (std::size_t start = 0; start < text.size();) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    lines.push_back(std::string_view(text).substr(start, end - start));
    start = end + 1;
  }
  const std::string name = file.string();
  auto at = [&](std::size_t i) { return name + ":" + std::to_string(i + 1) + ": "; };
  auto fail = [&](std::size_t i, const std::string& what) -> std::invalid_argument {
    return std::invalid_argument(at(i) + what);
  };
  auto got = [&](std::size_t i) { return i < lines.size() ? ", got " + quoted(lines[i]) : ", but the file ends there"; };
  auto integer = [&](std::size_t i, const std::string& what, long long low) {
    if (i >= lines.size()) throw fail(i, "expected " + what + ", but the file ends there");
    const auto w = words(lines[i]);
    double v = 0.0;
    if (w.size() != 1 || !calibration::parse_number(w[0], v) || v != std::floor(v) || v < static_cast<double>(low))
      throw fail(i, "expected " + what + got(i));
    return static_cast<long long>(v);
  };
  auto expect_item = [&](std::size_t i, std::string_view item_name) {
    if (i >= lines.size()) throw fail(i, "expected 'ITEM: " + std::string(item_name) + "', but the file ends there");
    const auto rest = item(lines[i], item_name);
    if (!rest) throw fail(i, "expected 'ITEM: " + std::string(item_name) + "'" + got(i));
    return *rest;
  };

  TypeMatcher chassis(o.chassis_types);
  PileFile out;
  out.base_z = std::numeric_limits<double>::quiet_NaN();
  std::size_t last_line = 0;
  long long last_timestep = 0, last_atoms = -1;
  std::size_t i = 0;
  while (true) {
    while (i < lines.size() && trimmed(lines[i]).empty()) ++i;
    if (i >= lines.size()) break;
    const std::size_t first = i;
    expect_item(i, "TIMESTEP");
    const long long timestep = integer(++i, "the timestep (an integer) after 'ITEM: TIMESTEP'", 0);
    expect_item(++i, "NUMBER OF ATOMS");
    const long long atoms = integer(++i, "the number of atoms (an integer >= 0) after 'ITEM: NUMBER OF ATOMS'", 0);
    expect_item(++i, "BOX BOUNDS");
    for (int k = 0; k < 3; ++k) {
      ++i;
      const auto w = i < lines.size() ? words(lines[i]) : std::vector<std::string_view>{};
      double v = 0.0;
      if (w.size() < 2 || w.size() > 3 ||
          !std::all_of(w.begin(), w.end(), [&](std::string_view s) { return calibration::parse_number(s, v); }))
        throw fail(i, "expected a line of 2 or 3 numbers (bounds of the box, 'ITEM: BOX BOUNDS')" + got(i));
    }
    const std::size_t header = ++i;
    const auto column_text = expect_item(header, "ATOMS");
    std::vector<std::string> columns;
    for (const auto w : words(column_text)) columns.emplace_back(w);
    auto column = [&](const std::string& c) -> std::size_t {
      const auto it = std::find(columns.begin(), columns.end(), c);
      if (it == columns.end())
        throw fail(header, "the dump names no column '" + c + "': expected x y z radius" +
                               (chassis.empty() ? "" : " and type (chassis types are given)") +
                               " in 'ITEM: ATOMS' (dump custom ... x y z radius" + (chassis.empty() ? "" : " type") +
                               "), got the columns " + (columns.empty() ? "(none)" : joined(columns, " ")));
      return static_cast<std::size_t>(it - columns.begin());
    };
    const std::size_t cx = column("x"), cy = column("y"), cz = column("z"), cr = column("radius");
    const std::size_t ct = chassis.empty() ? 0 : column("type");
    std::vector<PileSphere> spheres;
    spheres.reserve(static_cast<std::size_t>(atoms));
    for (long long a = 0; a < atoms; ++a) {
      ++i;
      if (i >= lines.size())
        throw fail(i, "the snapshot of timestep " + std::to_string(timestep) + " (line " + std::to_string(first + 1) +
                          ") ends after " + std::to_string(a) + " of its " + std::to_string(atoms) +
                          " atoms: expected one line per atom");
      const auto w = words(lines[i]);
      if (w.size() != columns.size())
        throw fail(i, "expected " + std::to_string(columns.size()) + " fields, the columns of line " +
                          std::to_string(header + 1) + ", got " + std::to_string(w.size()));
      auto number = [&](std::size_t c) {
        double v = 0.0;
        if (!calibration::parse_number(w[c], v))
          throw fail(i, "column '" + columns[c] + "': '" + std::string(w[c]) + "' is not a number, expected a finite number");
        return v;
      };
      PileSphere s;
      s.sphere.centre = {number(cx) * o.length_unit, number(cy) * o.length_unit, number(cz) * o.length_unit};
      const double r = number(cr);
      if (!(r > 0.0)) throw fail(i, "column 'radius': expected a positive radius, got " + std::string(w[cr]));
      s.sphere.radius = r * o.length_unit;
      s.chassis = !chassis.empty() && chassis(w[ct]);
      spheres.push_back(s);
    }
    ++i;
    out.spheres = std::move(spheres);
    last_line = first;
    last_timestep = timestep;
    last_atoms = atoms;
  }
  if (last_atoms < 0)
    throw std::invalid_argument(name + ": no snapshot: expected a LIGGGHTS text dump (dump custom), snapshots "
                                "beginning 'ITEM: TIMESTEP'");
  out.snapshot = "timestep " + std::to_string(last_timestep) + " (line " + std::to_string(last_line + 1) + ")";
  if (last_atoms == 0)
    throw std::invalid_argument(at(last_line) + "the last snapshot, timestep " + std::to_string(last_timestep) +
                                ", is empty: expected the atoms of a pile");
  out.unmatched_chassis_types = chassis.unmatched();
  return out;
}

// ---- EDEM particle CSV -------------------------------------------------------------------------

// A header name as compared: lower case, without blanks, '_' and '-'.
std::string normalised(std::string_view name) {
  std::string out;
  for (const char c : name)
    if (!std::isspace(static_cast<unsigned char>(c)) && c != '_' && c != '-')
      out.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(c))));
  return out;
}

struct Role {
  const char* name;                  // as errors name it
  std::vector<std::string> aliases;  // as the header may spell it
  bool required;
};

PileFile read_edem(const std::filesystem::path& file, const ReadOptions& o) {
  const auto table = calibration::DataTable::read(file);
  const std::vector<Role> roles{
      {"x", {"x", "position_x", "pos_x"}, true},
      {"y", {"y", "position_y", "pos_y"}, true},
      {"z", {"z", "position_z", "pos_z"}, true},
      {"q0", {"q0", "qw", "orientation_w"}, true},
      {"q1", {"q1", "qx", "orientation_x"}, true},
      {"q2", {"q2", "qy", "orientation_y"}, true},
      {"q3", {"q3", "qz", "orientation_z"}, true},
      {"scale", {"scale", "scale_factor"}, false},
      {"type", {"type", "particle_type"}, false},
      {"time", {"time"}, false},
  };
  std::map<std::string, std::string> column_of;  // role -> header name
  for (const auto& role : roles) {
    for (const auto& c : table.columns())
      if (std::any_of(role.aliases.begin(), role.aliases.end(),
                      [&](const std::string& a) { return normalised(a) == normalised(c); })) {
        if (column_of.count(role.name))
          throw std::invalid_argument(file.string() + ": columns '" + column_of[role.name] + "' and '" + c +
                                      "' both name " + role.name + ": expected one");
        column_of[role.name] = c;
      }
    if (role.required && !column_of.count(role.name))
      throw std::invalid_argument(file.string() + ": no column for " + role.name + " (named " + joined(role.aliases, " or ") +
                                  "; case, blanks, '_' and '-' do not matter): expected x, y, z, q0, q1, q2, q3 and "
                                  "optionally scale, type, time; the columns are " + joined(table.columns()));
  }
  if (!o.chassis_types.empty() && !column_of.count("type"))
    throw std::invalid_argument(file.string() + ": no column 'type' (or particle_type): expected one when chassis "
                                "types are given; the columns are " + joined(table.columns()));
  auto numbers = [&](const char* role) { return table.numeric_column(column_of.at(role)); };
  const auto x = numbers("x"), y = numbers("y"), z = numbers("z");
  const auto q0 = numbers("q0"), q1 = numbers("q1"), q2 = numbers("q2"), q3 = numbers("q3");
  const Eigen::VectorXd scale = column_of.count("scale") ? numbers("scale") : Eigen::VectorXd::Ones(x.size());
  const auto rows = static_cast<std::size_t>(x.size());
  std::vector<char> use(rows, 1);
  if (column_of.count("time")) {
    const auto t = numbers("time");
    const double latest = t.maxCoeff();
    for (std::size_t r = 0; r < rows; ++r) use[r] = t[static_cast<Eigen::Index>(r)] == latest;
  }

  const auto stalk = particle::load_stalk_template(o.stalk_template);
  const auto unit = dem::particle::build_stalk(stalk, stalk.level(o.level), 1.0, 1.0);
  const auto contact = repose::contact_spheres(unit.shape, o.buried_margin);
  TypeMatcher chassis(o.chassis_types);
  const std::size_t type_column = column_of.count("type") ? table.column_index(column_of.at("type")) : 0;

  PileFile out;
  out.base_z = std::numeric_limits<double>::quiet_NaN();
  out.spheres_per_particle = contact.radii.size();
  for (std::size_t r = 0; r < rows; ++r) {
    if (!use[r]) continue;
    const auto k = static_cast<Eigen::Index>(r);
    const std::string at = file.string() + ":" + std::to_string(table.line(r)) + ": ";
    dem::Quaternion q(q0[k], q1[k], q2[k], q3[k]);
    const double norm = q.norm();
    // Exported orientations are unit quaternions to the digits printed; anything else is a wrong
    // column (or an all-zero one), not a rotation.
    if (!(std::abs(norm - 1.0) <= 1e-3))
      throw std::invalid_argument(at + "columns q0-q3: expected a unit quaternion (q0 the scalar part), got norm " +
                                  std::to_string(norm));
    q.normalize();
    const double s = scale[k];
    if (!(s > 0.0 && s <= 100.0))
      throw std::invalid_argument(at + "column '" + column_of.at("scale") + "': expected a scale factor in (0, 100], got " +
                                  table.cell(r, table.column_index(column_of.at("scale"))));
    const bool fixed = !chassis.empty() && chassis(table.cell(r, type_column));
    const dem::Vec3 position = dem::Vec3(x[k], y[k], z[k]) * o.length_unit;
    // The stalk scaled as dem::particle::scaled scales it (every length by s), its centre of mass
    // at the position.
    const dem::Vec3 centre = unit.mass.centre * s;
    for (std::size_t c = 0; c < contact.radii.size(); ++c) {
      const dem::Vec3 p = position + q * (contact.centres[c] * s - centre);
      out.spheres.push_back({{{p.x(), p.y(), p.z()}, contact.radii[c] * s}, fixed});
    }
    ++out.particles;
    if (fixed) ++out.chassis_particles;
  }
  out.unmatched_chassis_types = chassis.unmatched();
  return out;
}

}  // namespace

Format parse_format(const std::string& name) {
  if (name == "calbench") return Format::calbench;
  if (name == "liggghts") return Format::liggghts;
  if (name == "edem-csv") return Format::edem_csv;
  throw std::invalid_argument("pile format '" + name + "': expected calbench, liggghts or edem-csv");
}

std::string to_string(Format format) {
  switch (format) {
    case Format::calbench: return "calbench";
    case Format::liggghts: return "liggghts";
    case Format::edem_csv: return "edem-csv";
  }
  return "?";
}

PileFile read_pile(const std::filesystem::path& file, const ReadOptions& options) {
  if (!std::filesystem::exists(file)) throw std::invalid_argument(file.string() + ": no such file");
  if (!(options.length_unit > 0.0))
    throw std::invalid_argument(file.string() + ": length unit " + std::to_string(options.length_unit) +
                                " m: expected a positive length");
  PileFile out;
  switch (options.format) {
    case Format::calbench: out = read_calbench(file); break;
    case Format::liggghts: out = read_liggghts(file, options); break;
    case Format::edem_csv: out = read_edem(file, options); break;
  }
  if (out.spheres.empty()) throw std::invalid_argument(file.string() + ": no spheres: expected a pile");
  return out;
}

double base_from_spheres(const std::vector<PileSphere>& spheres, std::string& rule) {
  double sum = 0.0;
  std::size_t n = 0;
  for (const auto& s : spheres)
    if (s.chassis) {
      sum += s.sphere.centre[2] + s.sphere.radius;
      ++n;
    }
  if (n == 0) {
    rule = "the plate, z = 0 (no chassis spheres)";
    return 0.0;
  }
  rule = "the chassis spheres' mean top";
  return sum / static_cast<double>(n);
}

}  // namespace calbench::lab::pile
