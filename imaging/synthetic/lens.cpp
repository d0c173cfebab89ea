#include "imaging/synthetic/lens.hpp"

#include <stdexcept>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace calbench::imaging::synthetic {

cv::Mat distort_image(const cv::Mat& ideal, const CameraModel& lens) {
  if (ideal.size() != lens.image_size) throw std::invalid_argument("distort_image: image and model differ in size");
  std::vector<cv::Point2f> recorded;
  recorded.reserve(ideal.total());
  for (int y = 0; y < ideal.rows; ++y)
    for (int x = 0; x < ideal.cols; ++x) recorded.emplace_back(static_cast<float>(x), static_cast<float>(y));
  std::vector<cv::Point2f> source;
  cv::undistortPoints(recorded, source, lens.camera_matrix(), lens.distortion(), cv::noArray(), lens.camera_matrix(),
                      cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-9));
  cv::Mat map_x(ideal.size(), CV_32FC1), map_y(ideal.size(), CV_32FC1);
  for (int y = 0, i = 0; y < ideal.rows; ++y)
    for (int x = 0; x < ideal.cols; ++x, ++i) {
      map_x.at<float>(y, x) = source[i].x;
      map_y.at<float>(y, x) = source[i].y;
    }
  cv::Mat out;
  cv::remap(ideal, out, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  return out;
}

cv::Mat checkerboard_photo(const CameraModel& lens, cv::Size inner, double square_mm, const cv::Vec3d& rvec,
                           const cv::Vec3d& tvec_mm) {
  // The board as a texture at 8 px per mm: (inner + 1) squares and a margin of one square.
  const double px_per_mm = 8.0;
  const int squares_x = inner.width + 1, squares_y = inner.height + 1;
  const double width_mm = (squares_x + 2) * square_mm, height_mm = (squares_y + 2) * square_mm;
  cv::Mat texture(static_cast<int>(height_mm * px_per_mm), static_cast<int>(width_mm * px_per_mm), CV_8UC1,
                  cv::Scalar(245));
  const int side = static_cast<int>(square_mm * px_per_mm);
  for (int r = 0; r < squares_y; ++r)
    for (int c = 0; c < squares_x; ++c)
      if ((r + c) % 2 == 0)
        texture(cv::Rect((c + 1) * side, (r + 1) * side, side, side)).setTo(20);
  // Texture pixel -> board mm (origin at the board's centre) -> camera -> ideal image.
  cv::Matx33d rotation;
  cv::Rodrigues(rvec, rotation);
  const cv::Matx33d k(lens.fx, 0, lens.cx, 0, lens.fy, lens.cy, 0, 0, 1);
  const cv::Matx33d to_mm(1.0 / px_per_mm, 0, -0.5 * width_mm, 0, 1.0 / px_per_mm, -0.5 * height_mm, 0, 0, 1);
  const cv::Matx33d plane(rotation(0, 0), rotation(0, 1), tvec_mm[0], rotation(1, 0), rotation(1, 1), tvec_mm[1],
                          rotation(2, 0), rotation(2, 1), tvec_mm[2]);
  const cv::Matx33d h = k * plane * to_mm;
  cv::Mat blurred, ideal;
  cv::GaussianBlur(texture, blurred, cv::Size(0, 0), 2.0);  // against aliasing when the board is reduced
  cv::warpPerspective(blurred, ideal, cv::Mat(h), lens.image_size, cv::INTER_LINEAR, cv::BORDER_CONSTANT,
                      cv::Scalar(120));
  cv::Mat bgr;
  cv::cvtColor(distort_image(ideal, lens), bgr, cv::COLOR_GRAY2BGR);
  return bgr;
}

}  // namespace calbench::imaging::synthetic
