#pragma once
// Where a particle is in one frame of a high-speed film: threshold, keep the largest object,
// take the centroid of its area. Written for the restitution drop test (paper section 2.3.3, the
// particle filmed at 510 fps, section 2.3.2), rendered or real footage alike.
//
// The centroid is the first moment of the binary object, (m10 / m00, m01 / m00). Binary moments,
// not gray-weighted ones, because the shading of a lit particle is not symmetric: weighting by
// darkness pulls the centroid to the shadowed side, whereas the silhouette of a centrally symmetric
// body (a cylinder, a sphere, the stalk clumps) is centrally symmetric about the projection of its
// centre in an orthographic view, whatever its orientation. So the silhouette centroid is the
// projected centre of mass, up to the pixel quantisation of the edge (sd about 0.05 px for a disc
// 25 px across, less for larger objects) and any asymmetry of the real body. Shading still enters
// through the antialiased edge: the lit side's edge pixels are lighter, so a threshold between
// particle and backdrop erodes that side and the centroid moves 0.1-0.2 px towards the shadow
// (tests/imaging/test_track.cpp), nearly the same in every frame, so velocities hardly see it.
#include <opencv2/core.hpp>

#include "imaging/preprocess.hpp"
#include "imaging/threshold.hpp"

namespace calbench::imaging::track {

inline constexpr ParameterSpec min_area_spec{
    "min_area_px", "px", 20.0, 1.0, 1e8, "least area of the object for a frame to count as showing the particle"};

struct CentroidOptions {
  Polarity object = Polarity::dark;   ///< the particle against the backdrop (dark on light by default)
  Threshold threshold{};              ///< Otsu by default
  double min_area_px = min_area_spec.default_value;
};

/// The particle in one frame, in that frame's pixels (x right, y down; pixel (i, j) spans
/// [i, i+1) x [j, j+1), so a centroid is in the same convention as render::project()).
struct Blob {
  bool found = false;
  cv::Point2d centroid{0.0, 0.0};  ///< [px]
  double area_px = 0.0;            ///< [px^2] pixels of the object
  cv::Rect box;                    ///< bounding box
  bool touches_edge = false;       ///< cut by the frame border: its centroid is not the particle's
  double threshold_gray = 0.0;     ///< the gray level used
  /// Direction of the object's major axis from the second central moments of its silhouette,
  /// theta = 1/2 atan2(2 mu11, mu20 - mu02) [Hu 1962], turned into the picture with y up: the
  /// angle from picture right towards picture up, in (-pi/2, pi/2] (an axis has no sense).
  double orientation_rad = 0.0;    ///< [rad]
  /// sqrt(lambda_major / lambda_minor) of those moments: 1 for a disc (orientation undefined),
  /// about l / d for a stalk seen side-on (2 for the 20 x 10 mm stalk's rectangle).
  double elongation = 1.0;         ///< [1]
};
// Hu 1962: M.-K. Hu, Visual pattern recognition by moment invariants, IRE Trans. Inf. Theory 8 (1962) 179-187.

/// Finds the largest object of the given polarity in `frame` (8-bit, 1 or 3 channels). Returns
/// found = false when it is smaller than min_area_px (or the frame is uniform). Throws
/// std::invalid_argument if the polarity is `automatic` (a film's polarity is known; deciding per
/// frame could flip it on a frame where the particle is out of view).
Blob find_centroid(const cv::Mat& frame, const CentroidOptions& options = {});

}  // namespace calbench::imaging::track
