#include "bench/io/files.hpp"
#include "common/atomic_file.hpp"

#include <fstream>
#include <sstream>
#include <stdexcept>

namespace calbench::io {

void write_file_atomically(const std::filesystem::path& path, const std::string& contents) {
  common::write_file_atomically(path, contents);
}

std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument("cannot read '" + path.string() + "': no such file or not readable");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace calbench::io
