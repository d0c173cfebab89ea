#include "imaging/lens.hpp"

#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>
#include <stdexcept>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <toml++/toml.h>

#include "imaging/image_file.hpp"

namespace calbench::imaging {

cv::Mat CameraModel::camera_matrix() const { return (cv::Mat_<double>(3, 3) << fx, 0, cx, 0, fy, cy, 0, 0, 1); }
cv::Mat CameraModel::distortion() const { return (cv::Mat_<double>(1, 5) << k1, k2, p1, p2, k3); }

cv::Size parse_pattern(const std::string& text, const std::string& where) {
  int columns = 0, rows = 0;
  char x = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &columns, &x, &rows, &extra) != 3 || (x != 'x' && x != 'X') ||
      columns < 3 || rows < 3)
    throw std::invalid_argument(where + " '" + text +
                                "': expected the inner corners as COLUMNSxROWS, each at least 3 (e.g. 9x6)");
  return {columns, rows};
}

CameraModel calibrate_camera(const std::vector<std::filesystem::path>& photos, cv::Size pattern, double square_mm,
                             std::vector<CalibrationView>* views) {
  if (!(square_mm > 0.0))
    throw std::invalid_argument("square size " + std::to_string(square_mm) + " mm: expected a positive length");
  std::vector<cv::Point3f> board;
  for (int r = 0; r < pattern.height; ++r)
    for (int c = 0; c < pattern.width; ++c)
      board.emplace_back(static_cast<float>(c * square_mm), static_cast<float>(r * square_mm), 0.0f);
  std::vector<std::vector<cv::Point3f>> object_points;
  std::vector<std::vector<cv::Point2f>> image_points;
  cv::Size size;
  for (const auto& photo : photos) {
    const cv::Mat image = read_image(photo);
    if (size.area() == 0) size = image.size();
    if (image.size() != size) {
      std::ostringstream message;
      message << "'" << photo.string() << "' is " << image.cols << " x " << image.rows << " px, the first photograph "
              << size.width << " x " << size.height << " px (expected photographs from one camera at one size)";
      throw std::invalid_argument(message.str());
    }
    cv::Mat gray;
    if (image.channels() == 1)
      gray = image;
    else
      cv::cvtColor(image, gray, image.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
    if (gray.depth() != CV_8U) gray.convertTo(gray, CV_8U, 1.0 / 257.0);
    std::vector<cv::Point2f> corners;
    const bool found = cv::findChessboardCorners(gray, pattern, corners,
                                                 cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE);
    CalibrationView view{photo.string(), found, {}};
    if (found) {
      cv::cornerSubPix(gray, corners, cv::Size(11, 11), cv::Size(-1, -1),
                       cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 100, 1e-4));
      object_points.push_back(board);
      image_points.push_back(corners);
    } else {
      view.reason = "the " + std::to_string(pattern.width) + "x" + std::to_string(pattern.height) +
                    " inner corners were not found";
    }
    if (views) views->push_back(view);
  }
  if (image_points.size() < 3)
    throw std::invalid_argument("the checkerboard was found in " + std::to_string(image_points.size()) + " of " +
                                std::to_string(photos.size()) +
                                " photographs, at least 3 expected (check --pattern: inner corners, not squares)");
  cv::Mat camera, distortion;
  std::vector<cv::Mat> rotations, translations;
  const double rms = cv::calibrateCamera(object_points, image_points, size, camera, distortion, rotations, translations);
  CameraModel m;
  m.image_size = size;
  m.fx = camera.at<double>(0, 0);
  m.fy = camera.at<double>(1, 1);
  m.cx = camera.at<double>(0, 2);
  m.cy = camera.at<double>(1, 2);
  m.k1 = distortion.at<double>(0);
  m.k2 = distortion.at<double>(1);
  m.p1 = distortion.at<double>(2);
  m.p2 = distortion.at<double>(3);
  m.k3 = distortion.at<double>(4);
  m.rms_px = rms;
  m.views = static_cast<int>(image_points.size());
  return m;
}

std::string camera_model_toml(const CameraModel& m) {
  std::ostringstream t;
  t.precision(12);
  t << "# Camera model for `calbench image --camera` (pinhole + Brown-Conrady distortion, OpenCV's order).\n"
    << "image_width_px = " << m.image_size.width << "\nimage_height_px = " << m.image_size.height << "\n"
    << "fx_px = " << m.fx << "\nfy_px = " << m.fy << "\ncx_px = " << m.cx << "\ncy_px = " << m.cy << "\n"
    << "k1 = " << m.k1 << "\nk2 = " << m.k2 << "\np1 = " << m.p1 << "\np2 = " << m.p2 << "\nk3 = " << m.k3 << "\n"
    << "rms_reprojection_px = " << m.rms_px << "\nviews = " << m.views << "\n";
  return t.str();
}

CameraModel read_camera_model(const std::filesystem::path& path) {
  const std::string at = "'" + path.string() + "'";
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw std::invalid_argument(at + ": no such camera file");
  toml::table t;
  try {
    t = toml::parse_file(path.string());
  } catch (const toml::parse_error& e) {
    std::ostringstream message;
    message << at << " is not valid TOML: " << e.description() << " (line " << e.source().begin.line << ")";
    throw std::invalid_argument(message.str());
  }
  static const std::set<std::string> keys = {"image_width_px", "image_height_px", "fx_px", "fy_px", "cx_px", "cy_px",
                                             "k1", "k2", "p1", "p2", "k3", "rms_reprojection_px", "views"};
  for (const auto& [key, value] : t)
    if (!keys.count(std::string(key.str())))
      throw std::invalid_argument(at + ": unknown key '" + std::string(key.str()) +
                                  "' (expected the keys `calbench image calibrate` writes)");
  const auto number = [&](const char* key, bool required) {
    const auto node = t[key];
    if (!node) {
      if (required) throw std::invalid_argument(at + ": the key '" + key + "' is missing");
      return 0.0;
    }
    const auto v = node.value<double>();
    if (!v || !std::isfinite(*v)) throw std::invalid_argument(at + ": '" + key + "' must be a number");
    return *v;
  };
  CameraModel m;
  m.image_size = {static_cast<int>(number("image_width_px", true)), static_cast<int>(number("image_height_px", true))};
  m.fx = number("fx_px", true);
  m.fy = number("fy_px", true);
  m.cx = number("cx_px", true);
  m.cy = number("cy_px", true);
  m.k1 = number("k1", true);
  m.k2 = number("k2", true);
  m.p1 = number("p1", false);
  m.p2 = number("p2", false);
  m.k3 = number("k3", false);
  m.rms_px = number("rms_reprojection_px", false);
  m.views = static_cast<int>(number("views", false));
  if (m.image_size.width <= 0 || m.image_size.height <= 0 || !(m.fx > 0) || !(m.fy > 0))
    throw std::invalid_argument(at + ": image size and focal lengths must be positive");
  return m;
}

cv::Mat undistort_image(const cv::Mat& image, const CameraModel& model, const std::string& where) {
  if (image.size() != model.image_size) {
    std::ostringstream message;
    message << where << ": the image is " << image.cols << " x " << image.rows << " px, the camera model's "
            << model.image_size.width << " x " << model.image_size.height
            << " px (expected photographs at the size of the checkerboard photographs)";
    throw std::invalid_argument(message.str());
  }
  cv::Mat map_x, map_y, out;
  cv::initUndistortRectifyMap(model.camera_matrix(), model.distortion(), cv::Mat(), model.camera_matrix(), image.size(),
                              CV_32FC1, map_x, map_y);
  cv::remap(image, out, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  return out;
}

}  // namespace calbench::imaging
