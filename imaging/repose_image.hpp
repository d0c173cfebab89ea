#pragma once
// The angle of repose from one image of a pile: the paper's section 2.4.1 and Figure 6 (a)-(f).
// One instrument for photographs and for rendered simulation views, so that simulation and
// reality are measured alike.
//
//   (a) preprocessed  region of interest, reduction to the working scale
//   (b) grayscale     luminance, Gaussian denoising, illumination correction (preprocess.hpp)
//   (c) binarised     Otsu, adaptive or fixed threshold (threshold.hpp)
//   (d) filled        opening, largest object, holes filled, base line (silhouette.hpp)
//   (e) boundary      the outline, with the points each side fit uses highlighted
//   (f) fit           the fitted lines and angles drawn on the input
//
// (The paper's Figure 6 fills holes before binarising; here it follows, see silhouette.hpp.)
// Each side's boundary points between toe_fraction and apex_fraction of the pile height are fitted
// by least squares, height = a + b x, and the one-sided angle is atan(|b|) (line_fit.hpp). All
// lengths in the result are pixels of the original image, whatever the working scale.
//
// A photograph: measure_repose_image_file(path, options). A rendered view held in memory:
// measure_repose_image(image, options, "view +X"). A binary silhouette (the renderer knows which
// pixels are particles): measure_silhouette(mask, band, "view +X").
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "imaging/line_fit.hpp"
#include "imaging/parameter.hpp"
#include "imaging/preprocess.hpp"
#include "imaging/silhouette.hpp"
#include "imaging/threshold.hpp"

namespace calbench::imaging {

inline constexpr ParameterSpec working_max_spec{
    "working_max_px", "px", 2400.0, 0.0, 1.0e6,
    "longest side the image is reduced to before analysis (0: full resolution)"};

/// Everything that can be chosen about the measurement; the defaults suit a photograph of a dark
/// pile against a light backdrop or a rendered view.
struct ReposeImageOptions {
  /// Region of interest in pixels of the original image; empty means the whole frame. The pile
  /// must lie inside it, the base line may be its bottom edge.
  std::optional<cv::Rect> roi;
  /// A 24 MP photograph resolves a stalk pile's surface to ~20 px per mm, far finer than the
  /// surface roughness (5-15 mm stalks) that limits the fit, so the default analyses a copy of at
  /// most 2400 px; this keeps a 24 MP image well under a second. Angles do not depend on the scale
  /// (both axes are scaled by the same factor, and the fit is done back in original pixels).
  double working_max_px = working_max_spec.default_value;
  double denoise_sigma_px = denoise_sigma_spec.default_value;
  IlluminationCorrection illumination = IlluminationCorrection::polynomial;
  Polarity polarity = Polarity::automatic;
  Threshold threshold;
  double adaptive_contrast_gray = adaptive_contrast_spec.default_value;
  double open_radius_px = open_radius_spec.default_value;
  double min_area_fraction = min_area_spec.default_value;
  /// Leave out of each side's fit the columns of a stray lying on its toe (see repose_image.cpp).
  /// Off unless asked for: on the rough flank of a rendered pile of 700 coarse stalks it took the
  /// lower half of the flank for a stray and fitted 67.0 deg instead of 42.1 deg (docs/imaging.md).
  bool cut_toe_strays = false;
  SideBand band;
  /// Level a rolled camera: find the base line (find_base_line in silhouette.hpp) on a first
  /// binarisation and, if it is tilted by level_deadband_deg or more, rotate the working image by
  /// -roll about its centre and measure that. Off: the image rows are taken as horizontal.
  bool level = true;

  /// Throws std::invalid_argument naming `where`, the key and its range for any value out of range.
  void validate(std::string_view where) const;
};

/// The parsed form of "x,y,w,h" (pixels, w and h positive); throws std::invalid_argument naming
/// `where`, the text and what was expected.
cv::Rect parse_roi(std::string_view text, std::string_view where);

/// Millimetres per pixel from a length of `length_mm` between two points "x1,y1,x2,y2" (pixels of
/// the image as measured, after any undistortion). Throws std::invalid_argument naming `where`, the
/// text and what was expected for malformed text, a non-positive length or coincident points.
double parse_scale(double length_mm, std::string_view points, std::string_view where);

/// The images of stages (a)-(f), at the working scale; (a), (b), (f) are what the pipeline saw
/// and drew, (c)-(e) are 8-bit masks or drawings on them. Stages after a failure stay empty.
struct ReposeImageStages {
  cv::Mat preprocessed, grayscale, binarised, filled, boundary, fit;
  /// ("a_preprocessed", image), ... in stage order, leaving out empty stages.
  std::vector<std::pair<std::string, cv::Mat>> named() const;
};

/// Writes each non-empty stage as DIR/STEM.a_preprocessed.png ... DIR/STEM.f_fit.png, each file
/// through a temporary and a rename (no half-written image). Returns the paths written.
std::vector<std::filesystem::path> write_stages(const ReposeImageStages& stages, const std::filesystem::path& dir,
                                                const std::string& stem);

/// A small copy, `width_px` wide, of the last stage that exists (the fit drawn on the input after a
/// success; after a failure, how far the pipeline got), in BGR; empty if no stage exists.
cv::Mat stage_thumbnail(const ReposeImageStages& stages, int width_px);

/// A roll below this is left uncorrected (0.05 deg moves an angle by at most 0.05 deg), so that a
/// level photograph is measured without resampling.
inline constexpr double level_deadband_deg = 0.05;
/// An estimated elevation bias beyond this is warned of.
inline constexpr double elevation_warning_deg = 0.5;

struct ReposeImageResult {
  /// Each side's line: height above the base line [px] against column x [px] of the original
  /// image; angle_deg the one-sided angle of repose.
  SideFit left, right;
  double apex_x_px = 0.0, apex_y_px = 0.0;  ///< [px] top of the pile, original image coordinates
  double base_y_px = 0.0;                   ///< [px] row coordinate of the base line
  double height_px = 0.0;                   ///< [px] apex height above the base line
  /// [px] where each fitted side line meets the base line (x of the original image); their
  /// distance is the base width the fitted cone stands on.
  double left_toe_x_px = 0.0, right_toe_x_px = 0.0;
  bool base_strip = false;                  ///< base line found as the top of a full-width strip
  Polarity polarity = Polarity::dark;       ///< the polarity used (resolved if `auto` was asked)
  double threshold_gray = 0.0;              ///< the global gray level of the binarisation
  double working_scale = 1.0;               ///< working pixels per original pixel
  cv::Size image_size;                      ///< [px] original image
  /// The base line's tilt against the image rows, counter-clockwise positive [deg] (0 if not
  /// looked for or not found), and whether the image was rotated by -roll_deg to level it. When
  /// it was, positions (apex, base line, profile) are in the levelled image: the original (or its
  /// ROI) rotated about its centre.
  double roll_deg = 0.0;
  bool base_line_found = false;
  bool levelled = false;
  int excluded_pieces = 0;      ///< parts of the object not taken as pile (objects standing on the plate)
  double excluded_area_px = 0;  ///< [px^2] their area, in pixels of the original image
  int toe_stray_columns = 0;    ///< profile columns left out as a stray lying on a toe (repose_image.cpp)
  /// Camera elevation above the base plane, from the sag of the pile's bottom edge (a round base
  /// seen from above is an ellipse of semi-axes R and R sin e; only without a plate, whose edge
  /// hides it) [deg], and the bias that elevation puts on the mean angle, apparent minus true
  /// (orthographic cone: tan t' = sqrt(tan^2 t cos^2 e - sin^2 e)) [deg]; 0 when not estimated.
  double view_elevation_deg = 0.0;
  double elevation_bias_deg = 0.0;
  std::vector<std::string> warnings;  ///< e.g. an elevation bias beyond 0.5 deg
  /// The surface profile the sides were fitted to: per column holding pile, its centre x [px] and
  /// the height of the topmost pile pixel above the base line [px], in original pixels.
  std::vector<double> profile_x_px, profile_height_px;
  double angle_deg() const { return 0.5 * (left.angle_deg + right.angle_deg); }  ///< mean of both sides
};

/// Measures the pile in `image` (8- or 16-bit; 1, 3 (BGR) or 4 (BGRA) channels). `where` names the
/// image in messages. If `stages` is given, each stage image is stored in it as soon as it exists,
/// so that after a failure the stages so far show why. Throws std::invalid_argument naming `where`
/// for an unusable image: empty or unsupported type, an ROI outside it, no pile (uniform image,
/// nothing classified, too small an object), a pile cut by the frame, or a side that cannot be fitted.
ReposeImageResult measure_repose_image(const cv::Mat& image, const ReposeImageOptions& options, std::string_view where,
                                       ReposeImageStages* stages = nullptr);

/// The same for the image file at `path` (read with read_image, so a file that is not an image is
/// an std::invalid_argument naming it).
ReposeImageResult measure_repose_image_file(const std::filesystem::path& path, const ReposeImageOptions& options,
                                            ReposeImageStages* stages = nullptr);

/// Stages (d)-(f) only, for a silhouette such as a renderer's coverage mask: pile where coverage
/// exceeds one half (above 127.5 for 8-bit, so a 0/255 mask; above 0.5 for floating point), then
/// largest object, holes filled, the same apex and toe rule and line fits. No opening is applied
/// (a rendered mask has no noise) and no strays are cut off (a renderer frames only the pile). Lengths in the result are pixels of the mask.
ReposeImageResult measure_silhouette(const cv::Mat& mask, const SideBand& band, std::string_view where);

}  // namespace calbench::imaging
