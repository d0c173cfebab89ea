#pragma once
// Random insertion of non-overlapping bodies in a region. Randomness is an argument: the caller
// passes the seed, so the same seed gives the same packing.
#include <cstdint>
#include <random>
#include <vector>

#include "dem/vector.hpp"

namespace calbench::dem::particles {

/// A box [lo, hi], or, when `cylinder_radius` > 0, the vertical cylinder of that radius around
/// the axis through `axis_point` (x, y) between lo.z and hi.z.
struct InsertionRegion {
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();
  double cylinder_radius = 0.0;  ///< [m]
  Vec3 axis_point = Vec3::Zero();
};

/// Radius law: base_radius times a scale drawn uniformly in [min_scale, max_scale] (the paper's
/// particle factory draws its scale uniformly in 0.5-1).
struct SizeDistribution {
  double base_radius;      ///< [m]
  double min_scale = 1.0;  ///< [1]
  double max_scale = 1.0;  ///< [1]
};

struct Placement {
  Vec3 position;
  double radius;           ///< [m] of the bounding sphere of the body
  double scale;            ///< [1] drawn from the size distribution
  Quaternion orientation;  ///< uniform random (Shoemake 1992)
};

/// Up to `count` placements whose bounding spheres (radius = scale * bounding_radius_at_scale_1)
/// overlap neither each other nor the `existing` spheres, each kept wholly inside the region.
/// Tries `attempts_per_body` random positions per body before giving up on it; returns fewer
/// than `count` when the region is full.
std::vector<Placement> random_placements(const InsertionRegion& region, const SizeDistribution& sizes,
                                         std::size_t count, std::uint64_t seed,
                                         const std::vector<Vec3>& existing_positions = {},
                                         const std::vector<double>& existing_radii = {},
                                         int attempts_per_body = 200);

/// Uniformly random rotation from three uniform numbers [Shoemake 1992, Graphics Gems III].
Quaternion random_orientation(std::mt19937_64& rng);

}  // namespace calbench::dem::particles
