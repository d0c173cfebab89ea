#pragma once
// Lens correction: a camera model (pinhole and Brown-Conrady distortion k1, k2, p1, p2, k3, as
// OpenCV's calibrateCamera estimates it) from photographs of a checkerboard, stored as TOML, and
// applied to a pile photograph before it is measured. A phone or DSLR lens bends straight lines by
// up to a few percent towards the frame's edges, which tilts a pile's sides by tenths of a degree to
// degrees; the fit assumes straight sides.
//
//   calibrate: findChessboardCorners, cornerSubPix (11 x 11 window), calibrateCamera; the RMS
//   reprojection error [px] says how well the model fits the corners.
//   undistort: initUndistortRectifyMap with the same camera matrix (no rescaling), remap
//   (bilinear), the frame's edge replicated where the undistorted view reaches past the photograph.
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace calbench::imaging {

struct CameraModel {
  cv::Size image_size;              ///< [px] the photographs' size; the model applies to that size only
  double fx = 0, fy = 0, cx = 0, cy = 0;  ///< [px] camera matrix
  double k1 = 0, k2 = 0, p1 = 0, p2 = 0, k3 = 0;  ///< distortion coefficients (OpenCV's order)
  double rms_px = 0;                ///< [px] RMS reprojection error of the calibration
  int views = 0;                    ///< photographs the pattern was found in
  cv::Mat camera_matrix() const;    ///< 3 x 3, CV_64F
  cv::Mat distortion() const;       ///< 1 x 5, CV_64F
};

struct CalibrationView {
  std::string file;
  bool found = false;
  std::string reason;  ///< why the pattern was not found (found false)
};

/// Calibrates from checkerboard photographs with `pattern` inner corners (columns x rows, e.g.
/// 9 x 6) of `square_mm` squares. Photographs in which the pattern is not found are listed in
/// `views` with the reason and skipped. Throws std::invalid_argument naming the file for an image
/// that cannot be read or differs in size from the first, and if fewer than 3 views were usable.
CameraModel calibrate_camera(const std::vector<std::filesystem::path>& photos, cv::Size pattern, double square_mm,
                             std::vector<CalibrationView>* views = nullptr);

/// "9x6" as a pattern of inner corners; throws std::invalid_argument naming `where` and the text.
cv::Size parse_pattern(const std::string& text, const std::string& where);

/// The TOML text of a model, and the model from such text; read_camera_model throws
/// std::invalid_argument naming the file, the key and what was expected for a missing, unknown or
/// out-of-range key.
std::string camera_model_toml(const CameraModel& model);
CameraModel read_camera_model(const std::filesystem::path& path);

/// `image` with the lens distortion removed. Throws std::invalid_argument naming `where` if the
/// image's size is not the model's.
cv::Mat undistort_image(const cv::Mat& image, const CameraModel& model, const std::string& where);

}  // namespace calbench::imaging
