#pragma once
// Central composite designs (Box & Wilson 1951, J. R. Stat. Soc. B 13:1): a two-level factorial
// core (full or fractional, F runs), 2k axial points at distance alpha on each axis, and n0 centre
// points; N = F + 2k + n0 runs. The choice of alpha (Myers, Montgomery & Anderson-Cook, Response
// Surface Methodology, 4th ed. 2016, sect. 8.2; Design-Expert's names):
//
//   rotatable   alpha = F^(1/4)                        prediction variance depends only on the
//                                                      distance from the centre (Box & Hunter 1957,
//                                                      Ann. Math. Stat. 28:195): needs
//                                                      sum x_i^4 = 3 sum x_i^2 x_j^2, i.e. F + 2 alpha^4 = 3F
//   face        alpha = 1                              axial points on the cube faces (three levels)
//   spherical   alpha = sqrt(k)                        every non-centre point on one sphere
//   orthogonal  alpha = sqrt((sqrt(F N) - F) / 2)      centred x_i^2 columns mutually orthogonal:
//                                                      sum x_i^2 x_j^2 = (sum x_i^2)^2 / N, i.e.
//                                                      F = (F + 2 alpha^2)^2 / N (equivalently
//                                                      alpha^4 = F (sqrt(N) - sqrt(F))^2 / 4)
//   practical   alpha = k^(1/4)                        Design-Expert's compromise for k > 5
//   NUMBER      that alpha
#include <string>

#include "calibration/design/design.hpp"

namespace calbench::calibration {

struct AlphaRule {
  enum class Kind { rotatable, face, spherical, orthogonal, practical, value };
  Kind kind = Kind::rotatable;
  double value = 0;  ///< used when kind == value

  /// "rotatable", "face" (also "face-centred"), "spherical", "orthogonal", "practical" or a
  /// positive number. Throws std::invalid_argument otherwise.
  static AlphaRule parse(const std::string& text);
  std::string name() const;
};

/// alpha for k factors, F factorial-core runs and n0 centre points (see the header comment).
double ccd_alpha(const AlphaRule& rule, int factors, int factorial_runs, int center_points);

struct CentralCompositeOptions {
  AlphaRule alpha;
  int center_points = 6;
  std::string generators;  ///< empty: full 2^k core; e.g. "E=ABCD" for a half-fraction core
};

Design central_composite(const std::vector<Factor>& factors, const CentralCompositeOptions& options);

}  // namespace calbench::calibration
