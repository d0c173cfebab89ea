#pragma once
// Box–Behnken designs (Box & Behnken 1960, Technometrics 2:455): for each block of factors of a
// balanced (or partially balanced) incomplete block design, the two-level factorial of that block
// with every other factor at its centre, plus centre points. Every point lies on an edge midpoint
// of the coded cube (sqrt(block size) from the centre), none on a corner, three levels per factor.
//
// Blocks are the published ones (Box & Behnken 1960, Table 1):
//   k = 3, 4, 5: every pair of factors (12, 24, 40 runs before centre points);
//   k = 6: {1,2,4} {2,3,5} {3,4,6} {1,4,5} {2,5,6} {1,3,6} with 2^3 each (48 runs);
//   k = 7: {4,5,6} {1,6,7} {2,5,7} {1,2,4} {3,4,7} {1,3,5} {2,3,6} with 2^3 each (56 runs).
#include "calibration/design/design.hpp"

namespace calbench::calibration {

Design box_behnken(const std::vector<Factor>& factors, int center_points);

/// The blocks (0-based factor indices) used for k factors; throws std::invalid_argument for k
/// outside 3..7.
std::vector<std::vector<int>> box_behnken_blocks(int factors);

}  // namespace calbench::calibration
