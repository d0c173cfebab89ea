#pragma once
// Pictures of spheres as a camera far away sees them: an orthographic projection with a depth
// buffer and Lambert shading. The virtual repose test photographs its pile with it (the paper's
// views along +X and +Y, section 2.4.1) and the restitution test films its drop at 510 fps (2.3.3),
// so simulated piles and particles are measured by the same imaging code as photographs.
// Knows spheres as centres and radii only, not the DEM.
#include <array>
#include <vector>

#include <opencv2/core.hpp>

namespace calbench::imaging::render {

struct Sphere {
  std::array<double, 3> centre;  ///< [m]
  double radius;                 ///< [m]
};

/// An orthographic camera looking along `direction`, with +Z up in the picture (so `direction`
/// must not be vertical). Horizontal picture axis = direction x up: looking along +X the picture's
/// right is -Y, looking along +Y it is +X.
struct Camera {
  std::array<double, 3> direction{1.0, 0.0, 0.0};
  std::array<double, 3> look_at{0.0, 0.0, 0.0};  ///< [m] the point at the picture's centre
  double field_width = 0.3;                      ///< [m] width the picture spans
  int width_px = 1200, height_px = 600;
  int supersampling = 2;                         ///< rendered k x k larger, then area-averaged (edges)
};

struct Lighting {
  std::array<double, 3> toward_light{-0.4, -0.3, 0.85};  ///< direction to the light (normalised here)
  double ambient = 0.35;                                 ///< shade of a surface facing away from the light
  cv::Scalar particle_bgr{40, 60, 80};                   ///< fully lit particle colour (dark brown)
  cv::Scalar background_bgr{235, 235, 235};              ///< light background
};

/// A BGR picture of the spheres.
cv::Mat render(const std::vector<Sphere>& spheres, const Camera& camera, const Lighting& lighting = {});

/// Which pixels are covered by a sphere (255) or not (0), exactly (no shading, no supersampling):
/// the truth a rendered picture's binarisation can be checked against.
cv::Mat coverage(const std::vector<Sphere>& spheres, const Camera& camera);

/// Picture coordinates (x right, y down, pixels; pixel i spans [i, i+1)) of a point in space.
cv::Point2d project(const std::array<double, 3>& point, const Camera& camera);

}  // namespace calbench::imaging::render
