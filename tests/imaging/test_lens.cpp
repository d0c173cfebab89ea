#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "imaging/image_file.hpp"
#include "imaging/lens.hpp"
#include "imaging/repose_image.hpp"
#include "imaging/synthetic/lens.hpp"
#include "tests/imaging/pile_fixtures.hpp"
#include "tests/support/run_command.hpp"

namespace im = calbench::imaging;
using calbench::test::photograph;
using calbench::test::TemporaryFolder;

namespace {

constexpr double degree = std::numbers::pi / 180.0;

im::CameraModel lens(double k1, double k2) {
  im::CameraModel m;
  m.image_size = {1200, 800};
  m.fx = m.fy = 1100.0;
  m.cx = 600.0;
  m.cy = 400.0;
  m.k1 = k1;
  m.k2 = k2;
  return m;
}

// Twelve views of a 9 x 6 board of 20 mm squares: tilted up to 25 degrees, spread over the frame.
std::vector<std::filesystem::path> checkerboards(const im::CameraModel& camera, const std::filesystem::path& dir) {
  std::vector<std::filesystem::path> files;
  int i = 0;
  for (const double tilt_x : {-25.0, 0.0, 25.0})
    for (const double tilt_y : {-20.0, 20.0})
      for (const double shift : {-1.0, 1.0}) {
        const cv::Vec3d rvec(tilt_x * degree, tilt_y * degree, 0.08 * shift);
        const cv::Vec3d tvec(shift * 70.0 + 20.0 * (tilt_y > 0 ? 1 : -1), (tilt_x / 25.0) * 45.0, 420.0);
        files.push_back(dir / ("board_" + std::to_string(i++) + ".png"));
        im::write_image_atomically(files.back(), im::synthetic::checkerboard_photo(camera, {9, 6}, 20.0, rvec, tvec));
      }
  return files;
}

}  // namespace

TEST_CASE("After calibrating on checkerboards through the same lens, a distorted pile's angles return to the undistorted ones",
          "[unit]") {
  TemporaryFolder dir;
  // Barrel distortion of a wide phone or DSLR lens, and mild pincushion.
  for (const auto& [k1, k2] : {std::pair{-0.20, 0.08}, std::pair{0.10, -0.03}}) {
    INFO("k1 " << k1 << ", k2 " << k2);
    const im::CameraModel truth = lens(k1, k2);
    std::vector<im::CalibrationView> views;
    const im::CameraModel fitted = im::calibrate_camera(checkerboards(truth, dir.path), {9, 6}, 20.0, &views);
    CHECK(fitted.views >= 10);
    CHECK(fitted.rms_px < 0.3);
    // A pile framed low and to the left, as photographs of a bench often are: its base line and
    // right side lie far from the lens's centre, where the distortion bends them most.
    auto spec = photograph(28.0, 32.0, false, 71);
    spec.apex_x_fraction = 0.4;
    spec.base_y_fraction = 0.96;
    spec.margin_fraction = 0.03;
    const cv::Mat ideal = im::synthetic::make_pile_image(spec).image;
    const cv::Mat recorded = im::synthetic::distort_image(ideal, truth);
    const auto reference = im::measure_repose_image(ideal, {}, "ideal");
    const auto bent = im::measure_repose_image(recorded, {}, "distorted");
    const auto corrected = im::measure_repose_image(im::undistort_image(recorded, fitted, "distorted"), {}, "corrected");
    UNSCOPED_INFO("left: ideal " << reference.left.angle_deg << ", distorted " << bent.left.angle_deg << ", corrected "
                                 << corrected.left.angle_deg);
    UNSCOPED_INFO("right: ideal " << reference.right.angle_deg << ", distorted " << bent.right.angle_deg
                                  << ", corrected " << corrected.right.angle_deg);
    // The lens moves at least one side by more than the tolerance; the correction brings both back.
    CHECK(std::max(std::fabs(bent.left.angle_deg - reference.left.angle_deg),
                   std::fabs(bent.right.angle_deg - reference.right.angle_deg)) > 0.4);
    CHECK(std::fabs(corrected.left.angle_deg - reference.left.angle_deg) <= 0.2);
    CHECK(std::fabs(corrected.right.angle_deg - reference.right.angle_deg) <= 0.2);
  }
}

TEST_CASE("A camera model is written as TOML and read back, and a bad camera file names the key", "[unit]") {
  TemporaryFolder dir;
  const auto path = dir.path / "camera.toml";
  im::CameraModel m = lens(-0.2, 0.08);
  m.rms_px = 0.12;
  m.views = 12;
  std::ofstream(path) << im::camera_model_toml(m);
  const auto back = im::read_camera_model(path);
  CHECK(back.image_size == m.image_size);
  CHECK(back.fx == Approx(m.fx));
  CHECK(back.k1 == Approx(m.k1));
  CHECK(back.k2 == Approx(m.k2));
  CHECK(back.views == 12);
  const auto bad = dir.path / "bad.toml";
  std::ofstream(bad) << "fx_px = 1000\nfy_px = 1000\n";
  CHECK_THROWS_WITH(im::read_camera_model(bad), Catch::Contains("bad.toml") && Catch::Contains("missing"));
  std::ofstream(bad) << im::camera_model_toml(m) << "k4 = 0.1\n";
  CHECK_THROWS_WITH(im::read_camera_model(bad), Catch::Contains("unknown key 'k4'"));
  const cv::Mat small(400, 600, CV_8UC3, cv::Scalar(0, 0, 0));
  CHECK_THROWS_WITH(im::undistort_image(small, m, "small.png"), Catch::Contains("small.png") && Catch::Contains("600 x 400"));
  CHECK_THROWS_WITH(im::parse_pattern("9-6", "--pattern"), Catch::Contains("--pattern") && Catch::Contains("9x6"));
}

TEST_CASE("calbench image calibrate writes a camera model and --camera undistorts before measuring", "[cli]") {
  using calbench::test::run_calbench;
  TemporaryFolder dir;
  const im::CameraModel truth = lens(-0.20, 0.08);
  std::string boards;
  for (const auto& file : checkerboards(truth, dir.path)) boards += " " + file.string();
  const auto blank = dir.path / "lens_cap.png";  // a frame without the board: listed, not used
  im::write_image_atomically(blank, cv::Mat(800, 1200, CV_8UC3, cv::Scalar(90, 90, 90)));
  const auto camera = dir.path / "camera.toml";
  const auto c = run_calbench("image calibrate" + boards + " " + blank.string() + " --pattern 9x6 --square-mm 20 --out " +
                              camera.string() + " --json");
  INFO(c.err);
  REQUIRE(c.status == 0);
  const auto cj = nlohmann::json::parse(c.out);
  CHECK(cj["views"] == 12);
  CHECK(cj["rms_reprojection_px"].get<double>() < 0.3);
  REQUIRE(cj["not_found"].size() == 1);
  CHECK(cj["not_found"][0]["file"] == blank.string());
  CHECK(std::filesystem::exists(camera));

  auto spec = photograph(28.0, 32.0, false, 71);
  spec.apex_x_fraction = 0.4;
  spec.base_y_fraction = 0.96;
  spec.margin_fraction = 0.03;
  const cv::Mat ideal = im::synthetic::make_pile_image(spec).image;
  const auto reference = im::measure_repose_image(ideal, {}, "ideal");
  const auto photo = dir.path / "pile.png";
  im::write_image_atomically(photo, im::synthetic::distort_image(ideal, truth));
  const auto r = run_calbench("image " + photo.string() + " --camera " + camera.string() + " --json");
  INFO(r.err);
  REQUIRE(r.status == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["images"][0]["undistorted"] == true);
  CHECK(j["camera"]["rms_reprojection_px"].get<double>() < 0.3);
  CHECK(std::fabs(j["images"][0]["left_deg"].get<double>() - reference.left.angle_deg) <= 0.2);
  CHECK(std::fabs(j["images"][0]["right_deg"].get<double>() - reference.right.angle_deg) <= 0.2);

  // A photograph of another size than the model's, and a malformed pattern: errors naming them.
  const auto small = dir.path / "small.png";
  im::write_image_atomically(small, cv::Mat(400, 600, CV_8UC3, cv::Scalar(200, 200, 200)));
  const auto wrong = run_calbench("image " + small.string() + " --camera " + camera.string());
  CHECK(wrong.status == 2);
  CHECK_THAT(wrong.err, Catch::Contains("small.png") && Catch::Contains("1200 x 800"));
  const auto pattern = run_calbench("image calibrate" + boards + " --pattern 9-6 --square-mm 20 --out " +
                                    (dir.path / "other.toml").string());
  CHECK(pattern.status == 2);
  CHECK_THAT(pattern.err, Catch::Contains("--pattern"));
  CHECK(!std::filesystem::exists(dir.path / "other.toml"));
}
