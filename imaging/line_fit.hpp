#pragma once
// The last stage of the pipeline (paper section 2.4.1, Figure 6 f), kept free of OpenCV so that the
// virtual repose test can apply the same rule to a height profile taken from particle positions.
//
// A pile is described by its height profile: points (x, h) with h the height of the free surface
// above the base line and x the horizontal position, both in the same length unit (pixels for an
// image, metres for particle positions). The apex is the highest point; the points left of it form
// the left side, those right of it the right side. Each side is fitted by ordinary least squares,
//
//     h = a + b x,   b = S_xh / S_xx,   a = mean(h) - b mean(x),   R^2 = 1 - SS_res / SS_tot,
//
// and the one-sided angle of repose is theta_left = atan(b_left), theta_right = atan(-b_right): the
// slope of the fitted line is the tangent of the angle, as in the paper. For a profile taken from
// particle positions, pair opposite azimuthal sectors: x = -r for one and x = +r for the other.
//
// Apex and toe rule: only points with toe_fraction * H <= h <= apex_fraction * H are fitted, H being
// the apex height. Defaults 0.15 and 0.85, because
//  - at the toe, particles that rolled out and (in the paper's apparatus) the chassis paved with
//    stalks make a flat tail; in the paper's test the pile is about 60 mm high and stalks are 5-15 mm
//    thick, so one stalk diameter is ~15% of H;
//  - at the apex, the cylinder leaves a rounded cap and single stalks stick up; a cone's side is
//    straight up to the apex, so dropping the top 15% costs only points, not accuracy.
// Both fractions are parameters; the band is kept wide (70% of H) because the fit's precision comes
// from the number of points, which on a rough stalk surface matters more than its ends.
// The band selects points by x, not by height: a first fit uses the points whose height is in the
// band, then the points are those whose x lies between where that line crosses toe_fraction * H and
// apex_fraction * H, and the line is refitted (three times). Selecting by height would truncate the
// roughness of the very variable being fitted (near the toe only bumps reach into the band, near
// the apex only dents stay in it) and flatten the slope: on synthetic piles with stalk-sized bumps
// that bias was -0.6 deg; selecting by x removes it.
#include <cstddef>
#include <span>

#include "imaging/parameter.hpp"

namespace calbench::imaging {

/// An ordinary least-squares line y = intercept + slope x, with its goodness of fit.
struct LineFit {
  double slope = 0.0;            ///< dy/dx
  double intercept = 0.0;        ///< y at x = 0, in the unit of y
  double r_squared = 0.0;        ///< 1 - SS_res / SS_tot; 0 when y does not vary
  double rms_residual = 0.0;     ///< sqrt(SS_res / n), in the unit of y
  std::size_t points = 0;
};

/// Fits y on x by ordinary least squares (centred sums, so large offsets such as pixel
/// coordinates of a 24 MP image lose no precision). Throws std::invalid_argument if the spans
/// differ in length, hold fewer than 2 points, or all x are equal.
LineFit fit_line(std::span<const double> x, std::span<const double> y);

inline constexpr ParameterSpec toe_fraction_spec{
    "toe_fraction", "1", 0.15, 0.0, 0.5, "points below this fraction of the pile height (the toe) are not fitted"};
inline constexpr ParameterSpec apex_fraction_spec{
    "apex_fraction", "1", 0.85, 0.5, 1.0, "points above this fraction of the pile height (the apex) are not fitted"};

/// The part of each side that is fitted, as fractions of the apex height (see the file comment).
struct SideBand {
  double toe_fraction = toe_fraction_spec.default_value;
  double apex_fraction = apex_fraction_spec.default_value;
  /// Throws std::invalid_argument naming `where` and the key if a fraction is out of range or
  /// toe_fraction >= apex_fraction.
  void validate(std::string_view where) const;
};

/// One side of the pile: its line fit and the angle that slope makes with the base.
struct SideFit {
  LineFit line;
  double angle_deg = 0.0;  ///< [deg] one-sided angle of repose, positive for a pile-shaped side
};

/// Both sides of a height profile, fitted with the apex and toe rule.
struct ProfileFit {
  SideFit left, right;
  double apex_x = 0.0;   ///< x of the highest point
  double height = 0.0;   ///< H, the apex height above the base line
  double angle_deg() const { return 0.5 * (left.angle_deg + right.angle_deg); }  ///< mean of the sides
};

/// Fits both sides of the profile (x[i], height[i]); x need not be sorted. `where` names the
/// source in messages. Throws std::invalid_argument naming it if the spans differ in length, the
/// profile has no positive height, or a side has fewer than `min_points` points in the band.
ProfileFit fit_profile_sides(std::span<const double> x, std::span<const double> height, const SideBand& band,
                             std::string_view where, std::size_t min_points = 10);

}  // namespace calbench::imaging
