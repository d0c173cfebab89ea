#include "imaging/preprocess.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include <Eigen/Dense>
#include <opencv2/imgproc.hpp>

namespace calbench::imaging {

Polarity parse_polarity(std::string_view text, std::string_view where) {
  if (text == "dark") return Polarity::dark;
  if (text == "light") return Polarity::light;
  if (text == "auto") return Polarity::automatic;
  throw std::invalid_argument(std::string(where) + ": polarity = '" + std::string(text) +
                              "' is not one of dark (pile darker than the background), light, auto");
}

std::string_view to_string(Polarity polarity) {
  switch (polarity) {
    case Polarity::dark: return "dark";
    case Polarity::light: return "light";
    case Polarity::automatic: return "auto";
  }
  return "auto";
}

IlluminationCorrection parse_illumination(std::string_view text, std::string_view where) {
  if (text == "off") return IlluminationCorrection::off;
  if (text == "polynomial") return IlluminationCorrection::polynomial;
  throw std::invalid_argument(std::string(where) + ": illumination = '" + std::string(text) +
                              "' is not one of off, polynomial");
}

std::string_view to_string(IlluminationCorrection correction) {
  return correction == IlluminationCorrection::off ? "off" : "polynomial";
}

namespace {

// A copy of `gray` with at most `max_side` pixels along its longer side, by area averaging.
cv::Mat reduced(const cv::Mat& gray, int max_side) {
  const double scale = std::min(1.0, static_cast<double>(max_side) / std::max(gray.cols, gray.rows));
  if (scale >= 1.0) return gray.clone();
  cv::Mat small;
  cv::resize(gray, small, cv::Size(std::max(1, static_cast<int>(gray.cols * scale + 0.5)),
                                   std::max(1, static_cast<int>(gray.rows * scale + 0.5))),
             0, 0, cv::INTER_AREA);
  return small;
}

double otsu_level(const cv::Mat& gray) {
  cv::Mat ignored;
  return cv::threshold(gray, ignored, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
}

}  // namespace

Polarity detect_polarity(const cv::Mat& gray) {
  const cv::Mat small = reduced(gray, 256);
  const double level = otsu_level(small);
  const int band_rows = std::max(1, small.rows * 8 / 100), band_cols = std::max(1, small.cols * 8 / 100);
  long bright = 0, total = 0;
  for (int y = 0; y < small.rows / 2 + 1 && y < small.rows; ++y) {
    const auto* row = small.ptr<uchar>(y);
    for (int x = 0; x < small.cols; ++x) {
      if (y >= band_rows && x >= band_cols && x < small.cols - band_cols) continue;
      bright += row[x] > level;
      ++total;
    }
  }
  return 2 * bright >= total ? Polarity::dark : Polarity::light;
}

cv::Mat correct_illumination(const cv::Mat& gray, Polarity pile, IlluminationCorrection correction) {
  if (correction == IlluminationCorrection::off) return gray;
  if (pile == Polarity::automatic) throw std::logic_error("correct_illumination: polarity must be resolved first");
  const cv::Mat small = reduced(gray, 256);
  cv::Mat small_f;
  small.convertTo(small_f, CV_32F);
  cv::Mat corrected = small.clone();
  cv::Mat surface(small.size(), CV_32F, cv::Scalar(1.0f));
  const int n_terms = 6;
  for (int iteration = 0; iteration < 3; ++iteration) {
    cv::Mat background;
    cv::threshold(corrected, background, 0, 255,
                  (pile == Polarity::dark ? cv::THRESH_BINARY : cv::THRESH_BINARY_INV) | cv::THRESH_OTSU);
    // Pixels next to the pile's edge mix both classes; two pixels of erosion keep them out.
    cv::erode(background, background, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(5, 5)));
    const int count = cv::countNonZero(background);
    if (count < std::max(n_terms * 4, static_cast<int>(small.total() / 20))) break;  // too little background to model
    Eigen::MatrixXd design(count, n_terms);
    Eigen::VectorXd intensity(count);
    int k = 0;
    for (int y = 0; y < small.rows; ++y) {
      const auto* mask = background.ptr<uchar>(y);
      const auto* value = small_f.ptr<float>(y);
      const double v = (y + 0.5) / small.rows;
      for (int x = 0; x < small.cols; ++x) {
        if (!mask[x]) continue;
        const double u = (x + 0.5) / small.cols;
        design.row(k) << 1.0, u, v, u * u, u * v, v * v;
        intensity(k) = value[x];
        ++k;
      }
    }
    const Eigen::VectorXd c = design.colPivHouseholderQr().solve(intensity);
    const double mean_level = intensity.mean();
    for (int y = 0; y < small.rows; ++y) {
      auto* s = surface.ptr<float>(y);
      const double v = (y + 0.5) / small.rows;
      for (int x = 0; x < small.cols; ++x) {
        const double u = (x + 0.5) / small.cols;
        const double fitted = c(0) + c(1) * u + c(2) * v + c(3) * u * u + c(4) * u * v + c(5) * v * v;
        s[x] = static_cast<float>(mean_level / std::max(fitted, 1.0));
      }
    }
    cv::multiply(small_f, surface, corrected, 1.0, CV_8U);
  }
  // The factor surface is smooth, so bilinear enlargement of the reduced copy loses nothing and
  // costs one pass over the full image instead of a polynomial per pixel.
  cv::Mat factor;
  cv::resize(surface, factor, gray.size(), 0, 0, cv::INTER_LINEAR);
  cv::Mat out;
  cv::multiply(gray, factor, out, 1.0, CV_8U);
  return out;
}

cv::Mat denoise(const cv::Mat& image, double sigma_px) {
  if (sigma_px <= 0.0) return image;
  cv::Mat out;
  cv::GaussianBlur(image, out, cv::Size(0, 0), sigma_px, sigma_px, cv::BORDER_REPLICATE);
  return out;
}

cv::Mat to_grayscale(const cv::Mat& image) {
  cv::Mat gray;
  switch (image.channels()) {
    case 1: return image;
    case 3: cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY); return gray;
    case 4: cv::cvtColor(image, gray, cv::COLOR_BGRA2GRAY); return gray;
    default: throw std::invalid_argument("an image of " + std::to_string(image.channels()) + " channels (expected 1, 3 or 4)");
  }
}

}  // namespace calbench::imaging
