#include "imaging/image_file.hpp"

#include "common/atomic_file.hpp"

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

#include <opencv2/imgcodecs.hpp>

namespace calbench::imaging {

namespace {

std::vector<uchar> read_bytes(const std::filesystem::path& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(path, ec)) throw std::invalid_argument("'" + path.string() + "': no such file");
  if (fs::is_directory(path, ec)) throw std::invalid_argument("'" + path.string() + "' is a folder, not an image file");
  // Decoding from memory separates "cannot read" from "not an image", which imread conflates.
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument("'" + path.string() + "': cannot be read");
  std::vector<uchar> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (bytes.empty()) throw std::invalid_argument("'" + path.string() + "' is empty, not an image");
  return bytes;
}

cv::Mat decode(const std::vector<uchar>& bytes, int flags, const std::filesystem::path& path) {
  cv::Mat image;
  try {
    image = cv::imdecode(bytes, flags);
  } catch (const cv::Exception& e) {
    throw std::invalid_argument("'" + path.string() + "' is not an image OpenCV can decode (" + e.what() + ")");
  }
  if (image.empty())
    throw std::invalid_argument("'" + path.string() +
                                "' is not an image OpenCV can decode (expected PNG, JPEG, TIFF, BMP, ...)");
  return image;
}

// Width and height from a JPEG's start-of-frame segment, or an empty size if `bytes` is not a
// JPEG whose frame header can be found.
cv::Size jpeg_size(const std::vector<uchar>& bytes) {
  if (bytes.size() < 4 || bytes[0] != 0xFF || bytes[1] != 0xD8) return {};
  std::size_t i = 2;
  while (i + 9 < bytes.size()) {
    if (bytes[i] != 0xFF) return {};
    const uchar marker = bytes[i + 1];
    if (marker == 0xFF) {  // fill byte
      ++i;
      continue;
    }
    const std::size_t length = (static_cast<std::size_t>(bytes[i + 2]) << 8) | bytes[i + 3];
    const bool start_of_frame = marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
    if (start_of_frame)
      return {(bytes[i + 7] << 8) | bytes[i + 8], (bytes[i + 5] << 8) | bytes[i + 6]};
    if (marker == 0xDA || length < 2) return {};  // image data before any frame header
    i += 2 + length;
  }
  return {};
}

}  // namespace

cv::Mat read_image(const std::filesystem::path& path) {
  return decode(read_bytes(path), cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR, path);
}

cv::Mat read_image_reduced(const std::filesystem::path& path, double longest_px, cv::Size& original) {
  const std::vector<uchar> bytes = read_bytes(path);
  const cv::Size stored = jpeg_size(bytes);
  int reduction = 1;
  if (longest_px > 0.0 && stored.area() > 0)
    for (const int r : {8, 4, 2})
      if ((std::max(stored.width, stored.height) + r - 1) / r >= longest_px) {
        reduction = r;
        break;
      }
  if (reduction > 1) {
    const int flag = reduction == 8 ? cv::IMREAD_REDUCED_COLOR_8
                     : reduction == 4 ? cv::IMREAD_REDUCED_COLOR_4
                                      : cv::IMREAD_REDUCED_COLOR_2;
    cv::Mat image = decode(bytes, flag, path);
    const auto matches = [&](int w, int h) {
      return std::abs(image.cols - (w + reduction - 1) / reduction) <= 1 &&
             std::abs(image.rows - (h + reduction - 1) / reduction) <= 1;
    };
    if (matches(stored.width, stored.height)) {
      original = stored;
      return image;
    }
    if (matches(stored.height, stored.width)) {  // turned by its EXIF orientation
      original = {stored.height, stored.width};
      return image;
    }
  }
  cv::Mat image = decode(bytes, cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR, path);
  original = image.size();
  return image;
}

void write_image_atomically(const std::filesystem::path& path, const cv::Mat& image) {
  std::vector<uchar> bytes;
  bool encoded = false;
  try {
    encoded = cv::imencode(path.extension().string(), image, bytes);
  } catch (const cv::Exception& e) {
    throw std::invalid_argument("cannot encode '" + path.string() + "': " + e.what());
  }
  if (!encoded) throw std::invalid_argument("cannot encode '" + path.string() + "' in the format of its extension");
  common::write_file_atomically(path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

}  // namespace calbench::imaging
