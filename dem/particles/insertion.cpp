#include "dem/particles/insertion.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <unordered_map>

namespace calbench::dem::particles {
namespace {

// Hash grid of accepted spheres, cell = largest diameter, for the overlap test.
struct HashGrid {
  double cell;
  std::unordered_map<std::int64_t, std::vector<std::uint32_t>> cells;
  std::vector<Vec3> centres;
  std::vector<double> radii;

  static std::int64_t key(std::int64_t x, std::int64_t y, std::int64_t z) {
    return (x & 0x1FFFFF) | ((y & 0x1FFFFF) << 21) | ((z & 0x1FFFFF) << 42);
  }
  std::int64_t coordinate(double v) const { return static_cast<std::int64_t>(std::floor(v / cell)); }
  void add(const Vec3& x, double r) {
    cells[key(coordinate(x.x()), coordinate(x.y()), coordinate(x.z()))].push_back(
        static_cast<std::uint32_t>(centres.size()));
    centres.push_back(x);
    radii.push_back(r);
  }
  bool free(const Vec3& x, double r) const {
    const auto cx = coordinate(x.x()), cy = coordinate(x.y()), cz = coordinate(x.z());
    for (std::int64_t dz = -1; dz <= 1; ++dz)
      for (std::int64_t dy = -1; dy <= 1; ++dy)
        for (std::int64_t dx = -1; dx <= 1; ++dx) {
          const auto it = cells.find(key(cx + dx, cy + dy, cz + dz));
          if (it == cells.end()) continue;
          for (auto k : it->second) {
            const double reach = r + radii[k];
            if ((x - centres[k]).squaredNorm() < reach * reach) return false;
          }
        }
    return true;
  }
};

}  // namespace

Quaternion random_orientation(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const double u1 = uniform(rng), u2 = 2.0 * M_PI * uniform(rng), u3 = 2.0 * M_PI * uniform(rng);
  const double a = std::sqrt(1.0 - u1), b = std::sqrt(u1);
  return Quaternion(a * std::sin(u2), a * std::cos(u2), b * std::sin(u3), b * std::cos(u3)).normalized();
}

std::vector<Placement> random_placements(const InsertionRegion& region, const SizeDistribution& sizes,
                                         std::size_t count, std::uint64_t seed,
                                         const std::vector<Vec3>& existing_positions,
                                         const std::vector<double>& existing_radii, int attempts_per_body) {
  if (!(sizes.base_radius > 0) || !(sizes.min_scale > 0) || sizes.max_scale < sizes.min_scale)
    throw std::invalid_argument("insertion: base_radius " + std::to_string(sizes.base_radius) + " m and scales [" +
                                std::to_string(sizes.min_scale) + ", " + std::to_string(sizes.max_scale) +
                                "] must be positive and ordered");
  double largest = sizes.base_radius * sizes.max_scale;
  for (double r : existing_radii) largest = std::max(largest, r);
  HashGrid grid{2.0 * largest, {}, {}, {}};
  for (std::size_t k = 0; k < existing_positions.size(); ++k) grid.add(existing_positions[k], existing_radii[k]);

  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::vector<Placement> out;
  out.reserve(count);
  for (std::size_t n = 0; n < count; ++n) {
    const double scale = sizes.min_scale + (sizes.max_scale - sizes.min_scale) * uniform(rng);
    const double r = scale * sizes.base_radius;
    bool placed = false;
    for (int attempt = 0; attempt < attempts_per_body && !placed; ++attempt) {
      Vec3 x;
      x.z() = region.lo.z() + r + (region.hi.z() - region.lo.z() - 2 * r) * uniform(rng);
      if (region.cylinder_radius > 0) {
        const double reach = region.cylinder_radius - r;
        if (reach <= 0) break;
        const double rho = reach * std::sqrt(uniform(rng)), phi = 2.0 * M_PI * uniform(rng);
        x.x() = region.axis_point.x() + rho * std::cos(phi);
        x.y() = region.axis_point.y() + rho * std::sin(phi);
      } else {
        x.x() = region.lo.x() + r + (region.hi.x() - region.lo.x() - 2 * r) * uniform(rng);
        x.y() = region.lo.y() + r + (region.hi.y() - region.lo.y() - 2 * r) * uniform(rng);
      }
      if (!grid.free(x, r)) continue;
      grid.add(x, r);
      out.push_back({x, r, scale, random_orientation(rng)});
      placed = true;
    }
  }
  return out;
}

}  // namespace calbench::dem::particles
