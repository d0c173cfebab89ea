#pragma once
// Synthetic photographs of a pile whose one-sided angles are known by construction, for testing
// the pipeline against the truth and for timing it. The pile is a triangle standing on a base
// line, its sides at the given angles; what a photograph adds is layered on top:
//  - rough sides: discs centred on each side line, radii like stalk cross-sections, some added
//    and some bitten out, one per stretch of bump_spacing_px along the side (stratified), so they
//    roughen the outline without tilting it (a uniform outward offset changes no slope);
//  - a rounded apex (the top apex_cap_fraction of the triangle replaced by a quadratic Bezier
//    tangent to both sides) and a few rolled-out particles past each toe: the parts the apex and
//    toe rule must exclude;
//  - texture inside the pile (stalks as ellipses of varied shade) and enclosed gaps to be filled;
//  - background texture (soft blotches), clutter (tile joints, objects in the upper corners that
//    do not touch the pile), a full-width base plate in the pile's colour;
//  - uneven illumination (a linear fall-off of the light), Gaussian blur, sensor noise, JPEG.
// The truth is the side lines' angles; the same seed gives the same image.
#include <cstdint>

#include <opencv2/core.hpp>

namespace calbench::imaging::synthetic {

struct PileImageSpec {
  int width_px = 1200;
  int height_px = 800;
  double left_angle_deg = 30.0;    ///< [deg] true angle of the left side
  double right_angle_deg = 30.0;   ///< [deg] true angle of the right side
  double apex_x_fraction = 0.5;    ///< apex column as a fraction of the width
  double base_y_fraction = 0.85;   ///< base line row as a fraction of the height
  double margin_fraction = 0.06;   ///< least gap between the pile and the frame, as a fraction of the frame
  double apex_cap_fraction = 0.1;  ///< top fraction of the triangle's height that is rounded off
  double bump_radius_min_px = 0.0;   ///< [px] smallest disc on the sides (0 with max 0: smooth sides)
  double bump_radius_max_px = 0.0;   ///< [px] largest disc on the sides
  double bump_spacing_px = 8.0;      ///< [px] mean distance between disc centres along a side
  double carve_fraction = 0.4;       ///< fraction of the discs that bite into the pile
  int interior_stalks = 0;           ///< stalk-like ellipses of varied shade inside the pile
  int interior_holes = 0;            ///< enclosed gaps (background showing through) inside the pile
  int toe_particles = 0;             ///< rolled-out discs on the base line past each toe
  bool light_pile = false;           ///< false: dark pile on a light background; true: light on dark
  double illumination_gradient = 0.0;  ///< fall-off of the light across the frame (0.4: the far corner gets 60%)
  double gradient_direction_deg = 30.0;  ///< [deg] direction in which the light falls off (0: to the right)
  double blur_sigma_px = 0.0;      ///< [px] Gaussian blur (defocus)
  double noise_sigma_gray = 0.0;   ///< [gray] standard deviation of additive Gaussian noise
  int jpeg_quality = 0;            ///< 1-100: encode and decode as JPEG at this quality; 0: no JPEG
  bool textured_background = false;
  bool clutter = false;
  int base_plate_px = 0;           ///< [px] height of a full-width strip under the base line, in the pile's colour
  /// A stray stalk against the left toe, in the pile's colour: a rod of this length and thickness
  /// (fractions of the pile's height; 0: none) with one end on the floor past the toe, rising at
  /// stray_angle_deg towards the pile until it rests on (and disappears into) the left side.
  double stray_length_fraction = 0.0;
  double stray_thickness_fraction = 0.06;
  double stray_angle_deg = 15.0;
  /// Objects entering the frame at its edges, in the pile's colour: a tripod leg from the bottom
  /// edge right of the pile's right toe, leaning into the frame, and the lifted cylinder's lower end
  /// hanging from the top edge above the apex with a gap of 4% of the pile's height.
  bool edge_objects = false;
  /// [deg] camera elevation above the base plane (orthographic view of a right circular cone; 0:
  /// from the side). Above 0 the silhouette is the cone's: the tangents from the apex to the base
  /// ellipse (semi-axes R and R sin e) and the ellipse's lower arc, the ellipse's lowest point on
  /// the base line; needs equal angles, no rough sides and no cap. The truth stays the cone's angle.
  double view_elevation_deg = 0.0;
  /// [deg] camera roll: the finished scene (before blur, noise and JPEG) rotated counter-clockwise
  /// by this about the frame's centre, edges replicated; the angles against the base line stay the truth.
  double roll_deg = 0.0;
  std::uint64_t seed = 1;
};

struct PileImage {
  cv::Mat image;             ///< 8-bit BGR
  cv::Mat coverage;          ///< 8-bit, the pile's silhouette before any photographic effect (255 pile)
  double left_angle_deg = 0.0, right_angle_deg = 0.0;  ///< [deg] the truth
  double base_y_px = 0.0;    ///< [px] row coordinate of the base line
  double apex_height_px = 0.0;  ///< [px] height of the (unrounded) triangle
};

/// Draws the image described by `spec`. Throws std::invalid_argument if the angles are outside
/// (0, 80) degrees or the frame is too small for a pile.
PileImage make_pile_image(const PileImageSpec& spec);

}  // namespace calbench::imaging::synthetic
