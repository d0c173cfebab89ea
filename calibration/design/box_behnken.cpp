#include "calibration/design/box_behnken.hpp"

#include <sstream>
#include <stdexcept>

namespace calbench::calibration {

std::vector<std::vector<int>> box_behnken_blocks(int k) {
  std::vector<std::vector<int>> blocks;
  if (k >= 3 && k <= 5) {
    for (int i = 0; i < k; ++i)
      for (int j = i + 1; j < k; ++j) blocks.push_back({i, j});
    return blocks;
  }
  // Published 1-based blocks, converted to 0-based.
  std::vector<std::vector<int>> one_based;
  if (k == 6) one_based = {{1, 2, 4}, {2, 3, 5}, {3, 4, 6}, {1, 4, 5}, {2, 5, 6}, {1, 3, 6}};
  else if (k == 7) one_based = {{4, 5, 6}, {1, 6, 7}, {2, 5, 7}, {1, 2, 4}, {3, 4, 7}, {1, 3, 5}, {2, 3, 6}};
  else
    throw std::invalid_argument("Box-Behnken: " + std::to_string(k) +
                                " factors given; the published designs cover 3 to 7 factors");
  for (auto block : one_based) {
    for (int& f : block) --f;
    blocks.push_back(block);
  }
  return blocks;
}

Design box_behnken(const std::vector<Factor>& factors, int center_points) {
  const int k = static_cast<int>(factors.size());
  const auto blocks = box_behnken_blocks(k);
  Eigen::Index runs = 0;
  for (const auto& b : blocks) runs += Eigen::Index{1} << b.size();
  Design d;
  d.kind = "bbd";
  d.factors = factors;
  d.coded = Eigen::MatrixXd::Zero(runs, k);
  Eigen::Index r = 0;
  for (const auto& block : blocks)
    for (unsigned corner = 0; corner < (1u << block.size()); ++corner, ++r)
      for (std::size_t b = 0; b < block.size(); ++b) d.coded(r, block[b]) = ((corner >> b) & 1u) ? 1.0 : -1.0;
  d.point_types.assign(static_cast<std::size_t>(runs), PointType::edge);
  reset_order(d);
  add_center_points(d, center_points);
  std::ostringstream s;
  s << "bbd k=" << k << " blocks=" << blocks.size() << " center=" << center_points << " runs=" << d.runs();
  d.summary = s.str();
  return d;
}

}  // namespace calbench::calibration
