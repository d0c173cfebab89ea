#pragma once
// Reading photographs and writing stage images. Every failure names the file, because a batch of
// twenty photographs (the paper repeats the physical test 20 times) must say which one is bad.
#include <filesystem>

#include <opencv2/core.hpp>

namespace calbench::imaging {

/// The image at `path` as decoded by OpenCV (8- or 16-bit, 1, 3 or 4 channels). Throws std::invalid_argument naming the file if it does not exist, cannot be read or
/// is not an image format OpenCV can decode.
cv::Mat read_image(const std::filesystem::path& path);

/// As read_image, but a JPEG larger than `longest_px` along its longer side is decoded at 1/2, 1/4
/// or 1/8 of its size (the largest reduction that keeps at least `longest_px`), which libjpeg does
/// in the DCT domain at a fraction of the cost of a full decode. `original` receives the size of
/// the full image (after EXIF rotation), so that positions can be given in its pixels. Other
/// formats, or `longest_px` <= 0, are decoded in full.
cv::Mat read_image_reduced(const std::filesystem::path& path, double longest_px, cv::Size& original);

/// Encodes `image` in the format its extension names (.png, .jpg, .tif, ...) and writes it through
/// a temporary file in the same folder and a rename, so a reader never sees a half-written image
/// and a failed write leaves no file behind. Throws std::invalid_argument for an extension OpenCV
/// cannot encode and std::runtime_error if the folder cannot be written.
void write_image_atomically(const std::filesystem::path& path, const cv::Mat& image);

}  // namespace calbench::imaging
