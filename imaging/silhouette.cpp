#include "imaging/silhouette.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include <opencv2/imgproc.hpp>

namespace calbench::imaging {

namespace {

std::string percent(double fraction) {
  std::ostringstream s;
  s.precision(3);
  s << 100.0 * fraction << "%";
  return s.str();
}

}  // namespace

Silhouette extract_silhouette(const cv::Mat& binary, const SilhouetteOptions& options, std::string_view where) {
  const std::string at(where);
  open_radius_spec.check(options.open_radius_px, at);
  min_area_spec.check(options.min_area_fraction, at);
  if (binary.empty() || binary.type() != CV_8UC1)
    throw std::invalid_argument(at + ": a silhouette must be a non-empty 8-bit single-channel image");
  cv::Mat cleaned = binary != 0;
  const int radius = static_cast<int>(std::lround(options.open_radius_px));
  if (radius > 0)
    cv::morphologyEx(cleaned, cleaned, cv::MORPH_OPEN,
                     cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * radius + 1, 2 * radius + 1)));

  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(cleaned, labels, stats, centroids, 8, CV_32S);
  int best = 0, best_area = 0;
  for (int i = 1; i < n; ++i)
    if (stats.at<int>(i, cv::CC_STAT_AREA) > best_area) {
      best_area = stats.at<int>(i, cv::CC_STAT_AREA);
      best = i;
    }
  const double frame = static_cast<double>(binary.total());
  if (best == 0)
    throw std::invalid_argument(at + ": no pile found (nothing was classified as pile; check --polarity and --threshold)");
  if (best_area < options.min_area_fraction * frame)
    throw std::invalid_argument(at + ": no pile found: the largest object covers " + percent(best_area / frame) +
                                " of the frame, at least " + percent(options.min_area_fraction) + " expected");

  // Holes: the outer contour of the object, drawn filled. Within its bounding box only, which for
  // a large photograph is much less than the frame.
  const cv::Rect box(stats.at<int>(best, cv::CC_STAT_LEFT), stats.at<int>(best, cv::CC_STAT_TOP),
                     stats.at<int>(best, cv::CC_STAT_WIDTH), stats.at<int>(best, cv::CC_STAT_HEIGHT));
  const cv::Mat object = labels(box) == best;
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(object, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE, box.tl());
  const auto largest = std::max_element(contours.begin(), contours.end(), [](const auto& a, const auto& b) {
    return std::fabs(cv::contourArea(a)) < std::fabs(cv::contourArea(b));
  });
  Silhouette s;
  s.contour = *largest;
  s.mask = cv::Mat::zeros(binary.size(), CV_8UC1);
  cv::drawContours(s.mask, std::vector<std::vector<cv::Point>>{s.contour}, 0, cv::Scalar(255), cv::FILLED, cv::LINE_8);

  const int last = binary.cols - 1;
  // A row spans the frame if it holds pile within a few pixels of both side edges: JPEG and blur
  // fray a strip's ends at the frame, and a frayed row must not end the strip early.
  const int fray = std::max(2, binary.cols / 200);
  const auto spans_frame = [&](int y) {
    const auto* row = s.mask.ptr<uchar>(y);
    return std::any_of(row, row + fray, [](uchar v) { return v != 0; }) &&
           std::any_of(row + last + 1 - fray, row + last + 1, [](uchar v) { return v != 0; });
  };
  s.apex_row = box.y;
  s.base_row = box.y + box.height - 1;
  // A strip under the pile: the lowest row that spans the frame, searched in the object's lower
  // half (its bottom rows may be ragged from blur or JPEG), and every spanning row above it.
  int strip = -1;
  for (int y = s.base_row; y >= box.y + box.height / 2; --y)
    if (spans_frame(y)) {
      strip = y;
      break;
    }
  if (strip >= 0) {
    int y = strip;
    while (y >= box.y && spans_frame(y)) --y;
    if (y < box.y)
      throw std::invalid_argument(at + ": no pile found: the object fills the frame from side to side at every row");
    s.base_row = y;
    s.base_strip = true;
  }
  if (s.apex_row == 0)
    throw std::invalid_argument(at + ": the pile touches the top edge of the frame, so its apex is cut off; "
                                     "frame the whole pile (or widen --roi)");
  const double height = s.base_row + 1 - s.apex_row;
  const int lowest_checked = s.base_row - static_cast<int>(std::floor(options.toe_fraction * height));
  for (int y = s.apex_row; y <= lowest_checked; ++y) {
    const char* side = s.mask.at<uchar>(y, 0) ? "left" : s.mask.at<uchar>(y, last) ? "right" : nullptr;
    if (!side) continue;
    std::ostringstream message;
    message << at << ": the pile touches the " << side << " edge of the frame at row " << y << ", "
            << percent((s.base_row + 1 - y) / height) << " of its height above the base line, where the " << side
            << " side would be fitted; frame the whole pile (or widen --roi)";
    throw std::invalid_argument(message.str());
  }
  return s;
}

HeightProfile column_heights(const Silhouette& silhouette) {
  const cv::Mat& mask = silhouette.mask;
  std::vector<int> top(mask.cols, -1);
  int remaining = mask.cols;
  for (int y = silhouette.apex_row; y <= silhouette.base_row && remaining > 0; ++y) {
    const auto* row = mask.ptr<uchar>(y);
    for (int x = 0; x < mask.cols; ++x)
      if (row[x] && top[x] < 0) {
        top[x] = y;
        --remaining;
      }
  }
  HeightProfile profile;
  for (int x = 0; x < mask.cols; ++x) {
    if (top[x] < 0) continue;
    profile.x.push_back(x + 0.5);
    profile.height.push_back(silhouette.base_row + 1 - top[x]);
  }
  return profile;
}

}  // namespace calbench::imaging
