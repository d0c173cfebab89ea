#pragma once
// Stage (d) of the paper's Figure 6, binarisation: which pixels belong to the pile.
#include <string>
#include <string_view>

#include <opencv2/core.hpp>

#include "imaging/parameter.hpp"
#include "imaging/preprocess.hpp"

namespace calbench::imaging {

/// How a gray level becomes pile or background. Config keyword `threshold`:
///  - "otsu" (default): the level that maximises the between-class variance of the histogram,
///    sigma_B^2(t) = w0(t) w1(t) (mu0(t) - mu1(t))^2 [otsu1979]; right for a pile against an evenly
///    lit (or corrected) background, which is what the illumination correction provides;
///  - "adaptive": a level that varies over the image, for lighting the quadratic correction cannot
///    follow. Bernsen's rule [bernsen1986], T = (max + min) / 2 over a window, where the window's
///    contrast max - min is at least `adaptive_contrast_gray`, and Otsu's level elsewhere (inside the
///    pile and far out in the background a window sees one class only, where Bernsen's midpoint
///    would split noise). Windows are 1/6 of the frame, evaluated on a copy reduced to at most
///    256 px and the level surface smoothed and enlarged, so the cost does not grow with the window;
///  - a number in [0, 255]: a fixed gray level of the grayscale stage; with dark polarity the pile
///    is what is at or below it, with light polarity what is above it.
/// otsu1979: N. Otsu, IEEE Trans. SMC 9 (1979) 62-66. bernsen1986: J. Bernsen, Proc. 8th ICPR (1986) 1251-1255.
struct Threshold {
  enum class Method { otsu, adaptive, fixed };
  Method method = Method::otsu;
  double level_gray = 0.0;  ///< [gray] for Method::fixed

  /// "otsu", "adaptive" or a number in [0, 255]; throws std::invalid_argument naming `where`.
  static Threshold parse(std::string_view text, std::string_view where);
  std::string to_string() const;
};

inline constexpr ParameterSpec adaptive_contrast_spec{
    "adaptive_contrast_gray", "gray", 30.0, 1.0, 255.0,
    "least max - min in a window for the adaptive threshold to use its own midpoint there"};

/// The binarised image: 255 where `gray` (8-bit, illumination already corrected) is pile, 0 where
/// it is background, for a pile of the given resolved polarity. `level_used` receives the global
/// level (Otsu's, the fixed one, or for adaptive the Otsu level used in low-contrast windows).
cv::Mat binarise(const cv::Mat& gray, Polarity pile, const Threshold& threshold, double* level_used = nullptr,
                 double adaptive_contrast_gray = adaptive_contrast_spec.default_value);

}  // namespace calbench::imaging
