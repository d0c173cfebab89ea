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

/// Overlapping spheres: midpoint rule on a regular grid with `cells_per_diameter` cells across the
/// smallest diameter (each cell counts fully when its centre lies in some sphere). With the
/// default 100 the volume and the moments are within 0.1% of the exact values for an
/// overlapping dumbbell (tests/dem/test_clump.cpp); the error falls roughly as h^2 because the
/// boundary errors of neighbouring cells largely cancel. Non-overlapping spheres are exact.
MassProperties mass_properties(const ClumpShape& shape, double density, int cells_per_diameter = 100);

/// Exact volume and centroid of the union of two overlapping spheres (lens subtracted), for
/// tests and for the common two-sphere clump.
double two_sphere_union_volume(double r1, double r2, double distance);

}  // namespace calbench::dem::clump
