#include "calibration/design/design.hpp"

#include <numeric>
#include <stdexcept>
#include <utility>

namespace calbench::calibration {

std::string_view point_type_name(PointType type) {
  switch (type) {
    case PointType::factorial: return "factorial";
    case PointType::axial: return "axial";
    case PointType::center: return "center";
    case PointType::edge: return "edge";
    case PointType::screening: return "screening";
    case PointType::space_filling: return "space_filling";
  }
  return "unknown";
}

void reset_order(Design& design) {
  const auto n = static_cast<int>(design.coded.rows());
  design.std_order.resize(n);
  std::iota(design.std_order.begin(), design.std_order.end(), 1);
  design.run_order = design.std_order;
}

void add_center_points(Design& design, int count) {
  if (count < 0)
    throw std::invalid_argument("center points: " + std::to_string(count) + " given, expected 0 or more");
  if (count == 0) return;
  const Eigen::Index old_rows = design.coded.rows();
  design.coded.conservativeResize(old_rows + count, design.coded.cols());
  design.coded.bottomRows(count).setZero();
  design.point_types.insert(design.point_types.end(), count, PointType::center);
  reset_order(design);
}

std::uint64_t SeededRandom::below(std::uint64_t n) {
  if (n == 0) throw std::logic_error("SeededRandom::below(0)");
  // The largest multiple of n that fits in 2^64; words at or above it would bias small values.
  const std::uint64_t limit = (~std::uint64_t{0}) - ((~std::uint64_t{0}) % n + 1) % n;
  std::uint64_t word = engine_();
  while (word > limit) word = engine_();
  return word % n;
}

void randomize_run_order(Design& design, std::uint64_t seed) {
  SeededRandom random(seed);
  const std::size_t n = design.std_order.size();
  std::vector<int> position(n);
  std::iota(position.begin(), position.end(), 1);
  for (std::size_t i = n; i > 1; --i) std::swap(position[i - 1], position[random.below(i)]);
  design.run_order = position;
}

}  // namespace calbench::calibration
