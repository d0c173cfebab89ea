#pragma once
// Mass, centre and inertia tensor of a rigid clump: the UNION of its (possibly overlapping)
// spheres at uniform density, not the sum of the spheres, which would count the overlaps twice.
#include <cstdint>
#include <vector>

#include "dem/vector.hpp"

namespace calbench::dem::clump {

struct ClumpShape {
  std::vector<Vec3> centres;   ///< [m] sphere centres in any frame
  std::vector<double> radii;   ///< [m]
};

struct MassProperties {
  double volume;            ///< [m^3] of the union
  double mass;              ///< [kg]
  Vec3 centre;              ///< [m] centre of mass, in the shape's frame
  Mat3 inertia;             ///< [kg m^2] about the centre, shape axes
  Vec3 principal_moments;   ///< [kg m^2] eigenvalues, ascending
  Mat3 principal_axes;      ///< columns: principal axes in shape axes (a proper rotation)
};

/// Overlapping spheres: columns along z on an (x, y) grid of `cells_per_diameter` cells across
/// the smallest diameter; in each column the union of the chords is exact and integrated exactly
/// in z, so only x and y carry the midpoint-rule error. With the default 200 the volume and the
/// moments of an overlapping dumbbell are within 2e-4 of the exact values
/// (tests/dem/test_clump.cpp). Non-overlapping spheres are computed exactly.
MassProperties mass_properties(const ClumpShape& shape, double density, int cells_per_diameter = 200);

/// Exact volume and centroid of the union of two overlapping spheres (lens subtracted), for
/// tests and for the common two-sphere clump.
double two_sphere_union_volume(double r1, double r2, double distance);

}  // namespace calbench::dem::clump
