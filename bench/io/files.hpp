#pragma once
// Writing results so that nothing good is lost: a file appears whole or not at all.
#include <filesystem>
#include <string>

namespace calbench::io {

/// Writes `contents` to `path` through a temporary file in the same folder and a rename, so a
/// reader never sees a half-written file and a failed write leaves the old file intact.
void write_file_atomically(const std::filesystem::path& path, const std::string& contents);

/// The whole file as a string; throws std::invalid_argument naming the file if it cannot be read.
std::string read_file(const std::filesystem::path& path);

}  // namespace calbench::io
