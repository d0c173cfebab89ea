#pragma once
// The text of a number, in the two forms the project writes: the shortest that reads back as the
// same double (for files read again), and a printf format (for tables and messages).
#include <charconv>
#include <cstdio>
#include <string>

namespace calbench::common {

/// The shortest text that reads back as the same double: 0.45, not 0.45000000000000001.
inline std::string shortest_text(double v) {
  char buffer[64];
  const auto r = std::to_chars(buffer, buffer + sizeof buffer, v);
  return std::string(buffer, r.ptr);
}

/// `v` through a printf format with one floating-point conversion, e.g. "%.4g".
inline std::string printf_text(const char* format, double v) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, format, v);
  return buffer;
}

}  // namespace calbench::common
