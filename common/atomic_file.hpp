#pragma once
// A file written whole or not at all: the bytes go to a temporary file in the same folder, which a
// rename then puts in place, so a reader (or a run killed half-way) never sees half a file and a
// failed write leaves the old file intact.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>

namespace calbench::common {

/// Writes `bytes` to `path` through a temporary file and a rename; creates the folder if need be.
/// Throws std::runtime_error naming `path` when the write or the rename fails.
inline void write_file_atomically(const std::filesystem::path& path, std::string_view bytes) {
  namespace fs = std::filesystem;
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  std::error_code ec;
  fs::create_directories(dir, ec);
  // Per process: two processes writing the same file do not share a temporary.
  std::string tmp_name = ".";
  tmp_name.append(path.filename().string()).append(".tmp").append(std::to_string(::getpid()));
  const fs::path tmp = dir / tmp_name;
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.flush();
    if (!out) {
      fs::remove(tmp, ec);
      throw std::runtime_error("cannot write '" + path.string() + "'");
    }
  }
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw std::runtime_error("cannot write '" + path.string() + "': " + ec.message());
  }
}

}  // namespace calbench::common
