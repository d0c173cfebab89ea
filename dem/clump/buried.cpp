#include "dem/clump/buried.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace calbench::dem::clump {
namespace {

// Whether every grid node of sphere k's surface lies at least `needed` + its covering radius deep
// inside one of `covers`.
bool covered(const ClumpShape& shape, std::size_t k, const std::vector<std::size_t>& covers, double margin,
             int cells) {
  if (covers.empty()) return false;
  const Vec3 c = shape.centres[k];
  const double r = shape.radii[k];
  const double needed = margin + r * std::sqrt(2.0) / cells;
  for (int axis = 0; axis < 3; ++axis)
    for (int sign = -1; sign <= 1; sign += 2)
      for (int a = 0; a <= cells; ++a)
        for (int b = 0; b <= cells; ++b) {
          Vec3 face;
          face[axis] = sign;
          face[(axis + 1) % 3] = -1.0 + 2.0 * a / cells;
          face[(axis + 2) % 3] = -1.0 + 2.0 * b / cells;
          const Vec3 p = c + r * face.normalized();
          double depth = -1e300;
          for (std::size_t j : covers) depth = std::max(depth, shape.radii[j] - (p - shape.centres[j]).norm());
          if (depth < needed) return false;
        }
  return true;
}

}  // namespace

std::vector<char> buried_spheres(const ClumpShape& shape, double margin, int cells) {
  const std::size_t n = shape.radii.size();
  if (shape.centres.size() != n) throw std::invalid_argument("clump shape: needs as many centres as radii");
  if (!(margin >= 0.0)) throw std::invalid_argument("buried spheres: margin must be >= 0");
  if (cells < 1) throw std::invalid_argument("buried spheres: cells must be >= 1");
  // Only spheres that overlap k can cover a point of its surface.
  std::vector<std::vector<std::size_t>> overlapping(n);
  for (std::size_t k = 0; k < n; ++k)
    for (std::size_t j = 0; j < n; ++j)
      if (j != k && (shape.centres[j] - shape.centres[k]).norm() < shape.radii[j] + shape.radii[k])
        overlapping[k].push_back(j);
  // Candidates: covered by all the others. Then bury them one by one, each only if it and every
  // sphere buried before it that it helped to cover stay covered by the spheres still kept.
  std::vector<char> buried(n, 0);
  auto covered_by_kept = [&](std::size_t k) {
    std::vector<std::size_t> kept;
    for (std::size_t j : overlapping[k])
      if (!buried[j]) kept.push_back(j);
    return covered(shape, k, kept, margin, cells);
  };
  for (std::size_t k = 0; k < n; ++k) {
    if (!covered(shape, k, overlapping[k], margin, cells)) continue;
    buried[k] = 1;
    bool fine = covered_by_kept(k);
    for (std::size_t j : overlapping[k])
      if (fine && buried[j]) fine = covered_by_kept(j);
    if (!fine) buried[k] = 0;
  }
  return buried;
}

ClumpShape without(const ClumpShape& shape, const std::vector<char>& drop) {
  ClumpShape out;
  for (std::size_t k = 0; k < shape.radii.size(); ++k)
    if (!drop.at(k)) {
      out.centres.push_back(shape.centres[k]);
      out.radii.push_back(shape.radii[k]);
    }
  return out;
}

}  // namespace calbench::dem::clump
