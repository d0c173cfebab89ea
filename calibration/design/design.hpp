#pragma once
// A designed experiment: which runs to make, in coded units, with their role and order.
//
// Rows of `coded` are in standard order (the order the textbook tables list them: factorial core in
// Yates order with the first factor changing fastest, then axial or edge points, then centre points).
// The run order is the order to perform them in; it is the standard order unless randomised with an
// explicit seed, so the same seed always gives the same order (on every standard library: the
// shuffle draws raw std::mt19937_64 words, whose sequence the C++ standard fixes, rather than using
// std::shuffle or distributions, whose algorithms it leaves to the implementation).
#include <cstdint>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Dense>

#include "calibration/design/factor.hpp"

namespace calbench::calibration {

enum class PointType {
  factorial,      ///< a corner of the (fractional) factorial core, or a full-factorial level combination
  axial,          ///< a star point of a central composite design (on an axis, at distance alpha)
  center,         ///< the centre of the coded region, replicated to estimate pure error
  edge,           ///< a Box–Behnken point: the midpoint of an edge of the coded cube
  screening,      ///< a Plackett–Burman run
  space_filling,  ///< a Latin-hypercube or Sobol point
};

/// "factorial", "axial", "center", "edge", "screening", "space_filling": the CSV spelling.
std::string_view point_type_name(PointType type);

struct Design {
  std::string kind;              ///< the CLI keyword: "ccd", "bbd", "factorial", "fractional", "pb", "lhs", "sobol"
  std::vector<Factor> factors;
  Eigen::MatrixXd coded;         ///< runs x factors, rows in standard order
  std::vector<PointType> point_types;  ///< one per row
  std::vector<int> std_order;    ///< 1-based standard-order number of each row (1, 2, ...)
  std::vector<int> run_order;    ///< 1-based position of each row in the randomised run order
  double alpha = 0;              ///< CCD axial distance in coded units; 0 for other designs
  int resolution = 0;            ///< fractional-factorial resolution (III = 3, ...); 0 if not applicable
  std::vector<std::string> defining_relation;  ///< fractional designs: "I = ABCD", ...
  std::string summary;           ///< one line describing how the design was built, for file headers

  Eigen::Index runs() const { return coded.rows(); }
  /// The runs in actual units (Factor::to_actual per column).
  Eigen::MatrixXd actual() const { return to_actual(factors, coded); }
};

/// Appends `count` centre points (coded 0) to `design`, keeping std_order and run_order consistent.
void add_center_points(Design& design, int count);

/// Sets a fresh standard order 1..n and a run order equal to it.
void reset_order(Design& design);

/// Randomises the run order with a Fisher–Yates shuffle driven by std::mt19937_64(seed).
void randomize_run_order(Design& design, std::uint64_t seed);

/// Draws from std::mt19937_64(seed) in a way that is the same on every standard library: integers in
/// [0, n) by rejection on raw words (no modulo bias), doubles in [0, 1) from the top 53 bits. The
/// <random> distributions would be shorter but their algorithms are implementation-defined.
class SeededRandom {
 public:
  explicit SeededRandom(std::uint64_t seed) : engine_(seed) {}
  std::uint64_t below(std::uint64_t n);
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }

 private:
  std::mt19937_64 engine_;
};

}  // namespace calbench::calibration
