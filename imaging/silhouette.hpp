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
};

/// Cleans `binary` (CV_8U, nonzero = pile) with an opening, keeps the largest object, fills its
/// holes and finds its base line. Throws std::invalid_argument naming `where` if there is no
/// object of at least min_area_fraction of the frame ("no pile"), or if the pile touches the top
/// edge of the frame, or a side edge above toe_fraction of its height, where the fit would describe
/// the frame rather than the pile.
Silhouette extract_silhouette(const cv::Mat& binary, const SilhouetteOptions& options, std::string_view where);

/// The surface height above the base line of each column that holds pile: x at the column centre
/// (x + 0.5) and height = base_row + 1 - top, both in pixels of the silhouette's image.
struct HeightProfile {
  std::vector<double> x, height;
};
HeightProfile column_heights(const Silhouette& silhouette);

}  // namespace calbench::imaging
