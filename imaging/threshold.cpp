#include "imaging/threshold.hpp"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

namespace calbench::imaging {

Threshold Threshold::parse(std::string_view text, std::string_view where) {
  if (text == "otsu") return {};
  if (text == "adaptive") return {Method::adaptive, 0.0};
  double level = 0.0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), level);
  if (error != std::errc() || end != text.data() + text.size())
    throw std::invalid_argument(std::string(where) + ": threshold = '" + std::string(text) +
                                "' is not otsu, adaptive or a gray level in [0, 255]");
  if (!(level >= 0.0 && level <= 255.0))
    throw std::invalid_argument(std::string(where) + ": threshold = " + std::string(text) +
                                " is outside the gray levels [0, 255]");
  return {Method::fixed, level};
}

std::string Threshold::to_string() const {
  switch (method) {
    case Method::otsu: return "otsu";
    case Method::adaptive: return "adaptive";
    case Method::fixed: break;
  }
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%g", level_gray);
  return buffer;
}

cv::Mat binarise(const cv::Mat& gray, Polarity pile, const Threshold& threshold, double* level_used,
                 double adaptive_contrast_gray) {
  if (pile == Polarity::automatic) throw std::logic_error("binarise: polarity must be resolved first");
  adaptive_contrast_spec.check(adaptive_contrast_gray, "binarise");
  const int type = pile == Polarity::dark ? cv::THRESH_BINARY_INV : cv::THRESH_BINARY;
  cv::Mat binary;
  switch (threshold.method) {
    case Threshold::Method::fixed: {
      // THRESH_BINARY_INV keeps what is <= level: "at or below" for a dark pile, as documented.
      cv::threshold(gray, binary, threshold.level_gray, 255, type);
      if (level_used) *level_used = threshold.level_gray;
      return binary;
    }
    case Threshold::Method::otsu: {
      const double level = cv::threshold(gray, binary, 0, 255, type | cv::THRESH_OTSU);
      if (level_used) *level_used = level;
      return binary;
    }
    case Threshold::Method::adaptive: break;
  }
  const double scale = std::min(1.0, 256.0 / std::max(gray.cols, gray.rows));
  cv::Mat small;
  if (scale < 1.0)
    cv::resize(gray, small, cv::Size(std::max(1, static_cast<int>(gray.cols * scale + 0.5)),
                                     std::max(1, static_cast<int>(gray.rows * scale + 0.5))),
               0, 0, cv::INTER_AREA);
  else
    small = gray;
  cv::Mat ignored;
  const double global = cv::threshold(small, ignored, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
  const int window = std::max(3, (std::min(small.cols, small.rows) / 6) | 1);
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(window, window));
  cv::Mat local_max, local_min;
  cv::dilate(small, local_max, kernel, cv::Point(-1, -1), 1, cv::BORDER_REPLICATE);
  cv::erode(small, local_min, kernel, cv::Point(-1, -1), 1, cv::BORDER_REPLICATE);
  cv::Mat level(small.size(), CV_32F);
  for (int y = 0; y < small.rows; ++y) {
    const auto* hi = local_max.ptr<uchar>(y);
    const auto* lo = local_min.ptr<uchar>(y);
    auto* t = level.ptr<float>(y);
    for (int x = 0; x < small.cols; ++x)
      t[x] = hi[x] - lo[x] >= adaptive_contrast_gray ? 0.5f * (hi[x] + lo[x]) : static_cast<float>(global);
  }
  cv::GaussianBlur(level, level, cv::Size(0, 0), window / 2.0, window / 2.0, cv::BORDER_REPLICATE);
  cv::Mat full_level;
  cv::resize(level, full_level, gray.size(), 0, 0, cv::INTER_LINEAR);
  cv::Mat gray_f;
  gray.convertTo(gray_f, CV_32F);
  if (pile == Polarity::dark)
    cv::compare(gray_f, full_level, binary, cv::CMP_LE);
  else
    cv::compare(gray_f, full_level, binary, cv::CMP_GT);
  if (level_used) *level_used = global;
  return binary;
}

}  // namespace calbench::imaging
