#include "bench/gap/measurements.hpp"

#include <charconv>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "bench/config/strict_toml.hpp"
#include "bench/gap/observables.hpp"
#include "bench/io/files.hpp"
#include "bench/paper/paper_data.hpp"
#include "data/embedded.hpp"
#include "common/number_text.hpp"

namespace calbench::gap {
namespace {

std::string shortest(double v) {
  std::string s = common::shortest_text(v);
  // TOML floats need a '.' or an exponent to stay floats.
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out.push_back('\\');
    out.push_back(c);
  }
  return out + "\"";
}

// The entry `key` of the paper's data/cotton_stalk/measurements.toml into `m`.
void from_paper(Measurement& m, const std::string& key, const config::Table& where_from) {
  const auto file = paper::paper_file("measurements.toml");
  const auto doc = config::Document::parse(file.text, file.name);
  const auto root = doc.root();
  if (!root.contains(key)) {
    std::string hint;
    if (auto h = config::did_you_mean(key, root.keys())) hint = "; did you mean '" + *h + "'?";
    throw std::invalid_argument(where_from.where("paper") + ": key '" + where_from.path() +
                                ".paper': no entry '" + key + "' in " + file.name + hint);
  }
  const auto t = root.table(key);
  if (!t.contains("mean"))
    throw std::invalid_argument(where_from.where("paper") + ": key '" + where_from.path() + ".paper': " + file.name +
                                " [" + key + "] prints no mean (a range only?)");
  m.mean = t.number("mean");
  if (t.contains("sd")) m.sd = t.number("sd");
  if (t.contains("n")) m.n = static_cast<int>(t.integer("n"));
  const std::string unit = t.string("unit", m.unit);
  if (unit != m.unit)
    throw std::invalid_argument(where_from.where("paper") + ": key '" + where_from.path() + ".paper': " + file.name +
                                " [" + key + "] is in '" + unit + "', the observable in '" + m.unit + "'");
  m.source = "Liu et al., cotton stalk DEM calibration (open access), section " + t.string("section", "?") + ", via " +
             file.name + " [" + key + "]";
}

MeasuredCurve read_curve(const config::Table& t, const ObservableSpec& spec, const std::filesystem::path& folder) {
  MeasuredCurve c;
  c.test = spec.test;
  c.observable = spec.name;
  c.where = t.where();
  c.csv = t.string("csv");
  c.source = t.string("source", "");
  const auto path = folder / c.csv;
  std::string text;
  try {
    text = io::read_file(path);
  } catch (const std::exception& e) {
    throw std::invalid_argument(t.where("csv") + ": key '" + t.path() + ".csv': " + e.what());
  }
  std::istringstream in(text);
  std::string line;
  std::size_t number = 0, columns = 0;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) cells.push_back(cell);
    if (columns == 0) {  // header
      columns = cells.size();
      if (columns < 2 || columns > 3)
        throw std::invalid_argument(path.string() + ":" + std::to_string(number) +
                                    ": expected a header of 2 or 3 columns (x, y[, sd of y]), got '" + line + "'");
      continue;
    }
    if (cells.size() != columns)
      throw std::invalid_argument(path.string() + ":" + std::to_string(number) + ": expected " +
                                  std::to_string(columns) + " numbers, got '" + line + "'");
    std::vector<double> v;
    for (const auto& cell : cells) {
      double x = 0.0;
      const auto r = std::from_chars(cell.data(), cell.data() + cell.size(), x);
      if (r.ec != std::errc() || r.ptr != cell.data() + cell.size() || !std::isfinite(x))
        throw std::invalid_argument(path.string() + ":" + std::to_string(number) + ": expected a number, got '" +
                                    cell + "'");
      v.push_back(x);
    }
    c.x.push_back(v[0]);
    c.y.push_back(v[1]);
    if (columns == 3) c.sd.push_back(v[2]);
  }
  if (c.x.size() < 2)
    throw std::invalid_argument(path.string() + ": expected at least 2 rows of data for " + spec.test + "." +
                                spec.name);
  return c;
}

}  // namespace

std::optional<double> Measurement::standard_error() const {
  if (se) return se;
  if (!sd) return std::nullopt;
  return *sd / std::sqrt(static_cast<double>(n.value_or(1)));
}

std::optional<double> Measurement::degrees_of_freedom() const {
  if (se) return se_dof;
  if (sd && n && *n >= 2) return *n - 1.0;
  return std::nullopt;
}

const Measurement* MeasurementSet::find(const std::string& test, const std::string& observable) const {
  for (const auto& m : measurements)
    if (m.test == test && m.observable == observable) return &m;
  return nullptr;
}

MeasurementSet parse_measurements(const std::string& text, const std::string& source,
                                  const std::filesystem::path& folder) {
  const auto doc = config::Document::parse(text, source);
  const auto root = doc.root();
  MeasurementSet set;
  set.source = source;
  set.material = root.string("material", "");
  set.description = root.string("description", "");
  for (const auto& test : observable_tests()) {
    const auto t = root.optional_table(test);
    if (!t) continue;
    for (const auto& spec : observable_catalogue()) {
      if (spec.test != test) continue;
      const auto o = t->optional_table(spec.name);
      if (!o) continue;
      if (spec.curve) {
        set.curves.push_back(read_curve(*o, spec, folder));
        continue;
      }
      Measurement m;
      m.test = test;
      m.observable = spec.name;
      m.unit = spec.unit;
      m.where = o->where();
      if (o->contains("paper")) {
        if (o->contains("mean") || o->contains("sd") || o->contains("n") || o->contains("standard_error"))
          throw std::invalid_argument(o->where("paper") + ": key '" + o->path() +
                                      ".paper': expected either `paper` or mean/sd/n, not both (one source per number)");
        from_paper(m, o->string("paper"), *o);
      } else {
        m.mean = o->number("mean");
        if (o->contains("sd")) m.sd = o->number_in("sd", 0.0, 1e300);
        if (o->contains("n")) {
          const long long n = o->integer("n");
          if (n < 1 || n > 1000000)
            throw std::invalid_argument(o->where("n") + ": key '" + o->path() + ".n': expected 1 to 1000000, got " +
                                        std::to_string(n));
          m.n = static_cast<int>(n);
        }
        if (o->contains("standard_error")) {
          if (m.sd || m.n)
            throw std::invalid_argument(o->where("standard_error") + ": key '" + o->path() +
                                        ".standard_error': expected either sd/n or standard_error, not both");
          m.se = o->number_in("standard_error", 0.0, 1e300);
        }
        if (o->contains("dof")) {
          if (!m.se)
            throw std::invalid_argument(o->where("dof") + ": key '" + o->path() +
                                        ".dof': expected only with standard_error (with sd, n gives n - 1)");
          m.se_dof = o->number_in("dof", 1.0, 1e9);
        }
      }
      const std::string unit = o->string("unit", spec.unit);
      if (unit != spec.unit)
        throw std::invalid_argument(o->where("unit") + ": key '" + o->path() + ".unit': expected '" + spec.unit +
                                    "' (the unit of " + test + "." + spec.name + "), got '" + unit + "'");
      if (o->contains("source")) m.source = o->string("source");
      if (!std::isfinite(m.mean))
        throw std::invalid_argument(o->where("mean") + ": key '" + o->path() + ".mean': expected a finite number");
      set.measurements.push_back(std::move(m));
    }
  }
  root.finish_all();
  if (set.measurements.empty() && set.curves.empty())
    throw std::invalid_argument(source + ": no measurement in the file: expected tables [TEST.OBSERVABLE], e.g. "
                                "[repose.angle] (see `calbench gap observables`)");
  return set;
}

MeasurementSet read_measurements(const std::filesystem::path& file) {
  return parse_measurements(io::read_file(file), file.string(), file.parent_path());
}

MeasurementSet paper_measurements() {
  const std::string path = "gap/cotton_stalk_measurements.toml";
  // The paper's file has no CSV beside it, so the folder is never used.
  return parse_measurements(std::string(data::require_embedded_file(path)), "embedded:" + path, {});
}

std::string format_measurements(const MeasurementSet& set, const std::string& header) {
  std::ostringstream out;
  std::istringstream lines(header);
  for (std::string line; std::getline(lines, line);) out << (line.empty() ? "#" : "# " + line) << '\n';
  out << '\n';
  if (!set.material.empty()) out << "material = " << quoted(set.material) << '\n';
  if (!set.description.empty()) out << "description = " << quoted(set.description) << '\n';
  for (const auto& m : set.measurements) {
    out << "\n[" << m.test << '.' << m.observable << "]\n";
    out << "mean = " << shortest(m.mean) << '\n';
    if (m.sd) out << "sd = " << shortest(*m.sd) << '\n';
    if (m.n) out << "n = " << *m.n << '\n';
    if (m.se) out << "standard_error = " << shortest(*m.se) << '\n';
    if (m.se_dof) out << "dof = " << shortest(*m.se_dof) << '\n';
    out << "unit = " << quoted(m.unit) << '\n';
    if (!m.source.empty()) out << "source = " << quoted(m.source) << '\n';
  }
  for (const auto& c : set.curves) {
    out << "\n[" << c.test << '.' << c.observable << "]\n";
    out << "csv = " << quoted(c.csv) << '\n';
    if (!c.source.empty()) out << "source = " << quoted(c.source) << '\n';
  }
  return out.str();
}

}  // namespace calbench::gap
