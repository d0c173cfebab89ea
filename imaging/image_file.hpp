#pragma once
// Reading photographs and writing stage images. Every failure names the file, because a batch of
// twenty photographs (the paper repeats the physical test 20 times) must say which one is bad.
#include <filesystem>

#include <opencv2/core.hpp>

namespace calbench::imaging {

/// The image at `path` as decoded by OpenCV (8- or 16-bit, 1, 3 or 4 channels). Throws std::invalid_argument naming the file if it does not exist, cannot be read or
/// is not an image format OpenCV can decode.
cv::Mat read_image(const std::filesystem::path& path);

/// Encodes `image` in the format its extension names (.png, .jpg, .tif, ...) and writes it through
/// a temporary file in the same folder and a rename, so a reader never sees a half-written image
/// and a failed write leaves no file behind. Throws std::invalid_argument for an extension OpenCV
/// cannot encode and std::runtime_error if the folder cannot be written.
void write_image_atomically(const std::filesystem::path& path, const cv::Mat& image);

}  // namespace calbench::imaging
