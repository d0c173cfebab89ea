#pragma once
// Regression pins kept in files: numbers this code produced earlier, stored beside the tests that
// compare with them (tests/<folder>/golden/*.txt, one `key = value` a line, `#` comments kept).
// A run with CALBENCH_REGENERATE=1 in the environment writes the value computed now in place of the
// stored one instead of comparing (as LAMMPS's force-style YAML files and OpenMC's results_true.dat
// are regenerated), so an intended change re-pins by one run and the diff of the file shows it.
// One file per test case: ctest runs cases in parallel, and two writers of one file would race.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/atomic_file.hpp"
#include "common/number_text.hpp"

namespace calbench::test {

/// True when CALBENCH_REGENERATE is set to 1: pins are rewritten instead of compared.
inline bool regenerating() {
  const char* v = std::getenv("CALBENCH_REGENERATE");
  return v != nullptr && std::string(v) == "1";
}

/// The folder of a test folder's golden files in the source tree, e.g. golden_file("dem", "x.txt").
inline std::filesystem::path golden_file(const std::string& folder, const std::string& name) {
  return std::filesystem::path(CALBENCH_SOURCE_DIR) / "tests" / folder / "golden" / name;
}

namespace golden_detail {

inline std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t\r");
  if (a == std::string::npos) return "";
  return s.substr(a, s.find_last_not_of(" \t\r") - a + 1);
}

inline std::vector<std::string> lines_of(const std::filesystem::path& file) {
  std::vector<std::string> lines;
  std::ifstream in(file);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

}  // namespace golden_detail

/// The value stored under `key` in `file`, if any.
inline std::optional<std::string> golden_value(const std::filesystem::path& file, const std::string& key) {
  for (const auto& line : golden_detail::lines_of(file)) {
    const auto t = golden_detail::trim(line);
    if (t.empty() || t.front() == '#') continue;
    const auto eq = t.find('=');
    if (eq != std::string::npos && golden_detail::trim(t.substr(0, eq)) == key)
      return golden_detail::trim(t.substr(eq + 1));
  }
  return std::nullopt;
}

/// Stores `value` under `key` in `file`: replaces the key's line, or appends one; the other lines,
/// comments included, stay as they were.
inline void store_golden_value(const std::filesystem::path& file, const std::string& key, const std::string& value) {
  std::ostringstream out;
  bool replaced = false;
  for (const auto& line : golden_detail::lines_of(file)) {
    const auto t = golden_detail::trim(line);
    const auto eq = t.find('=');
    if (!replaced && !t.empty() && t.front() != '#' && eq != std::string::npos &&
        golden_detail::trim(t.substr(0, eq)) == key) {
      out << key << " = " << value << "\n";
      replaced = true;
    } else {
      out << line << "\n";
    }
  }
  if (!replaced) out << key << " = " << value << "\n";
  common::write_file_atomically(file, out.str());
}

/// The pinned text for `key`: what `file` holds, to compare `actual` with; when `regenerate`,
/// `actual` is stored first and returned. Throws std::runtime_error naming the file, the key and
/// the switch when nothing is pinned yet, so a missing pin fails rather than passes.
inline std::string golden(const std::filesystem::path& file, const std::string& key, const std::string& actual,
                          bool regenerate = regenerating()) {
  if (regenerate) {
    store_golden_value(file, key, actual);
    std::fprintf(stderr, "CALBENCH_REGENERATE=1: pinned %s = %s in %s\n", key.c_str(), actual.c_str(),
                 file.string().c_str());
    return actual;
  }
  auto stored = golden_value(file, key);
  if (!stored)
    throw std::runtime_error("no pinned value '" + key + "' in " + file.string() +
                             " (a run with CALBENCH_REGENERATE=1 writes it)");
  return *stored;
}

/// golden() for a number, stored as the shortest text that reads back as the same double.
inline double golden_number(const std::filesystem::path& file, const std::string& key, double actual,
                            bool regenerate = regenerating()) {
  const auto text = golden(file, key, common::shortest_text(actual), regenerate);
  std::size_t used = 0;
  double value = 0.0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size())
    throw std::runtime_error("pinned value '" + key + "' in " + file.string() + " is not a number: '" + text + "'");
  return value;
}

}  // namespace calbench::test
