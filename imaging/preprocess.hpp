#pragma once
// Stages (a) preprocessing and (b) grayscale of the paper's Figure 6: what happens to a photograph
// before it is binarised. Region of interest and working scale are applied by repose_image.hpp;
// this file holds the parts that decide what is pile and what is background.
#include <string_view>

#include <opencv2/core.hpp>

#include "imaging/parameter.hpp"

namespace calbench::imaging {

/// Which way round pile and background are. `dark` (pile darker than the background) is the
/// default of a pile photographed against a light backdrop and of the rendered views; `light` is a
/// light pile on a dark base; `automatic` (config keyword "auto") decides per image.
enum class Polarity { dark, light, automatic };

/// "dark", "light" or "auto"; throws std::invalid_argument naming `where`, the value and the choices.
Polarity parse_polarity(std::string_view text, std::string_view where);
std::string_view to_string(Polarity polarity);

/// The polarity of `gray` (8-bit): dark if most of the background band is brighter than Otsu's
/// level of the whole image, light otherwise. The background band is the top 8% of rows and the
/// outer 8% of columns over the upper half of the frame: a pile standing on the base line of a
/// framed photograph never fills the upper corners, whereas the bottom of the frame may be the base.
Polarity detect_polarity(const cv::Mat& gray);

/// How uneven lighting is removed before thresholding. `off` leaves the image as it is.
/// `polynomial` models the light falling on the background as a smooth surface and divides it out:
/// with reflectance R and illumination L(x, y) a pixel reads I = R L, so
///
///     I_corrected = I * mean(L) / L(x, y),   L(x, y) = sum_{i+j<=2} c_ij u^i v^j,
///
/// u, v the pixel position scaled to [0, 1]. L is fitted by least squares to the pixels classified
/// as background (Otsu's method on a copy reduced to at most 256 px), then the classification is
/// repeated on the corrected copy and L refitted, three times, so that a gradient strong enough to
/// fool the first classification is still found. The quadratic is a choice: it follows a lamp's
/// fall-off and a tilted backdrop yet cannot bend into the pile, which covers much of the frame.
/// (A morphological background, the other classic, needs a window larger than the object, and a
/// pile fills most of the image.)
enum class IlluminationCorrection { off, polynomial };

/// "off" or "polynomial"; throws std::invalid_argument naming `where`, the value and the choices.
IlluminationCorrection parse_illumination(std::string_view text, std::string_view where);
std::string_view to_string(IlluminationCorrection correction);

/// `gray` (8-bit) with the illumination corrected for a pile of the given (resolved) polarity.
cv::Mat correct_illumination(const cv::Mat& gray, Polarity pile, IlluminationCorrection correction);

inline constexpr ParameterSpec denoise_sigma_spec{
    "denoise_sigma_px", "px", 1.0, 0.0, 20.0,
    "standard deviation of the Gaussian smoothing at the working scale (0: none); removes sensor noise and JPEG blocks"};

/// Gaussian smoothing with standard deviation `sigma_px` (0 returns the image unchanged).
cv::Mat denoise(const cv::Mat& image, double sigma_px);

/// Luminance (ITU-R BT.601 weights, as OpenCV and MATLAB rgb2gray use) of an 8-bit image of 1, 3
/// (BGR) or 4 (BGRA) channels.
cv::Mat to_grayscale(const cv::Mat& image);

}  // namespace calbench::imaging
