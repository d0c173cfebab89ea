// How long the imaging pipeline takes on a large photograph (default 6000 x 4000 px, 24 MP): a
// synthetic pile with known angles, JPEG-encoded as a camera would write it, then decoded and
// measured at the default working scale and at full resolution. Prints the timings and the error
// of each angle. `calbench_imaging_benchmark [WIDTH HEIGHT [REPEATS]]`.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "imaging/repose_image.hpp"
#include "imaging/synthetic/pile_image.hpp"

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

}  // namespace

int main(int argc, char** argv) {
  namespace im = calbench::imaging;
  const int width = argc > 2 ? std::atoi(argv[1]) : 6000, height = argc > 2 ? std::atoi(argv[2]) : 4000;
  const int repeats = argc > 3 ? std::max(1, std::atoi(argv[3])) : 3;

  // Drawn at a quarter of the size (the generator works in floating point) and enlarged: the
  // enlargement scales both axes alike, so the true angles are kept.
  im::synthetic::PileImageSpec spec;
  spec.width_px = width / 4;
  spec.height_px = height / 4;
  spec.left_angle_deg = 26.0;
  spec.right_angle_deg = 28.0;
  spec.bump_radius_min_px = 2.0;
  spec.bump_radius_max_px = 6.0;
  spec.bump_spacing_px = 5.0;
  spec.interior_stalks = 400;
  spec.interior_holes = 30;
  spec.toe_particles = 5;
  spec.illumination_gradient = 0.35;
  spec.textured_background = true;
  spec.clutter = true;
  const auto synthetic = im::synthetic::make_pile_image(spec);
  cv::Mat photo;
  cv::resize(synthetic.image, photo, cv::Size(width, height), 0, 0, cv::INTER_CUBIC);
  cv::Mat noise(photo.size(), CV_16SC3);
  cv::randn(noise, 0, 4);
  cv::Mat noisy;
  cv::add(photo, noise, noisy, cv::noArray(), CV_8UC3);
  std::vector<uchar> jpeg;
  cv::imencode(".jpg", noisy, jpeg, {cv::IMWRITE_JPEG_QUALITY, 90});
  std::printf("image %d x %d px (%.1f MP), JPEG %.1f MB, true angles left %.2f right %.2f deg\n", width, height,
              width * static_cast<double>(height) / 1e6, jpeg.size() / 1e6, spec.left_angle_deg, spec.right_angle_deg);

  // As `calbench image` sees it: from the file, where a JPEG is decoded at a reduced size if the
  // working scale allows.
  const auto file = std::filesystem::temp_directory_path() / "calbench_imaging_benchmark.jpg";
  {
    std::ofstream out(file, std::ios::binary);
    out.write(reinterpret_cast<const char*>(jpeg.data()), static_cast<std::streamsize>(jpeg.size()));
  }
  {
    // CPU time beside wall time: on a shared machine the wall time depends on the other load.
    double best = 1e9, best_cpu = 1e9;
    im::ReposeImageResult r;
    for (int i = 0; i < repeats; ++i) {
      const auto t0 = Clock::now();
      const std::clock_t c0 = std::clock();
      r = im::measure_repose_image_file(file, {});
      best = std::min(best, seconds_since(t0));
      best_cpu = std::min(best_cpu, static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC);
    }
    std::printf("from the file, default options: read, decode and measure %.3f s wall, %.3f s CPU (best of %d)  left %.3f (%+.3f)  right %.3f (%+.3f) deg\n",
                best, best_cpu, repeats, r.left.angle_deg, r.left.angle_deg - spec.left_angle_deg, r.right.angle_deg,
                r.right.angle_deg - spec.right_angle_deg);
  }
  std::filesystem::remove(file);

  for (const double working : {im::working_max_spec.default_value, 0.0}) {
    im::ReposeImageOptions options;
    options.working_max_px = working;
    double best_decode = 1e9, best_measure = 1e9;
    im::ReposeImageResult r;
    for (int i = 0; i < repeats; ++i) {
      const auto t0 = Clock::now();
      const cv::Mat decoded = cv::imdecode(jpeg, cv::IMREAD_COLOR);
      best_decode = std::min(best_decode, seconds_since(t0));
      const auto t1 = Clock::now();
      r = im::measure_repose_image(decoded, options, "benchmark");
      best_measure = std::min(best_measure, seconds_since(t1));
    }
    std::printf("working_max_px %-6g decode %.3f s  measure %.3f s  (best of %d)  left %.3f (%+.3f)  right %.3f (%+.3f) deg\n",
                working, best_decode, best_measure, repeats, r.left.angle_deg, r.left.angle_deg - spec.left_angle_deg,
                r.right.angle_deg, r.right.angle_deg - spec.right_angle_deg);
  }
  return 0;
}
