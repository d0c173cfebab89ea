#pragma once
// A cone of small spheres for the repose tests: apex height `height` above the base z = `base`, side
// at `angle_deg`, axis at (cx, cy); rings of spheres whose tops lie on the cone surface, so its outer
// surface has exactly that slope.
#include <algorithm>
#include <cmath>
#include <vector>

#include "imaging/render/orthographic.hpp"

namespace calbench::test {

inline std::vector<imaging::render::Sphere> repose_cone(double angle_deg, double height, double sphere_radius,
                                                        double cx = 0.0, double cy = 0.0, double base = 0.0) {
  std::vector<imaging::render::Sphere> spheres;
  const double slope = std::tan(angle_deg * M_PI / 180.0), base_radius = height / slope;
  for (double r = 0.0; r <= base_radius; r += sphere_radius) {
    const int around = std::max(1, static_cast<int>(std::ceil(2.0 * M_PI * r / sphere_radius)));
    for (int k = 0; k < around; ++k) {
      const double phi = 2.0 * M_PI * k / around;
      spheres.push_back({{cx + r * std::cos(phi), cy + r * std::sin(phi), base + height - slope * r - sphere_radius},
                         sphere_radius});
    }
  }
  return spheres;
}

}  // namespace calbench::test
