#include "data/embedded.hpp"

#include <stdexcept>

namespace calbench::data {

std::optional<std::string_view> embedded_file(std::string_view path) {
  for (const auto& [name, contents] : embedded_files())
    if (name == path) return contents;
  return std::nullopt;
}

std::string_view require_embedded_file(std::string_view path) {
  if (auto f = embedded_file(path)) return *f;
  std::string known;
  for (const auto& [name, contents] : embedded_files()) known += "\n  " + std::string(name);
  throw std::runtime_error("no embedded data file '" + std::string(path) + "'; embedded are:" + known);
}

std::vector<std::string> embedded_paths(std::string_view prefix) {
  std::vector<std::string> out;
  for (const auto& [name, contents] : embedded_files())
    if (name.substr(0, prefix.size()) == prefix) out.emplace_back(name);
  return out;
}

}  // namespace calbench::data
