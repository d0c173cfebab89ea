#include "imaging/silhouette.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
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

// The binary image opened by a disc of `open_radius_px` (`cleaned`), its 8-connected components
// (`labels`, `stats`, `n` with the background) and the largest one's label (0: none) and area.
static int largest_component(const cv::Mat& binary, double open_radius_px, cv::Mat& cleaned, cv::Mat& labels,
                             cv::Mat& stats, int& n, int& best_area) {
  cleaned = binary != 0;
  const int radius = static_cast<int>(std::lround(open_radius_px));
  if (radius > 0)
    cv::morphologyEx(cleaned, cleaned, cv::MORPH_OPEN,
                     cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * radius + 1, 2 * radius + 1)));
  cv::Mat centroids;
  n = cv::connectedComponentsWithStats(cleaned, labels, stats, centroids, 8, CV_32S);
  int best = 0;
  best_area = 0;
  for (int i = 1; i < n; ++i)
    if (stats.at<int>(i, cv::CC_STAT_AREA) > best_area) {
      best_area = stats.at<int>(i, cv::CC_STAT_AREA);
      best = i;
    }
  return best;
}

Silhouette extract_silhouette(const cv::Mat& binary, const SilhouetteOptions& options, std::string_view where) {
  const std::string at(where);
  open_radius_spec.check(options.open_radius_px, at);
  min_area_spec.check(options.min_area_fraction, at);
  if (binary.empty() || binary.type() != CV_8UC1)
    throw std::invalid_argument(at + ": a silhouette must be a non-empty 8-bit single-channel image");
  cv::Mat cleaned, labels, stats;
  int n = 0, best_area = 0;
  const int best = largest_component(binary, options.open_radius_px, cleaned, labels, stats, n, best_area);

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
  Silhouette s;
  s.excluded = cv::Mat::zeros(binary.size(), CV_8UC1);
  const cv::Mat object = labels(box) == best;
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(object, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE, box.tl());
  const auto largest = std::max_element(contours.begin(), contours.end(), [](const auto& a, const auto& b) {
    return std::fabs(cv::contourArea(a)) < std::fabs(cv::contourArea(b));
  });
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
    // Above the strip the pile is the largest connected part; anything else there (a tripod leg
    // standing on the plate, a particle that rolled off) is joined to it only through the strip.
    cv::Mat parts, part_stats, part_centroids;
    const cv::Mat above = s.mask.rowRange(0, s.base_row + 1);
    const int m = cv::connectedComponentsWithStats(above, parts, part_stats, part_centroids, 8, CV_32S);
    if (m > 2) {
      int keep = 0, keep_area = 0;
      for (int i = 1; i < m; ++i)
        if (part_stats.at<int>(i, cv::CC_STAT_AREA) > keep_area) {
          keep_area = part_stats.at<int>(i, cv::CC_STAT_AREA);
          keep = i;
        }
      const cv::Mat others = (above != 0) & (parts != keep);
      s.excluded.rowRange(0, s.base_row + 1).setTo(255, others);
      for (int i = 1; i < m; ++i)
        s.excluded_pieces += i != keep;
      s.mask.rowRange(0, s.base_row + 1).setTo(0, others);
      s.apex_row = part_stats.at<int>(keep, cv::CC_STAT_TOP);
      std::vector<std::vector<cv::Point>> kept;
      cv::findContours(s.mask, kept, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
      if (!kept.empty())
        s.contour = *std::max_element(kept.begin(), kept.end(), [](const auto& a, const auto& b) {
          return std::fabs(cv::contourArea(a)) < std::fabs(cv::contourArea(b));
        });
    }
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

BaseLine find_base_line(const cv::Mat& binary, const SilhouetteOptions& options) {
  BaseLine base;
  if (binary.empty() || binary.type() != CV_8UC1) return base;
  cv::Mat cleaned, labels, stats;
  int n = 0, best_area = 0;
  const int best = largest_component(binary, options.open_radius_px, cleaned, labels, stats, n, best_area);
  if (best == 0) return base;
  const cv::Rect box(stats.at<int>(best, cv::CC_STAT_LEFT), stats.at<int>(best, cv::CC_STAT_TOP),
                     stats.at<int>(best, cv::CC_STAT_WIDTH), stats.at<int>(best, cv::CC_STAT_HEIGHT));
  // The object with its holes filled, so that a gap inside the pile does not end a column's run.
  cv::Mat object = cv::Mat::zeros(binary.size(), CV_8UC1);
  {
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(labels == best, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
    cv::drawContours(object, contours, -1, cv::Scalar(255), cv::FILLED, cv::LINE_8);
  }
  const int last = binary.cols - 1;
  const int fray = std::max(2, binary.cols / 200);
  // A strip: the object reaches both side edges in the lower half of its box.
  const cv::Rect lower(0, box.y + box.height / 2, binary.cols, box.y + box.height - (box.y + box.height / 2));
  base.strip = cv::countNonZero(object(lower).colRange(0, fray)) > 0 &&
               cv::countNonZero(object(lower).colRange(last + 1 - fray, last + 1)) > 0;
  std::vector<double> xs, ys, top_ys;
  int at_frame_bottom = 0;
  for (int x = 0; x < binary.cols; ++x) {
    int bottom = -1;
    for (int y = box.y + box.height - 1; y >= box.y; --y)
      if (object.at<uchar>(y, x)) {
        bottom = y;
        break;
      }
    if (bottom < 0) continue;
    at_frame_bottom += bottom == binary.rows - 1;
    int top = bottom;
    while (top > box.y && object.at<uchar>(top - 1, x)) --top;
    xs.push_back(x + 0.5);
    ys.push_back(bottom + 1.0);
    top_ys.push_back(top);
  }
  // A strip's lower edge, where it is in the frame, is parallel to its top and nothing lies on it;
  // a strip that runs out of the frame at the bottom is read on its top edge beside the pile.
  base.strip_top_edge = base.strip && at_frame_bottom > 0.1 * static_cast<double>(xs.size());
  if (base.strip_top_edge) ys = top_ys;
  if (xs.size() < 20 || xs.back() - xs.front() < 0.2 * binary.cols) return base;
  // A first line: the lower envelope. Nearly everything that disturbs an edge point (the pile
  // standing on a strip, particles lying on it, a gap inside the pile, a bite out of the toe) moves
  // it up, so the base line is the densest line with few points below it. For each slope within
  // +-10 deg (0.05 deg steps), with offsets c = y - slope x sorted from the lowest point up, each
  // window [c_k - 4 px, c_k] with at most 10% of the points below it (something reaching lower
  // than the base, such as a tripod leg crossing the plate, may hold those; 1% on a strip's top
  // edge) is counted, and the slope and window with the most points win.
  double slope = 0.0, intercept = 0.0;
  {
    std::size_t best_count = 0;
    std::vector<double> offsets(xs.size());
    // A strip's top edge beside the pile is short and crowded by particles: nothing may lie below
    // it but stray pixels (1%). A lower edge has nothing on it, but may be crossed by something
    // reaching lower (10%).
    const std::size_t below = base.strip_top_edge ? xs.size() / 100 : xs.size() / 10;
    for (int step = -200; step <= 200; ++step) {
      const double s_try = std::tan(step * 0.05 * 3.14159265358979323846 / 180.0);
      for (std::size_t i = 0; i < xs.size(); ++i) offsets[i] = ys[i] - s_try * xs[i];
      std::sort(offsets.begin(), offsets.end(), std::greater<>());
      for (std::size_t k = 0; k <= below && k < offsets.size(); ++k) {
        const double c = offsets[k];
        // Points with offset in [c - 4, c]: from k to the first below c - 4 (sorted descending).
        const auto end = std::lower_bound(offsets.begin() + static_cast<std::ptrdiff_t>(k), offsets.end(), c - 4.0,
                                          std::greater<>());
        const auto count = static_cast<std::size_t>(end - (offsets.begin() + static_cast<std::ptrdiff_t>(k)));
        if (count > best_count) {
          best_count = count;
          slope = s_try;
          intercept = c - 2.0;
        }
      }
    }
  }
  const double tolerance = 1.5;
  std::size_t kept = 0;
  for (int iteration = 0; iteration < 3; ++iteration) {
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    kept = 0;
    for (std::size_t i = 0; i < xs.size(); ++i) {
      if (std::fabs(ys[i] - (intercept + slope * xs[i])) > tolerance) continue;
      sx += xs[i];
      sy += ys[i];
      ++kept;
    }
    if (kept < 20) return base;
    const double mx = sx / kept, my = sy / kept;
    for (std::size_t i = 0; i < xs.size(); ++i) {
      if (std::fabs(ys[i] - (intercept + slope * xs[i])) > tolerance) continue;
      sxx += (xs[i] - mx) * (xs[i] - mx);
      sxy += (xs[i] - mx) * (ys[i] - my);
    }
    if (!(sxx > 0.0)) return base;
    slope = sxy / sxx;
    intercept = my - slope * mx;
  }
  base.found = true;
  base.slope = slope;
  base.intercept = intercept;
  base.roll_deg = std::atan(-slope) * 180.0 / 3.14159265358979323846;
  base.points = kept;
  return base;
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
