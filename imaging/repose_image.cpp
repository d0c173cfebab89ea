#include "imaging/repose_image.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

#include "imaging/image_file.hpp"

namespace calbench::imaging {

void ReposeImageOptions::validate(std::string_view where) const {
  working_max_spec.check(working_max_px, where);
  denoise_sigma_spec.check(denoise_sigma_px, where);
  adaptive_contrast_spec.check(adaptive_contrast_gray, where);
  open_radius_spec.check(open_radius_px, where);
  min_area_spec.check(min_area_fraction, where);
  band.validate(where);
  if (roi && (roi->x < 0 || roi->y < 0 || roi->width <= 0 || roi->height <= 0))
    throw std::invalid_argument(std::string(where) + ": roi must have x, y >= 0 and a positive width and height");
}

cv::Rect parse_roi(std::string_view text, std::string_view where) {
  const auto fail = [&](const std::string& why) {
    return std::invalid_argument(std::string(where) + ": roi = '" + std::string(text) + "' " + why +
                                 " (expected x,y,w,h in pixels: x, y >= 0, w, h > 0)");
  };
  int values[4] = {0, 0, 0, 0};
  const char* p = text.data();
  const char* end = text.data() + text.size();
  for (int i = 0; i < 4; ++i) {
    const auto [next, error] = std::from_chars(p, end, values[i]);
    if (error != std::errc() || next == p) throw fail("has a value that is not a whole number");
    p = next;
    if (i < 3) {
      if (p == end || *p != ',') throw fail("does not have four comma-separated values");
      ++p;
    }
  }
  if (p != end) throw fail("has text after the fourth value");
  if (values[0] < 0 || values[1] < 0 || values[2] <= 0 || values[3] <= 0) throw fail("is out of range");
  return {values[0], values[1], values[2], values[3]};
}

double parse_scale(double length_mm, std::string_view points, std::string_view where) {
  const auto fail = [&](const std::string& why) {
    return std::invalid_argument(std::string(where) + ": scale points '" + std::string(points) + "' " + why +
                                 " (expected x1,y1,x2,y2 in pixels, two distinct points a known length apart)");
  };
  if (!(length_mm > 0.0) || !std::isfinite(length_mm))
    throw std::invalid_argument(std::string(where) + ": scale length " + std::to_string(length_mm) +
                                " mm: expected a positive length");
  double v[4] = {0, 0, 0, 0};
  const std::string text(points);
  const char* p = text.c_str();
  for (int i = 0; i < 4; ++i) {
    char* next = nullptr;
    v[i] = std::strtod(p, &next);
    if (next == p || !std::isfinite(v[i])) throw fail("has a value that is not a number");
    p = next;
    if (i < 3) {
      if (*p != ',') throw fail("does not have four comma-separated values");
      ++p;
    }
  }
  if (*p != '\0') throw fail("has text after the fourth value");
  const double d = std::hypot(v[2] - v[0], v[3] - v[1]);
  if (!(d > 0.0)) throw fail("are one point");
  return length_mm / d;
}

std::vector<std::pair<std::string, cv::Mat>> ReposeImageStages::named() const {
  std::vector<std::pair<std::string, cv::Mat>> out;
  const std::pair<const char*, const cv::Mat*> all[] = {{"a_preprocessed", &preprocessed}, {"b_grayscale", &grayscale},
                                                        {"c_binarised", &binarised},       {"d_filled", &filled},
                                                        {"e_boundary", &boundary},         {"f_fit", &fit}};
  for (const auto& [name, image] : all)
    if (!image->empty()) out.emplace_back(name, *image);
  return out;
}

std::vector<std::filesystem::path> write_stages(const ReposeImageStages& stages, const std::filesystem::path& dir,
                                                const std::string& stem) {
  std::vector<std::filesystem::path> written;
  for (const auto& [name, image] : stages.named()) {
    const auto path = dir / (stem + "." + name + ".png");
    write_image_atomically(path, image);
    written.push_back(path);
  }
  return written;
}

cv::Mat stage_thumbnail(const ReposeImageStages& stages, int width_px) {
  const auto named = stages.named();
  if (named.empty() || width_px <= 0) return {};
  const cv::Mat& last = named.back().second;
  cv::Mat small;
  const double scale = static_cast<double>(width_px) / last.cols;
  cv::resize(last, small, cv::Size(width_px, std::max(1, static_cast<int>(std::lround(last.rows * scale)))), 0, 0,
             scale < 1.0 ? cv::INTER_AREA : cv::INTER_LINEAR);
  if (small.channels() == 1) cv::cvtColor(small, small, cv::COLOR_GRAY2BGR);
  return small;
}

namespace {

// Where the working image sits in the original one: original = origin + working / scale.
struct Frame {
  cv::Point origin{0, 0};
  double scale_x = 1.0, scale_y = 1.0;
  cv::Point2d to_working(double x, double y) const { return {(x - origin.x) * scale_x, (y - origin.y) * scale_y}; }
};

std::string degrees(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.2f deg", value);
  return buffer;
}

cv::Mat as_bgr(const cv::Mat& image) {
  cv::Mat out;
  if (image.channels() == 1)
    cv::cvtColor(image, out, cv::COLOR_GRAY2BGR);
  else if (image.channels() == 4)
    cv::cvtColor(image, out, cv::COLOR_BGRA2BGR);
  else
    out = image.clone();
  return out;
}

// The two fitted lines, from the base line to the apex height, drawn on `canvas` (working scale).
void draw_lines(cv::Mat& canvas, const ReposeImageResult& r, const Frame& frame) {
  const int thickness = std::max(2, canvas.cols / 400);
  const double font = std::max(0.5, canvas.cols / 1200.0);
  const auto line_end = [&](const SideFit& side, double h) {
    const double x = (h - side.line.intercept) / side.line.slope;
    return frame.to_working(x, r.base_y_px - h);
  };
  const cv::Scalar left_colour(0, 0, 255), right_colour(0, 200, 0), base_colour(255, 0, 0);
  cv::line(canvas, line_end(r.left, 0.0), line_end(r.left, r.height_px), left_colour, thickness, cv::LINE_AA);
  cv::line(canvas, line_end(r.right, 0.0), line_end(r.right, r.height_px), right_colour, thickness, cv::LINE_AA);
  const double base_y = frame.to_working(0.0, r.base_y_px).y;
  cv::line(canvas, cv::Point2d(0, base_y), cv::Point2d(canvas.cols - 1, base_y), base_colour, std::max(1, thickness / 2));
  const int text_y = static_cast<int>(30 * font) + 4;
  cv::putText(canvas, "left " + degrees(r.left.angle_deg), cv::Point(8, text_y), cv::FONT_HERSHEY_SIMPLEX, font,
              left_colour, thickness);
  int baseline = 0;
  const std::string right_text = "right " + degrees(r.right.angle_deg);
  const cv::Size size = cv::getTextSize(right_text, cv::FONT_HERSHEY_SIMPLEX, font, thickness, &baseline);
  cv::putText(canvas, right_text, cv::Point(canvas.cols - size.width - 8, text_y), cv::FONT_HERSHEY_SIMPLEX, font,
              right_colour, thickness);
}

// Toe strays: a stalk lying on a side at its toe raises the profile above the side's line over a
// stretch that starts at the toe. For each side, the profile points in the fitted x band are
// taken from the toe towards the apex, and a reference line is fitted to the upper 60% of them
// (which a stray at the toe does not reach). An excursion is a run of consecutive points whose
// residual from that line, smoothed over 15 points (so that a dip of the rough surface under the
// stalk does not split it), is positive. One that begins in the lowest 40% of the band and rises
// more than max(4 x 1.4826 x median |residual| of the upper part, 2% of the pile height) is a
// stray: all its points, and the points beyond it towards the toe that lie above the line (its
// foot, below the band), are marked. Rough surface bumps stay within the threshold; a stalk's
// thickness is 5-25% of the pile's height. Returns the number of points newly marked.
std::size_t mark_toe_strays(const std::vector<double>& x, const std::vector<double>& height, const ProfileFit& fit,
                            const SideBand& band, std::vector<char>& stray) {
  std::size_t marked = 0;
  for (const bool left : {true, false}) {
    const SideFit& side = left ? fit.left : fit.right;
    const double b = side.line.slope, a = side.line.intercept;
    if (b == 0.0) continue;
    const double x_toe = (band.toe_fraction * fit.height - a) / b, x_apex = (band.apex_fraction * fit.height - a) / b;
    const double lo = std::min(x_toe, x_apex), hi = std::max(x_toe, x_apex);
    std::vector<std::size_t> order;
    for (std::size_t i = 0; i < x.size(); ++i)
      if (!stray[i] && x[i] >= lo && x[i] <= hi && (left ? x[i] < fit.apex_x : x[i] > fit.apex_x)) order.push_back(i);
    if (order.size() < 10) continue;
    std::sort(order.begin(), order.end(), [&](std::size_t p, std::size_t q) { return left ? x[p] < x[q] : x[p] > x[q]; });
    // The reference line: the upper 60% of the band, which a stray at the toe does not reach.
    const std::size_t lowest = static_cast<std::size_t>(0.4 * static_cast<double>(order.size()));
    std::vector<double> upper_x, upper_h;
    for (std::size_t k = lowest; k < order.size(); ++k) {
      upper_x.push_back(x[order[k]]);
      upper_h.push_back(height[order[k]]);
    }
    const LineFit reference = fit_line(upper_x, upper_h);
    std::vector<double> residual(order.size()), magnitude;
    for (std::size_t k = 0; k < order.size(); ++k) {
      residual[k] = height[order[k]] - (reference.intercept + reference.slope * x[order[k]]);
      if (k >= lowest) magnitude.push_back(std::fabs(residual[k]));
    }
    std::nth_element(magnitude.begin(), magnitude.begin() + static_cast<std::ptrdiff_t>(magnitude.size() / 2),
                     magnitude.end());
    const double sigma = 1.4826 * magnitude[magnitude.size() / 2];
    const double threshold = std::max(4.0 * sigma, 0.02 * fit.height);
    // Runs are read on the residual smoothed over 15 points, so that a dip of the rough surface
    // under the stalk does not end the stray early.
    std::vector<double> smooth(order.size());
    for (std::size_t k = 0; k < order.size(); ++k) {
      const std::size_t from = k >= 7 ? k - 7 : 0, to = std::min(order.size(), k + 8);
      double sum = 0.0;
      for (std::size_t m = from; m < to; ++m) sum += residual[m];
      smooth[k] = sum / static_cast<double>(to - from);
    }
    for (std::size_t k = 0; k < order.size();) {
      if (smooth[k] <= 0.0) {
        ++k;
        continue;
      }
      std::size_t end = k;
      double peak = 0.0;
      while (end < order.size() && smooth[end] > 0.0) peak = std::max(peak, smooth[end++]);
      if (k <= lowest && peak > threshold) {
        for (std::size_t m = k; m < end; ++m) stray[order[m]] = 1, ++marked;
        // Towards the toe from the run, below the band: the stray's foot.
        const double from = x[order[k]];
        for (std::size_t i = 0; i < x.size(); ++i)
          if (!stray[i] && (left ? x[i] < from : x[i] > from) &&
              height[i] > std::max(0.0, reference.intercept + reference.slope * x[i])) {
            stray[i] = 1;
            ++marked;
          }
      }
      k = end;
    }
  }
  return marked;
}

// The camera's elevation from the pile's bottom edge: y(x) = y_c + b sqrt(1 - ((x - x_c) / R)^2)
// fitted by least squares in (y_c, b) over the columns within 0.9 R of the silhouette's centre,
// R being half its widest extent (the base ellipse's major semi-axis); sin e = b / R. Then the
// bias of the mean angle that elevation makes on a cone, and a warning beyond 0.5 deg.
void estimate_elevation(const Silhouette& silhouette, const Frame& frame, ReposeImageResult& r) {
  const cv::Mat& mask = silhouette.mask;
  int x_min = mask.cols, x_max = -1;
  std::vector<int> bottom(mask.cols, -1);
  for (int y = silhouette.apex_row; y <= silhouette.base_row; ++y) {
    const auto* row = mask.ptr<uchar>(y);
    for (int x = 0; x < mask.cols; ++x)
      if (row[x]) {
        bottom[x] = y;
        x_min = std::min(x_min, x);
        x_max = std::max(x_max, x);
      }
  }
  if (x_max - x_min < 20) return;
  const double radius = 0.5 * (x_max - x_min + 1), centre = 0.5 * (x_min + x_max + 1);
  double s1 = 0, s2 = 0, sy = 0, sq = 0, sqy = 0;
  int n = 0;
  for (int x = x_min; x <= x_max; ++x) {
    const double u = (x + 0.5 - centre) / radius;
    if (bottom[x] < 0 || std::fabs(u) > 0.9) continue;
    const double q = std::sqrt(1.0 - u * u), y = bottom[x] + 1.0;
    s1 += 1;
    s2 += q;
    sq += q * q;
    sy += y;
    sqy += q * y;
    ++n;
  }
  if (n < 10) return;
  const double det = s1 * sq - s2 * s2;
  if (!(std::fabs(det) > 0.0)) return;
  const double b = (s1 * sqy - s2 * sy) / det;  // working pixels; both axes share the scale
  const double sin_e = std::clamp(b / radius, -1.0, 1.0);
  r.view_elevation_deg = std::asin(sin_e) * 180.0 / 3.14159265358979323846;
  (void)frame;
  if (sin_e <= 0.0) return;
  const double apparent = r.angle_deg() * 3.14159265358979323846 / 180.0;
  const double cos_e2 = 1.0 - sin_e * sin_e;
  const double truth = std::atan(std::sqrt((std::tan(apparent) * std::tan(apparent) + sin_e * sin_e) / cos_e2));
  r.elevation_bias_deg = r.angle_deg() - truth * 180.0 / 3.14159265358979323846;
  if (std::fabs(r.elevation_bias_deg) > elevation_warning_deg) {
    char text[320];
    std::snprintf(text, sizeof text,
                  "the pile's base looks like an ellipse seen from %.1f deg above its plane, which makes the angle "
                  "read %.2f deg low; photograph from the pile's mid-height (estimated from the bottom edge, "
                  "orthographic cone)",
                  r.view_elevation_deg, -r.elevation_bias_deg);
    r.warnings.emplace_back(text);
  }
}

// Stages (d)-(f) from a binary image at the working scale.
ReposeImageResult measure_binary(const cv::Mat& binary, const SilhouetteOptions& silhouette_options,
                                 const SideBand& band, std::string_view where, const Frame& frame,
                                 const cv::Mat& input, ReposeImageStages* stages, bool cut_toe_strays) {
  const Silhouette silhouette = extract_silhouette(binary, silhouette_options, where);
  if (stages) stages->filled = silhouette.mask;
  const HeightProfile profile = column_heights(silhouette);
  std::vector<double> x(profile.x.size()), height(profile.x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    x[i] = frame.origin.x + profile.x[i] / frame.scale_x;
    height[i] = profile.height[i] / frame.scale_y;
  }
  ProfileFit fit = fit_profile_sides(x, height, band, where, 10);
  // Strays lying on a toe (see toe_strays): their columns are left out and the sides refitted.
  std::vector<char> stray(x.size(), 0);
  if (cut_toe_strays) {
    for (int pass = 0; pass < 3; ++pass) {
      const std::size_t found = mark_toe_strays(x, height, fit, band, stray);
      if (found == 0) break;
      std::vector<double> kept_x, kept_h;
      for (std::size_t i = 0; i < x.size(); ++i)
        if (!stray[i]) {
          kept_x.push_back(x[i]);
          kept_h.push_back(height[i]);
        }
      fit = fit_profile_sides(kept_x, kept_h, band, where, 10);
    }
  }
  const std::string at(where);
  if (!(fit.left.line.slope > 0.0) || !(fit.right.line.slope < 0.0)) {
    std::ostringstream message;
    message << at << ": the object found is not pile-shaped: its left side's fitted slope is " << fit.left.line.slope
            << " and its right side's " << fit.right.line.slope
            << " (a pile rises towards its apex from both sides); check --polarity and --roi";
    throw std::invalid_argument(message.str());
  }
  ReposeImageResult r;
  r.left = fit.left;
  r.right = fit.right;
  r.height_px = fit.height;
  r.base_y_px = frame.origin.y + (silhouette.base_row + 1) / frame.scale_y;
  r.apex_x_px = fit.apex_x;
  r.left_toe_x_px = -fit.left.line.intercept / fit.left.line.slope;
  r.right_toe_x_px = -fit.right.line.intercept / fit.right.line.slope;
  r.apex_y_px = r.base_y_px - fit.height;
  r.base_strip = silhouette.base_strip;
  r.excluded_pieces = silhouette.excluded_pieces;
  r.excluded_area_px = cv::countNonZero(silhouette.excluded) / (frame.scale_x * frame.scale_y);
  r.working_scale = frame.scale_x;
  if (!silhouette.base_strip) estimate_elevation(silhouette, frame, r);
  r.profile_x_px.clear();
  r.profile_height_px.clear();
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (stray[i]) {
      ++r.toe_stray_columns;
      continue;
    }
    r.profile_x_px.push_back(x[i]);
    r.profile_height_px.push_back(height[i]);
  }
  if (stages) {
    cv::Mat boundary(binary.size(), CV_8UC3, cv::Scalar(255, 255, 255));
    boundary.setTo(cv::Scalar(200, 200, 200), silhouette.mask);
    boundary.setTo(cv::Scalar(0, 140, 255), silhouette.excluded);  // orange: not taken as pile
    // A toe stray's columns: orange above the refitted line.
    for (std::size_t i = 0; i < x.size(); ++i) {
      if (!stray[i]) continue;
      const SideFit& side = x[i] < fit.apex_x ? fit.left : fit.right;
      const double line_h = std::max(0.0, side.line.intercept + side.line.slope * x[i]);
      const cv::Point2d top = frame.to_working(x[i], r.base_y_px - height[i]);
      const cv::Point2d bottom = frame.to_working(x[i], r.base_y_px - line_h);
      cv::line(boundary, top, bottom, cv::Scalar(0, 140, 255), 1);
    }
    cv::drawContours(boundary, std::vector<std::vector<cv::Point>>{silhouette.contour}, 0, cv::Scalar(0, 0, 0), 1);
    const double low = band.toe_fraction * fit.height, high = band.apex_fraction * fit.height;
    for (std::size_t i = 0; i < x.size(); ++i) {
      if (height[i] < low || height[i] > high || x[i] == fit.apex_x) continue;
      const cv::Scalar colour = x[i] < fit.apex_x ? cv::Scalar(0, 0, 255) : cv::Scalar(0, 200, 0);
      const cv::Point2d p = frame.to_working(x[i], r.base_y_px - height[i]);
      cv::circle(boundary, p, std::max(1, binary.cols / 800), colour, cv::FILLED);
    }
    stages->boundary = boundary;
    cv::Mat canvas = as_bgr(input);
    draw_lines(canvas, r, frame);
    stages->fit = canvas;
  }
  return r;
}

// `image` may be a reduced decode of an original of size `original` (same aspect ratio).
ReposeImageResult measure(const cv::Mat& image, cv::Size original, const ReposeImageOptions& options,
                          std::string_view where, ReposeImageStages* stages) {
  const std::string at(where);
  options.validate(at);
  if (image.empty()) throw std::invalid_argument(at + ": the image is empty");
  if (image.channels() != 1 && image.channels() != 3 && image.channels() != 4)
    throw std::invalid_argument(at + ": an image of " + std::to_string(image.channels()) +
                                " channels (expected 1 gray, 3 BGR or 4 BGRA)");
  cv::Mat eight_bit;
  if (image.depth() == CV_8U)
    eight_bit = image;
  else if (image.depth() == CV_16U)
    image.convertTo(eight_bit, CV_8U, 1.0 / 257.0);
  else
    throw std::invalid_argument(at + ": pixel depth " + std::to_string(image.depth()) +
                                " is not supported (expected 8- or 16-bit unsigned)");

  Frame frame;
  cv::Mat cropped = eight_bit;
  if (options.roi) {
    const cv::Rect roi = *options.roi;
    if (roi.x + roi.width > image.cols || roi.y + roi.height > image.rows) {
      std::ostringstream message;
      message << at << ": roi = " << roi.x << "," << roi.y << "," << roi.width << "," << roi.height
              << " reaches outside the image of " << image.cols << " x " << image.rows
              << " px (expected x + w <= width and y + h <= height)";
      throw std::invalid_argument(message.str());
    }
    cropped = eight_bit(roi);
    frame.origin = roi.tl();
  }
  cv::Mat working = cropped;
  const int longest = std::max(cropped.cols, cropped.rows);
  if (options.working_max_px > 0.0 && longest > options.working_max_px) {
    const double scale = options.working_max_px / longest;
    const cv::Size size(std::max(1, static_cast<int>(std::lround(cropped.cols * scale))),
                        std::max(1, static_cast<int>(std::lround(cropped.rows * scale))));
    cv::resize(cropped, working, size, 0, 0, cv::INTER_AREA);
  }
  frame.scale_x = static_cast<double>(working.cols) / cropped.cols * image.cols / original.width;
  frame.scale_y = static_cast<double>(working.rows) / cropped.rows * image.rows / original.height;

  // Smoothing the luminance equals smoothing each colour and then taking the luminance (both are
  // linear), at a third of the cost, so stage (a) shows the framed input and (b) the smoothed gray.
  if (stages) stages->preprocessed = working;
  const cv::Mat gray = denoise(to_grayscale(working), options.denoise_sigma_px);
  cv::Scalar mean, deviation;
  cv::meanStdDev(gray, mean, deviation);
  if (deviation[0] < 2.0) {
    std::ostringstream message;
    message << at << ": no pile found: the image is uniform (gray levels vary by a standard deviation of "
            << deviation[0] << ", at least 2 expected)";
    throw std::invalid_argument(message.str());
  }
  const Polarity polarity = options.polarity == Polarity::automatic ? detect_polarity(gray) : options.polarity;
  cv::Mat corrected = correct_illumination(gray, polarity, options.illumination);
  double level = 0.0;
  cv::Mat binary = binarise(corrected, polarity, options.threshold, &level, options.adaptive_contrast_gray);
  const SilhouetteOptions silhouette_options{options.open_radius_px * 1.0, options.min_area_fraction,
                                             options.band.toe_fraction};
  BaseLine base;
  bool levelled = false;
  if (options.level) {
    base = find_base_line(binary, silhouette_options);
    if (base.found && std::fabs(base.roll_deg) >= level_deadband_deg) {
      const cv::Point2f centre(0.5f * static_cast<float>(working.cols), 0.5f * static_cast<float>(working.rows));
      cv::Mat rotated;
      cv::warpAffine(working, rotated, cv::getRotationMatrix2D(centre, -base.roll_deg, 1.0), working.size(),
                     cv::INTER_LINEAR, cv::BORDER_REPLICATE);
      working = rotated;
      if (stages) stages->preprocessed = working;
      corrected = correct_illumination(denoise(to_grayscale(working), options.denoise_sigma_px), polarity,
                                       options.illumination);
      binary = binarise(corrected, polarity, options.threshold, &level, options.adaptive_contrast_gray);
      levelled = true;
    }
  }
  if (stages) stages->grayscale = corrected;
  if (stages) stages->binarised = binary;
  ReposeImageResult r =
      measure_binary(binary, silhouette_options, options.band, at, frame, working, stages, options.cut_toe_strays);
  r.polarity = polarity;
  r.threshold_gray = level;
  r.roll_deg = base.roll_deg;
  r.base_line_found = base.found;
  r.levelled = levelled;
  r.image_size = original;
  return r;
}

}  // namespace

ReposeImageResult measure_repose_image(const cv::Mat& image, const ReposeImageOptions& options, std::string_view where,
                                       ReposeImageStages* stages) {
  return measure(image, image.size(), options, where, stages);
}

ReposeImageResult measure_repose_image_file(const std::filesystem::path& path, const ReposeImageOptions& options,
                                            ReposeImageStages* stages) {
  std::string where(1, '\'');  // appended, not "'" + ...: GCC 12 warns falsely (-Wrestrict) on that
  where.append(path.string()).push_back('\'');
  if (options.roi) {  // the ROI is in pixels of the full image: decode it in full
    const cv::Mat image = read_image(path);
    return measure(image, image.size(), options, where, stages);
  }
  cv::Size original;
  const cv::Mat image = read_image_reduced(path, options.working_max_px, original);
  return measure(image, original, options, where, stages);
}

ReposeImageResult measure_silhouette(const cv::Mat& mask, const SideBand& band, std::string_view where) {
  if (mask.empty() || mask.channels() != 1)
    throw std::invalid_argument(std::string(where) + ": a silhouette must be a non-empty single-channel image");
  // Half coverage is the boundary of an anti-aliased mask, as a threshold midway between pile and
  // background is for a photograph.
  double half = 0.5;
  if (mask.depth() == CV_8U) half = 127.5;
  else if (mask.depth() == CV_16U) half = 32767.5;
  else if (mask.depth() != CV_32F && mask.depth() != CV_64F)
    throw std::invalid_argument(std::string(where) + ": a silhouette must be 8- or 16-bit unsigned or floating point");
  const cv::Mat binary = mask > half;
  SilhouetteOptions silhouette_options;
  silhouette_options.open_radius_px = 0.0;
  silhouette_options.toe_fraction = band.toe_fraction;
  ReposeImageResult r = measure_binary(binary, silhouette_options, band, where, Frame{}, binary, nullptr, false);
  r.image_size = mask.size();
  return r;
}

}  // namespace calbench::imaging
