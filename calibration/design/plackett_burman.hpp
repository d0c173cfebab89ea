#pragma once
// Plackett–Burman screening designs (Plackett & Burman 1946, Biometrika 33:305): N runs (a multiple
// of 4) for up to N-1 two-level factors whose main-effect columns are mutually orthogonal. Rows
// 1..N-1 are the published generating row and its cyclic shifts (each row is the previous one
// moved one place to the right, the last sign wrapping to the front); row N is all minus. The
// generating rows used (as listed in Montgomery, Design and Analysis of Experiments, 9th ed., 2017,
// sect. 8.7.2):
//   N = 8   + + + - + - -
//   N = 12  + + - + + + - - - + -
//   N = 16  + + + + - + - + + - - + - - -
//   N = 20  + + - - + + + + - + - + - - - - + + -
//   N = 24  + + + + + - + - + + - - + + - - + - + - - - -
// A foldover appends the sign-reversed runs, which frees main effects from two-factor
// interactions (resolution IV; Box & Wilson 1951).
#include "calibration/design/design.hpp"

namespace calbench::calibration {

/// The supported run counts, ascending.
std::vector<int> plackett_burman_sizes();

/// `runs` = 0 picks the smallest supported N with N - 1 >= factors.
Design plackett_burman(const std::vector<Factor>& factors, int runs = 0, bool foldover = false, int center_points = 0);

}  // namespace calbench::calibration
