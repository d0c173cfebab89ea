#pragma once
// Stages (c) hole filling and (e) boundary extraction of the paper's Figure 6: from a binarised
// image to the pile's outline and its height profile. A renderer that already knows which pixels
// are pile can start here (see measure_silhouette in repose_image.hpp).
//
// The pile is the largest connected object of the cleaned binary image; the base line is its
// lowest row, unless rows in the object's lower half span the whole frame (a table top or chassis
// in the pile's colour), in which case the base line is the top of that strip. Holes are filled by
// redrawing the object's outer contour filled, which is exact: a hole is any background not
// connected to the outside of the object. The paper fills holes on the grayscale image before
// binarising; doing it on the binary mask gives the same silhouette for enclosed gaps and is one pass.
// The surface is read per column: the topmost pile pixel above the base line, so an overhang or a
// stalk lying across the slope counts once, where the free surface is.
//
// Clutter. Objects entering the frame at its edges (a tripod leg, the lifted cylinder's rim) are
// separate objects, left out with everything but the largest, unless they touch a plate in the
// pile's colour: above a strip only the largest connected part is pile, the rest (a leg standing on
// the plate, a particle that rolled off) is excluded. Excluded pixels are shown in orange in the
// boundary stage. (Strays lying on a toe are taken out of the profile: repose_image.cpp.)
#include <string_view>
#include <vector>

#include <opencv2/core.hpp>

#include "imaging/parameter.hpp"

namespace calbench::imaging {

inline constexpr ParameterSpec open_radius_spec{
    "open_radius_px", "px", 1.0, 0.0, 50.0,
    "radius of the morphological opening at the working scale (0: none); removes specks and thin clutter lines"};
inline constexpr ParameterSpec min_area_spec{
    "min_area_fraction", "1", 0.01, 0.0, 1.0, "least fraction of the frame the pile must cover to count as a pile"};

struct SilhouetteOptions {
  double open_radius_px = open_radius_spec.default_value;
  double min_area_fraction = min_area_spec.default_value;
  double toe_fraction = 0.15;  ///< contact with the side edges below this fraction of the height is allowed
};

/// The pile found in a binary image, in that image's pixels (row y down, pixel (x, y) covering
/// [x, x+1) x [y, y+1)).
struct Silhouette {
  cv::Mat mask;                ///< CV_8U, 255 on the pile with its holes filled, 0 elsewhere
  std::vector<cv::Point> contour;  ///< outer boundary of the pile
  int base_row = 0;            ///< the last row of the pile above its base line (line at y = base_row + 1)
  int apex_row = 0;            ///< the pile's top row
  bool base_strip = false;     ///< true if the base line was found as the top of a full-width strip
  /// CV_8U, 255 where the largest object was not taken as pile: above a strip, the parts joined to
  /// the pile only through the strip.
  cv::Mat excluded;
  int excluded_pieces = 0;
};

/// Cleans `binary` (CV_8U, nonzero = pile) with an opening, keeps the largest object, fills its
/// holes and finds its base line. Throws std::invalid_argument naming `where` if there is no
/// object of at least min_area_fraction of the frame ("no pile"), or if the pile touches the top
/// edge of the frame, or a side edge above toe_fraction of its height, where the fit would describe
/// the frame rather than the pile.
Silhouette extract_silhouette(const cv::Mat& binary, const SilhouetteOptions& options, std::string_view where);


/// The base line as it lies in the image, for levelling a rolled camera. Where the pile's object
/// spans the frame from side to side in its lower half (a plate or table in the pile's colour), the
/// line is the strip's lower edge if the strip ends inside the frame (nothing lies on that edge, and
/// it is parallel to the top), else the strip's top edge (the top of each column's lowest run;
/// beside the pile that is the plate's surface); without a strip it is the pile's bottom edge (nothing
/// of the pile lies below its base line). Found on the largest object after the opening, its holes
/// filled: a first line is the densest 4 px band of edge points (over slopes within +-10 deg) with
/// at most 10% (on a strip's top edge 1%) of the points below it (whatever disturbs an edge point nearly always moves it up),
/// then least squares on the points within 1.5 px of the line,
/// three times. roll_deg is the angle of that line against
/// the image rows, counter-clockwise positive (a base line rising to the right); rotating the image
/// by -roll_deg about any point makes it horizontal.
struct BaseLine {
  bool found = false;       ///< false if too few edge points (fewer than 20, or spanning < 20% of the width)
  bool strip = false;       ///< the object spans the frame: a strip under the pile
  bool strip_top_edge = false;  ///< read on the strip's top edge (the strip runs out of the frame at the bottom)
  double slope = 0.0;       ///< dy/dx in image rows per column (y down)
  double intercept = 0.0;   ///< y at x = 0
  double roll_deg = 0.0;    ///< [deg] atan(-slope)
  std::size_t points = 0;   ///< edge points of the final fit
};
BaseLine find_base_line(const cv::Mat& binary, const SilhouetteOptions& options);

/// The surface height above the base line of each column that holds pile: x at the column centre
/// (x + 0.5) and height = base_row + 1 - top, both in pixels of the silhouette's image.
struct HeightProfile {
  std::vector<double> x, height;
};
HeightProfile column_heights(const Silhouette& silhouette);

}  // namespace calbench::imaging
