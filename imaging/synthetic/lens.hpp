#pragma once
// Synthetic lens distortion and checkerboard photographs, for testing lens correction against a
// known camera model: what a lens does to a pile photograph, and the calibration photographs the
// same lens would take.
#include <opencv2/core.hpp>

#include "imaging/lens.hpp"

namespace calbench::imaging::synthetic {

/// The photograph `ideal` (taken through a distortion-free lens with the model's camera matrix)
/// as the model's lens would record it: each recorded pixel shows the ideal image at the
/// undistorted position of its centre (cv::undistortPoints, iterated to 1e-9), bilinear, edges
/// replicated. The model's image size must be the image's.
cv::Mat distort_image(const cv::Mat& ideal, const CameraModel& lens);

/// A checkerboard of `inner` inner corners (columns x rows) of `square_mm` squares, with a white
/// margin of one square, photographed by the model's camera from the pose (rotation vector
/// `rvec`, translation `tvec_mm` of the board's centre in camera coordinates) on a gray
/// background, through the model's lens (distort_image). 8-bit BGR.
cv::Mat checkerboard_photo(const CameraModel& lens, cv::Size inner, double square_mm, const cv::Vec3d& rvec,
                           const cv::Vec3d& tvec_mm);

}  // namespace calbench::imaging::synthetic
