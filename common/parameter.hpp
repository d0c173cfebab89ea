#pragma once
// A numeric parameter declared once, with everything validation, designs of experiments, `--help`
// and reports need to know about it (Yade's attribute tuples). dem/ and imaging/ both declare their
// options with it (dem/parameter.hpp, imaging/parameter.hpp name it in their own namespaces).
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>

namespace calbench::common {

struct ParameterSpec {
  std::string_view name;   ///< config keyword, e.g. "youngs_modulus"
  std::string_view unit;   ///< SI unit, "1" for dimensionless, "px" or "gray" for image options
  double default_value;
  double minimum;          ///< inclusive
  double maximum;          ///< inclusive
  std::string_view doc;    ///< one line

  bool accepts(double value) const { return value >= minimum && value <= maximum; }

  /// Throws std::invalid_argument naming `where` (e.g. "material 'stalk'"), this key, the value
  /// and the accepted range when `value` lies outside it.
  void check(double value, std::string_view where) const {
    if (accepts(value)) return;
    std::ostringstream message;
    message << where << ": " << name << " = " << value << " is outside the accepted range ["
            << minimum << ", " << maximum << "] " << unit << " (" << doc << ")";
    throw std::invalid_argument(message.str());
  }
};

inline constexpr double unbounded = std::numeric_limits<double>::infinity();

}  // namespace calbench::common
