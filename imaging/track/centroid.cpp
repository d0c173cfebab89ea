#include "imaging/track/centroid.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

namespace calbench::imaging::track {
namespace {

// Otsu splits any histogram in two, sensor noise included: a frame without the particle must not
// yield an "object". Below this spread of gray levels a frame is taken as empty. Sensor noise of a
// few gray levels spans ~20; a dark particle on a light backdrop spans well over 100.
constexpr double min_contrast_gray = 40.0;

}  // namespace

Blob find_centroid(const cv::Mat& frame, const CentroidOptions& options) {
  if (options.object == Polarity::automatic)
    throw std::invalid_argument("track: the particle's polarity must be dark or light, not auto");
  min_area_spec.check(options.min_area_px, "track");
  if (frame.empty() || frame.depth() != CV_8U) throw std::invalid_argument("track: a frame must be a non-empty 8-bit image");
  const cv::Mat gray = frame.channels() == 1 ? frame : to_grayscale(frame);
  Blob blob;
  double lowest = 0, highest = 0;
  cv::minMaxLoc(gray, &lowest, &highest);
  if (highest - lowest < min_contrast_gray) return blob;

  const cv::Mat binary = binarise(gray, options.object, options.threshold, &blob.threshold_gray);
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(binary, labels, stats, centroids, 8, CV_32S);
  int best = 0;
  for (int i = 1; i < n; ++i)
    if (best == 0 || stats.at<int>(i, cv::CC_STAT_AREA) > stats.at<int>(best, cv::CC_STAT_AREA)) best = i;
  if (best == 0 || stats.at<int>(best, cv::CC_STAT_AREA) < options.min_area_px) return blob;

  blob.box = cv::Rect(stats.at<int>(best, cv::CC_STAT_LEFT), stats.at<int>(best, cv::CC_STAT_TOP),
                      stats.at<int>(best, cv::CC_STAT_WIDTH), stats.at<int>(best, cv::CC_STAT_HEIGHT));
  // Moments of that object alone (other specks excluded), summed over its box only.
  const cv::Mat object = labels(blob.box) == best;
  const cv::Moments m = cv::moments(object, true);
  blob.found = true;
  blob.area_px = m.m00;
  // cv::moments counts pixel (i, j) at its index; its centre is at i + 0.5 in our convention.
  blob.centroid = {blob.box.x + m.m10 / m.m00 + 0.5, blob.box.y + m.m01 / m.m00 + 0.5};
  // Image rows grow downwards: the angle from x towards y-down, negated, is the angle towards up.
  const double mu20 = m.mu20, mu02 = m.mu02, mu11 = m.mu11;
  blob.orientation_rad = -0.5 * std::atan2(2.0 * mu11, mu20 - mu02);
  if (blob.orientation_rad <= -0.5 * M_PI) blob.orientation_rad += M_PI;
  const double spread = std::sqrt(4.0 * mu11 * mu11 + (mu20 - mu02) * (mu20 - mu02));
  const double major = 0.5 * (mu20 + mu02 + spread), minor = 0.5 * (mu20 + mu02 - spread);
  blob.elongation = minor > 0.0 ? std::sqrt(major / minor) : std::numeric_limits<double>::infinity();
  blob.touches_edge = blob.box.x == 0 || blob.box.y == 0 || blob.box.br().x == gray.cols || blob.box.br().y == gray.rows;
  return blob;
}

}  // namespace calbench::imaging::track
