#pragma once
// Full factorial designs (any number of levels per factor) and two-level fractional factorials
// built from generators.
//
// A 2^(k-p) fractional factorial runs the full two-level factorial of k-p base factors and sets
// each of the p generated factors to a product of base columns, e.g. "D=ABC" (Box, Hunter & Hunter,
// Statistics for Experimenters, 2nd ed. 2005, ch. 6). Each generator is a word of the defining
// relation (D=ABC gives I = ABCD); the relation holds every product of the generator words, and
// the resolution is the length of its shortest word (Box & Hunter 1961, Technometrics 3:311).
// Letters name factors in order: A, B, C, ... skipping I (the identity), as Design-Expert does.
#include <string>
#include <vector>

#include "calibration/design/design.hpp"

namespace calbench::calibration {

/// Every combination of `levels[j]` equally spaced coded levels in [-1, 1] per factor (first factor
/// changing fastest). A single number in `levels` applies to every factor. Each level count >= 2.
Design full_factorial(const std::vector<Factor>& factors, const std::vector<int>& levels, int center_points = 0);

/// The letter naming factor `index` (0 -> 'A', ..., 7 -> 'H', 8 -> 'J', ...).
char factor_letter(int index);

struct FractionalGenerator {
  int generated = -1;      ///< index of the generated factor
  unsigned base_word = 0;  ///< bit i set: base factor i is in the product
  bool negative = false;   ///< "D=-ABC": the other half fraction
};

/// Parses "D=ABC,E=-ABD" (also ';' or spaces between generators) for k factors. Throws
/// std::invalid_argument naming the generator and what was expected.
std::vector<FractionalGenerator> parse_generators(const std::string& spec, int factors);

/// The 2^(k-p) fraction; resolution and defining relation are filled in.
Design fractional_factorial(const std::vector<Factor>& factors, const std::string& generators, int center_points = 0);

/// Coded +-1 two-level core for k factors: the full 2^k if `generators` is empty, otherwise the
/// fraction. Rows in standard order of the base factors. Used by the central composite design.
Eigen::MatrixXd two_level_core(int factors, const std::vector<FractionalGenerator>& generators);

/// Every word of the defining relation (as factor bitmasks with sign) and the resulting resolution.
struct DefiningRelation {
  std::vector<std::pair<unsigned, bool>> words;  ///< (factor bitmask, negative sign)
  int resolution = 0;                            ///< 0 for a full factorial (no words)
};
DefiningRelation defining_relation(const std::vector<FractionalGenerator>& generators);

/// "I = ABCD" or "I = -ABCD".
std::string word_name(unsigned word, bool negative);

/// "III", "IV", "V", ... for 3, 4, 5, ...
std::string roman(int value);

}  // namespace calbench::calibration
