#include "imaging/image_file.hpp"

#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <unistd.h>

namespace calbench::imaging {

cv::Mat read_image(const std::filesystem::path& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(path, ec)) throw std::invalid_argument("'" + path.string() + "': no such file");
  if (fs::is_directory(path, ec)) throw std::invalid_argument("'" + path.string() + "' is a folder, not an image file");
  // Decoding from memory separates "cannot read" from "not an image", which imread conflates.
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument("'" + path.string() + "': cannot be read");
  const std::vector<uchar> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (bytes.empty()) throw std::invalid_argument("'" + path.string() + "' is empty, not an image");
  cv::Mat image;
  try {
    image = cv::imdecode(bytes, cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR);
  } catch (const cv::Exception& e) {
    throw std::invalid_argument("'" + path.string() + "' is not an image OpenCV can decode (" + e.what() + ")");
  }
  if (image.empty())
    throw std::invalid_argument("'" + path.string() +
                                "' is not an image OpenCV can decode (expected PNG, JPEG, TIFF, BMP, ...)");
  return image;
}

void write_image_atomically(const std::filesystem::path& path, const cv::Mat& image) {
  namespace fs = std::filesystem;
  std::vector<uchar> bytes;
  bool encoded = false;
  try {
    encoded = cv::imencode(path.extension().string(), image, bytes);
  } catch (const cv::Exception& e) {
    throw std::invalid_argument("cannot encode '" + path.string() + "': " + e.what());
  }
  if (!encoded) throw std::invalid_argument("cannot encode '" + path.string() + "' in the format of its extension");
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  std::error_code ec;
  fs::create_directories(dir, ec);
  std::string tmp_name = path.filename().string();
  tmp_name.insert(tmp_name.begin(), '.');
  tmp_name.append(".tmp").append(std::to_string(::getpid()));
  const fs::path tmp = dir / tmp_name;
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    out.flush();
    if (!out) {
      fs::remove(tmp, ec);
      throw std::runtime_error("cannot write '" + path.string() + "'");
    }
  }
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw std::runtime_error("cannot write '" + path.string() + "': " + ec.message());
  }
}

}  // namespace calbench::imaging
