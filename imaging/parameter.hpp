#pragma once
// A numeric option declared once with its unit, default, range and one line of doc, so that
// validation, `--help` and reports say the same thing. imaging/ may not include dem/, so this is a
// twin of dem/parameter.hpp rather than a use of it.
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string_view>

namespace calbench::imaging {

struct ParameterSpec {
  std::string_view name;  ///< config keyword, e.g. "toe_fraction"
  std::string_view unit;  ///< "px", "1" for dimensionless, "gray" for an 8-bit gray level
  double default_value;
  double minimum;         ///< inclusive
  double maximum;         ///< inclusive
  std::string_view doc;   ///< one line

  bool accepts(double value) const { return value >= minimum && value <= maximum; }

  /// Throws std::invalid_argument naming `where`, this key, the value and the accepted range.
  void check(double value, std::string_view where) const {
    if (accepts(value)) return;
    std::ostringstream message;
    message << where << ": " << name << " = " << value << " is outside the accepted range [" << minimum << ", "
            << maximum << "] " << unit << " (" << doc << ")";
    throw std::invalid_argument(message.str());
  }
};

}  // namespace calbench::imaging
