#include <catch2/catch.hpp>

#include <cmath>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "imaging/render/orthographic.hpp"

using namespace calbench::imaging::render;

TEST_CASE("A sphere seen from afar covers the disc of its radius where it is", "[unit]") {
  Camera camera;
  camera.direction = {0.0, 1.0, 0.0};  // looking along +Y: picture right is +X
  camera.field_width = 0.1;
  camera.width_px = 1000;
  camera.height_px = 800;
  const Sphere s{{0.02, 0.5, -0.01}, 0.01};
  const cv::Mat mask = coverage({s}, camera);
  const double px_per_m = 1000 / 0.1;
  const double expected = M_PI * std::pow(0.01 * px_per_m, 2);
  CHECK(cv::countNonZero(mask) == Approx(expected).epsilon(0.005));
  // Pixel i spans [i, i+1) in picture coordinates; moments count its index.
  const cv::Moments m = cv::moments(mask, true);
  CHECK(m.m10 / m.m00 + 0.5 == Approx(500 + 0.02 * px_per_m).margin(0.05));  // +X is to the right
  CHECK(m.m01 / m.m00 + 0.5 == Approx(400 + 0.01 * px_per_m).margin(0.05));  // below the centre: z < 0
  const cv::Point2d p = project(s.centre, camera);
  CHECK(p.x == Approx(700.0));
  CHECK(p.y == Approx(500.0));
}

TEST_CASE("A nearer sphere hides a farther one and the lit side is brighter", "[unit]") {
  Camera camera;  // along +X
  camera.field_width = 0.1;
  camera.width_px = 400;
  camera.height_px = 400;
  camera.supersampling = 1;
  Lighting light;
  light.toward_light = {-1.0, 0.0, 1.0};  // from the camera side, above
  light.particle_bgr = {200, 200, 200};
  const Sphere far{{0.05, 0.0, 0.0}, 0.02}, near{{-0.05, 0.0, 0.0}, 0.01};
  const cv::Mat both = render({far, near}, camera, light);
  const cv::Mat far_only = render({far}, camera, light);
  const cv::Vec3b centre_both = both.at<cv::Vec3b>(200, 200), centre_far = far_only.at<cv::Vec3b>(200, 200);
  CHECK(centre_both == centre_far);  // the near sphere's centre faces the camera as the far one's does
  const cv::Vec3b top = both.at<cv::Vec3b>(200 - 30, 200), bottom = both.at<cv::Vec3b>(200 + 30, 200);
  CHECK(top[0] > bottom[0] + 40);
  // Outside the spheres: background.
  CHECK(both.at<cv::Vec3b>(5, 5) == cv::Vec3b(235, 235, 235));
  CHECK_THROWS_AS(render({far}, Camera{{0.0, 0.0, 1.0}}), std::invalid_argument);
}
