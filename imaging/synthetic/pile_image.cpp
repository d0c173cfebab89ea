#include "imaging/synthetic/pile_image.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace calbench::imaging::synthetic {

namespace {

constexpr double degree = std::numbers::pi / 180.0;

// OpenCV's drawing takes integer points; a shift of 4 bits gives 1/16 px precision, so the sides'
// angles are drawn as asked, not rounded to the pixel grid.
constexpr int shift = 4;
cv::Point fixed(double x, double y) { return {static_cast<int>(std::lround(x * 16)), static_cast<int>(std::lround(y * 16))}; }

void disc(cv::Mat& image, double x, double y, double r, const cv::Scalar& value) {
  cv::circle(image, fixed(x, y), static_cast<int>(std::lround(r * 16)), value, cv::FILLED, cv::LINE_AA, shift);
}

}  // namespace

PileImage make_pile_image(const PileImageSpec& spec) {
  if (!(spec.left_angle_deg > 0.0 && spec.left_angle_deg < 80.0 && spec.right_angle_deg > 0.0 &&
        spec.right_angle_deg < 80.0))
    throw std::invalid_argument("make_pile_image: angles must lie in (0, 80) degrees");
  if (spec.width_px < 64 || spec.height_px < 64) throw std::invalid_argument("make_pile_image: frame smaller than 64 px");
  std::mt19937_64 random(spec.seed);
  const auto uniform = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(random); };

  const double width = spec.width_px, height = spec.height_px;
  const double tan_left = std::tan(spec.left_angle_deg * degree), tan_right = std::tan(spec.right_angle_deg * degree);
  const double apex_x = spec.apex_x_fraction * width, base_y = spec.base_y_fraction * height;
  const double margin_x = spec.margin_fraction * width, margin_y = spec.margin_fraction * height;
  const double pile_height =
      std::min({(apex_x - margin_x - spec.bump_radius_max_px) * tan_left,
                (width - margin_x - spec.bump_radius_max_px - apex_x) * tan_right,
                base_y - margin_y - spec.bump_radius_max_px});
  if (pile_height < 20.0) throw std::invalid_argument("make_pile_image: the frame leaves no room for a pile");
  const double left_toe = apex_x - pile_height / tan_left, right_toe = apex_x + pile_height / tan_right;
  // The surface point of each side at height h above the base line.
  const auto left_at = [&](double h) { return cv::Point2d(left_toe + h / tan_left, base_y - h); };
  const auto right_at = [&](double h) { return cv::Point2d(right_toe - h / tan_right, base_y - h); };

  // Silhouette with anti-aliased edges: 255 pile, 0 background.
  cv::Mat coverage = cv::Mat::zeros(spec.height_px, spec.width_px, CV_8UC1);
  const double cap_start = (1.0 - spec.apex_cap_fraction) * pile_height;
  std::vector<cv::Point> outline;
  const double below = base_y + 2.0 * spec.bump_radius_max_px + 2.0;  // the polygon closes under the base line
  outline.push_back(fixed(left_toe, below));
  outline.push_back(fixed(left_at(0).x, left_at(0).y));
  const cv::Point2d p0 = left_at(cap_start), p2 = right_at(cap_start), p1(apex_x, base_y - pile_height);
  for (int i = 0; i <= 64; ++i) {
    const double t = i / 64.0;
    const cv::Point2d p = (1 - t) * (1 - t) * p0 + 2 * (1 - t) * t * p1 + t * t * p2;
    outline.push_back(fixed(p.x, p.y));
  }
  outline.push_back(fixed(right_at(0).x, right_at(0).y));
  outline.push_back(fixed(right_toe, below));
  cv::fillPoly(coverage, std::vector<std::vector<cv::Point>>{outline}, cv::Scalar(255), cv::LINE_AA, shift);
  // Nothing of the pile lies below the base line except the base plate.
  coverage.rowRange(std::min(spec.height_px, static_cast<int>(std::ceil(base_y))), spec.height_px).setTo(0);

  if (spec.view_elevation_deg > 0.0) {
    if (spec.left_angle_deg != spec.right_angle_deg || spec.bump_radius_max_px > 0.0)
      throw std::invalid_argument("make_pile_image: an elevated view needs a cone (equal angles, smooth sides)");
    const double e = spec.view_elevation_deg * degree;
    const double radius = std::min(apex_x - margin_x, width - margin_x - apex_x);
    const double b = radius * std::sin(e), h = radius * tan_left * std::cos(e);
    const double centre_y = base_y - b;
    if (centre_y - h < margin_y) throw std::invalid_argument("make_pile_image: the elevated cone does not fit the frame");
    // Tangent points seen from the apex (0, h) above the ellipse's centre: v0 = b^2 / h.
    const double t_r = std::asin(b / h);
    coverage.setTo(0);
    std::vector<cv::Point> cone{fixed(apex_x, centre_y - h)};
    for (int i = 0; i <= 256; ++i) {
      const double t = t_r - i * (std::numbers::pi + 2.0 * t_r) / 256.0;  // right tangent, down round the bottom, left
      cone.push_back(fixed(apex_x + radius * std::cos(t), centre_y - b * std::sin(t)));
    }
    cv::fillPoly(coverage, std::vector<std::vector<cv::Point>>{cone}, cv::Scalar(255), cv::LINE_AA, shift);
  }
  if (spec.bump_radius_max_px > 0.0) {
    for (const double tangent : {tan_left, tan_right}) {
      const double length = cap_start / std::sin(std::atan(tangent));
      const int count = static_cast<int>(length / spec.bump_spacing_px);
      // Stratified along the side, as particles lying side by side on a surface are, rather than
      // Poisson-scattered, whose clusters and gaps would tilt short stretches of the outline.
      for (int i = 0; i < count; ++i) {
        const double h = (i + uniform(0.0, 1.0)) * cap_start / count;
        const cv::Point2d c = tangent == tan_left ? left_at(h) : right_at(h);
        const double r = uniform(spec.bump_radius_min_px, spec.bump_radius_max_px);
        disc(coverage, c.x, c.y, r, cv::Scalar(uniform(0, 1) < spec.carve_fraction ? 0 : 255));
      }
    }
    coverage.rowRange(std::min(spec.height_px, static_cast<int>(std::ceil(base_y))), spec.height_px).setTo(0);
  }
  for (int i = 0; i < spec.toe_particles; ++i)
    for (const double side : {-1.0, 1.0}) {
      const double r = uniform(0.02, 0.05) * pile_height;
      const double toe = side < 0 ? left_toe : right_toe;
      disc(coverage, toe + side * uniform(0.0, 0.15 * pile_height), base_y - r, r, cv::Scalar(255));
    }
  if (spec.base_plate_px > 0)
    coverage.rowRange(static_cast<int>(std::ceil(base_y)), std::min(spec.height_px, static_cast<int>(std::ceil(base_y)) + spec.base_plate_px))
        .setTo(255);

  // Colours: a pile of brownish stalks; a neutral backdrop.
  const cv::Scalar pile_colour = spec.light_pile ? cv::Scalar(170, 195, 215) : cv::Scalar(40, 58, 78);
  const cv::Scalar background_colour = spec.light_pile ? cv::Scalar(45, 45, 48) : cv::Scalar(205, 208, 210);
  // Drawn in 8 bits (anti-aliased drawing into floating-point images is many times slower).
  cv::Mat pile(coverage.size(), CV_8UC3, pile_colour);
  if (spec.interior_stalks > 0) {
    for (int i = 0; i < spec.interior_stalks; ++i) {
      const double h = uniform(0.0, cap_start);
      const double x = uniform(left_at(h).x, right_at(h).x), y = base_y - h;
      const double shade = uniform(-22.0, 22.0);
      cv::ellipse(pile, cv::Point2d(x, y), cv::Size2d(uniform(10, 30), uniform(3, 7)), uniform(0, 180), 0, 360,
                  pile_colour + cv::Scalar::all(shade), cv::FILLED, cv::LINE_AA);
    }
  }
  pile.convertTo(pile, CV_32FC3);
  cv::Mat background(coverage.size(), CV_32FC3, background_colour);
  if (spec.textured_background) {
    cv::Mat blotches(12, 18, CV_32F);
    cv::RNG rng(spec.seed * 7919 + 1);
    rng.fill(blotches, cv::RNG::NORMAL, 0.0, 9.0);
    cv::resize(blotches, blotches, coverage.size(), 0, 0, cv::INTER_CUBIC);
    cv::Mat blotches3;
    cv::merge(std::vector<cv::Mat>{blotches, blotches, blotches}, blotches3);
    background += blotches3;
  }
  if (spec.clutter) {
    const double joint = spec.light_pile ? 35.0 : -35.0;
    const int spacing = std::max(40, spec.width_px / 16);
    for (int x = spacing / 2; x < spec.width_px; x += spacing)
      cv::line(background, {x, 0}, {x, spec.height_px - 1}, background_colour + cv::Scalar::all(joint), 2);
    for (int y = spacing / 3; y < spec.height_px; y += spacing)
      cv::line(background, {0, y}, {spec.width_px - 1, y}, background_colour + cv::Scalar::all(joint), 2);
    // Objects in the pile's colour in the upper corners, kept clear of the pile by a margin.
    const double clearance = spec.bump_radius_max_px + 0.03 * width;
    for (int placed = 0, tries = 0; placed < 3 && tries < 200; ++tries) {
      const double w = uniform(0.04, 0.08) * width, h = uniform(0.03, 0.07) * height;
      const double x = uniform(2.0, width - w - 2.0), y = uniform(2.0, 0.5 * base_y);
      // The triangle is highest at the point of the object's span nearest the apex.
      const double nearest = std::clamp(apex_x, x - clearance, x + w + clearance);
      const double top = std::max(0.0, std::min((nearest - left_toe) * tan_left, (right_toe - nearest) * tan_right));
      if (y + h + clearance > base_y - top - spec.bump_radius_max_px) continue;
      cv::Mat object = cv::Mat::zeros(coverage.size(), CV_8UC1);
      if (placed % 2 == 0)
        cv::rectangle(object, cv::Rect2d(x, y, w, h), cv::Scalar(255), cv::FILLED);
      else
        cv::ellipse(object, cv::Point2d(x + w / 2, y + h / 2), cv::Size2d(w / 2, h / 2), 0, 0, 360, cv::Scalar(255),
                    cv::FILLED, cv::LINE_AA);
      background.setTo(pile_colour, object);
      ++placed;
    }
  }
  // Strays and edge objects are not the pile: drawn on the background in the pile's colour, so
  // that the coverage (the truth) does not hold them.
  if (spec.stray_length_fraction > 0.0) {
    const double thickness = spec.stray_thickness_fraction * pile_height;
    const double length = spec.stray_length_fraction * pile_height;
    const double beta = spec.stray_angle_deg * degree;
    // The rod's axis starts half a thickness above the floor; it reaches the left side (at a
    // third of its length past the start) and runs on into the pile.
    const double reach = length / 3.0;
    const double start_h = 0.5 * thickness;
    // Start so that the axis meets the side line at reach: start_x + reach cos(beta) on the side at height start_h + reach sin(beta).
    const double meet_h = start_h + reach * std::sin(beta);
    const double start_x = left_at(meet_h).x - reach * std::cos(beta) - 0.5 * thickness / std::sin(std::atan(tan_left));
    const cv::Point2d a(start_x, base_y - start_h),
        b(start_x + length * std::cos(beta), base_y - start_h - length * std::sin(beta));
    cv::Mat rod = cv::Mat::zeros(coverage.size(), CV_8UC1);
    cv::line(rod, fixed(a.x, a.y), fixed(b.x, b.y), cv::Scalar(255), static_cast<int>(std::lround(thickness)), cv::LINE_AA,
             shift);
    background.setTo(pile_colour, rod);
  }
  if (spec.edge_objects) {
    cv::Mat objects = cv::Mat::zeros(coverage.size(), CV_8UC1);
    const double leg = 0.035 * width;
    const double foot_x = std::min(width - leg, right_toe + 0.06 * width);
    cv::line(objects, fixed(foot_x, height + leg), fixed(width + leg, 0.45 * height), cv::Scalar(255),
             static_cast<int>(std::lround(leg)), cv::LINE_AA, shift);
    const double cylinder_half = 0.2 * pile_height / tan_left;
    cv::rectangle(objects, cv::Rect2d(apex_x - cylinder_half, -10.0, 2.0 * cylinder_half,
                                      10.0 + base_y - 1.04 * pile_height), cv::Scalar(255), cv::FILLED);
    background.setTo(pile_colour, objects);
  }
  cv::Mat alpha, composed;
  coverage.convertTo(alpha, CV_32F, 1.0 / 255.0);
  cv::blendLinear(pile, background, alpha, 1.0 - alpha, composed);
  if (spec.interior_holes > 0) {
    const double inset = spec.bump_radius_max_px + 12.0;
    for (int i = 0; i < spec.interior_holes; ++i) {
      const double h = uniform(inset, cap_start - inset);
      const double x0 = left_at(h).x + inset / std::sin(std::atan(tan_left)), x1 = right_at(h).x - inset / std::sin(std::atan(tan_right));
      if (x1 <= x0) continue;
      disc(composed, uniform(x0, x1), base_y - h, uniform(2.0, 5.0), background_colour);
    }
  }
  if (spec.illumination_gradient > 0.0) {
    const double c = std::cos(spec.gradient_direction_deg * degree), s = std::sin(spec.gradient_direction_deg * degree);
    const double lo = std::min({0.0, c * width, s * height, c * width + s * height});
    const double hi = std::max({0.0, c * width, s * height, c * width + s * height});
    cv::Mat light(coverage.size(), CV_32F);
    for (int y = 0; y < spec.height_px; ++y) {
      auto* row = light.ptr<float>(y);
      for (int x = 0; x < spec.width_px; ++x)
        row[x] = static_cast<float>(1.0 - spec.illumination_gradient * ((c * x + s * y) - lo) / (hi - lo));
    }
    cv::Mat light3;
    cv::merge(std::vector<cv::Mat>{light, light, light}, light3);
    cv::multiply(composed, light3, composed);
  }
  if (spec.roll_deg != 0.0) {
    const cv::Mat turn = cv::getRotationMatrix2D(cv::Point2f(0.5f * spec.width_px, 0.5f * spec.height_px), spec.roll_deg, 1.0);
    cv::warpAffine(composed, composed, turn, composed.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    cv::warpAffine(coverage, coverage, turn, coverage.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  }
  if (spec.blur_sigma_px > 0.0) cv::GaussianBlur(composed, composed, cv::Size(0, 0), spec.blur_sigma_px);
  if (spec.noise_sigma_gray > 0.0) {
    cv::Mat noise(composed.size(), CV_32FC3);
    cv::RNG rng(spec.seed * 104729 + 3);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, spec.noise_sigma_gray);
    composed += noise;
  }
  PileImage out;
  composed.convertTo(out.image, CV_8UC3);
  if (spec.jpeg_quality > 0) {
    std::vector<uchar> bytes;
    cv::imencode(".jpg", out.image, bytes, {cv::IMWRITE_JPEG_QUALITY, std::clamp(spec.jpeg_quality, 1, 100)});
    out.image = cv::imdecode(bytes, cv::IMREAD_COLOR);
  }
  out.coverage = coverage;
  out.left_angle_deg = spec.left_angle_deg;
  out.right_angle_deg = spec.right_angle_deg;
  out.base_y_px = base_y;
  out.apex_height_px = pile_height;
  return out;
}

}  // namespace calbench::imaging::synthetic
