#include "imaging/render/orthographic.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

namespace calbench::imaging::render {
namespace {

using V = std::array<double, 3>;
double dot(const V& a, const V& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
V cross(const V& a, const V& b) { return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]}; }
V normalised(const V& a) {
  const double n = std::sqrt(dot(a, a));
  if (!(n > 0)) throw std::invalid_argument("render: a camera or light direction must not be zero");
  return {a[0] / n, a[1] / n, a[2] / n};
}

// The camera frame: depth along the view, right and up in the picture.
struct Frame {
  V forward, right, up;
  double px_per_m, cx, cy;
  int width, height;
};

Frame frame_of(const Camera& c, int scale) {
  if (c.width_px < 1 || c.height_px < 1 || !(c.field_width > 0) || c.supersampling < 1)
    throw std::invalid_argument("render: the camera needs a positive size, field width and supersampling");
  Frame f;
  f.forward = normalised(c.direction);
  f.right = cross(f.forward, {0.0, 0.0, 1.0});
  if (dot(f.right, f.right) < 1e-12) throw std::invalid_argument("render: the camera must not look straight up or down");
  f.right = normalised(f.right);
  f.up = cross(f.right, f.forward);
  f.width = c.width_px * scale;
  f.height = c.height_px * scale;
  f.px_per_m = f.width / c.field_width;
  f.cx = 0.5 * f.width - f.px_per_m * dot(c.look_at, f.right);
  f.cy = 0.5 * f.height + f.px_per_m * dot(c.look_at, f.up);
  return f;
}

// Calls paint(x, y, depth, normal) for every pixel centre a sphere covers, nearest first wins via
// the depth buffer the caller keeps.
template <class Paint>
void rasterise(const std::vector<Sphere>& spheres, const Frame& f, Paint&& paint) {
  for (const auto& s : spheres) {
    const double u = f.cx + f.px_per_m * dot(s.centre, f.right);
    const double v = f.cy - f.px_per_m * dot(s.centre, f.up);
    const double depth = dot(s.centre, f.forward);
    const double r = s.radius * f.px_per_m;
    const int x0 = std::max(0, static_cast<int>(std::floor(u - r))), x1 = std::min(f.width - 1, static_cast<int>(std::ceil(u + r)));
    const int y0 = std::max(0, static_cast<int>(std::floor(v - r))), y1 = std::min(f.height - 1, static_cast<int>(std::ceil(v + r)));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const double dx = (x + 0.5 - u) / r, dy = (y + 0.5 - v) / r;
        const double rho2 = dx * dx + dy * dy;
        if (rho2 > 1.0) continue;
        const double dz = std::sqrt(1.0 - rho2);  // toward the camera, in radii
        const V normal{dx * f.right[0] - dy * f.up[0] - dz * f.forward[0], dx * f.right[1] - dy * f.up[1] - dz * f.forward[1],
                       dx * f.right[2] - dy * f.up[2] - dz * f.forward[2]};
        paint(x, y, depth - dz * s.radius, normal);
      }
  }
}

}  // namespace

cv::Point2d project(const std::array<double, 3>& point, const Camera& camera) {
  const Frame f = frame_of(camera, 1);
  return {f.cx + f.px_per_m * dot(point, f.right), f.cy - f.px_per_m * dot(point, f.up)};
}

cv::Mat render(const std::vector<Sphere>& spheres, const Camera& camera, const Lighting& lighting) {
  const int k = camera.supersampling;
  const Frame f = frame_of(camera, k);
  const V light = normalised(lighting.toward_light);
  cv::Mat depth(f.height, f.width, CV_64F, cv::Scalar(std::numeric_limits<double>::infinity()));
  cv::Mat image(f.height, f.width, CV_8UC3, lighting.background_bgr);
  rasterise(spheres, f, [&](int x, int y, double z, const V& normal) {
    double& nearest = depth.at<double>(y, x);
    if (z >= nearest) return;
    nearest = z;
    const double shade = lighting.ambient + (1.0 - lighting.ambient) * std::max(0.0, dot(normal, light));
    auto& px = image.at<cv::Vec3b>(y, x);
    for (int c = 0; c < 3; ++c) px[c] = cv::saturate_cast<uchar>(lighting.particle_bgr[c] * shade);
  });
  if (k == 1) return image;
  cv::Mat out;
  cv::resize(image, out, cv::Size(camera.width_px, camera.height_px), 0, 0, cv::INTER_AREA);
  return out;
}

cv::Mat coverage(const std::vector<Sphere>& spheres, const Camera& camera) {
  const Frame f = frame_of(camera, 1);
  cv::Mat mask(f.height, f.width, CV_8U, cv::Scalar(0));
  rasterise(spheres, f, [&](int x, int y, double, const V&) { mask.at<uchar>(y, x) = 255; });
  return mask;
}

}  // namespace calbench::imaging::render
