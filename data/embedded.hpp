#pragma once
// The files of data/, compiled into the program. Paths are relative to data/, e.g.
// "cotton_stalk/table3_ccd.csv".
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace calbench::data {

/// Every embedded file as (path relative to data/, contents).
std::span<const std::pair<std::string_view, std::string_view>> embedded_files();

/// The contents of one embedded file, or nullopt if there is none at that path.
std::optional<std::string_view> embedded_file(std::string_view path);

/// Like embedded_file, but throws std::runtime_error naming the path and listing what exists.
std::string_view require_embedded_file(std::string_view path);

/// Paths of the embedded files under a folder prefix (e.g. "cotton_stalk/").
std::vector<std::string> embedded_paths(std::string_view prefix = {});

}  // namespace calbench::data
