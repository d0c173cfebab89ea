#include "imaging/line_fit.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

namespace calbench::imaging {

LineFit fit_line(std::span<const double> x, std::span<const double> y) {
  if (x.size() != y.size())
    throw std::invalid_argument("fit_line: " + std::to_string(x.size()) + " x values but " + std::to_string(y.size()) +
                                " y values");
  const std::size_t n = x.size();
  if (n < 2) throw std::invalid_argument("fit_line: " + std::to_string(n) + " points, at least 2 needed");
  double mean_x = 0.0, mean_y = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    mean_x += x[i];
    mean_y += y[i];
  }
  mean_x /= static_cast<double>(n);
  mean_y /= static_cast<double>(n);
  double sxx = 0.0, sxy = 0.0, syy = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double dx = x[i] - mean_x, dy = y[i] - mean_y;
    sxx += dx * dx;
    sxy += dx * dy;
    syy += dy * dy;
  }
  if (sxx <= 0.0) throw std::invalid_argument("fit_line: all " + std::to_string(n) + " points have the same x");
  LineFit fit;
  fit.points = n;
  fit.slope = sxy / sxx;
  fit.intercept = mean_y - fit.slope * mean_x;
  // Summed directly rather than as S_yy - b S_xy, which cancels catastrophically for a good fit.
  double ss_res = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double r = (y[i] - mean_y) - fit.slope * (x[i] - mean_x);
    ss_res += r * r;
  }
  fit.r_squared = syy > 0.0 ? 1.0 - ss_res / syy : 0.0;
  fit.rms_residual = std::sqrt(ss_res / static_cast<double>(n));
  return fit;
}

void SideBand::validate(std::string_view where) const {
  toe_fraction_spec.check(toe_fraction, where);
  apex_fraction_spec.check(apex_fraction, where);
  if (toe_fraction >= apex_fraction)
    throw std::invalid_argument(std::string(where) + ": toe_fraction = " + std::to_string(toe_fraction) +
                                " must be below apex_fraction = " + std::to_string(apex_fraction));
}

ProfileFit fit_profile_sides(std::span<const double> x, std::span<const double> height, const SideBand& band,
                             std::string_view where, std::size_t min_points) {
  band.validate(where);
  if (x.size() != height.size())
    throw std::invalid_argument(std::string(where) + ": height profile has " + std::to_string(x.size()) +
                                " positions but " + std::to_string(height.size()) + " heights");
  if (x.empty()) throw std::invalid_argument(std::string(where) + ": empty height profile, no pile");
  const auto apex = static_cast<std::size_t>(std::max_element(height.begin(), height.end()) - height.begin());
  ProfileFit fit;
  fit.height = height[apex];
  fit.apex_x = x[apex];
  if (!(fit.height > 0.0)) throw std::invalid_argument(std::string(where) + ": the height profile never rises above the base line, no pile");
  const double low = band.toe_fraction * fit.height, high = band.apex_fraction * fit.height;
  const std::size_t needed = std::max<std::size_t>(min_points, 2);
  // First pass: the points whose height lies in the band. Second and later passes: the points whose
  // x lies where the previous line is in the band, so that selection no longer depends on the
  // fitted variable (see the header). Three passes settle the selection to the pixel.
  const auto fit_side = [&](bool left) {
    const char* side = left ? "left" : "right";
    const double sign = left ? 1.0 : -1.0;
    std::vector<double> sx, sh;
    const auto select = [&](auto keep) {
      sx.clear();
      sh.clear();
      for (std::size_t i = 0; i < x.size(); ++i) {
        if (left ? !(x[i] < fit.apex_x) : !(x[i] > fit.apex_x)) continue;
        if (!keep(x[i], height[i])) continue;
        sx.push_back(x[i]);
        sh.push_back(height[i]);
      }
      if (sx.size() < needed)
        throw std::invalid_argument(std::string(where) + ": the " + side + " side of the pile has " +
                                    std::to_string(sx.size()) + " boundary points between " +
                                    std::to_string(band.toe_fraction) + " and " + std::to_string(band.apex_fraction) +
                                    " of its height, at least " + std::to_string(needed) + " needed (is the pile in the frame and is the " +
                                    side + " side visible?)");
    };
    select([&](double, double h) { return h >= low && h <= high; });
    LineFit line = fit_line(sx, sh);
    for (int pass = 0; pass < 3 && line.slope * sign > 0.0; ++pass) {
      const double x_low = (low - line.intercept) / line.slope, x_high = (high - line.intercept) / line.slope;
      const double x_min = std::min(x_low, x_high), x_max = std::max(x_low, x_high);
      select([&](double xi, double) { return xi >= x_min && xi <= x_max; });
      line = fit_line(sx, sh);
    }
    SideFit s;
    s.line = line;
    s.angle_deg = std::atan(sign * line.slope) * 180.0 / std::numbers::pi;
    return s;
  };
  fit.left = fit_side(true);
  fit.right = fit_side(false);
  return fit;
}

}  // namespace calbench::imaging
