// The high-speed-film tracker (imaging/track/): centroids of rendered particles against their
// projected centres, and free-flight fits against bounces with known velocities.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include "imaging/preprocess.hpp"
#include "imaging/render/orthographic.hpp"
#include "imaging/track/centroid.hpp"
#include "imaging/track/flight.hpp"

using namespace calbench::imaging;

namespace {

render::Camera side_camera() {
  render::Camera c;
  c.direction = {0.0, 1.0, 0.0};
  c.look_at = {0.0, 0.0, 0.0};
  c.field_width = 0.064;  // 0.2 mm per pixel, as the drop test's camera
  c.width_px = 320;
  c.height_px = 240;
  c.supersampling = 2;
  return c;
}

cv::Mat noisy_gray(const cv::Mat& bgr, double sd, std::uint64_t seed) {
  cv::Mat gray = to_grayscale(bgr), n(gray.size(), CV_16S), sum;
  cv::RNG rng(seed);
  rng.fill(n, cv::RNG::NORMAL, 0.0, sd);
  gray.convertTo(sum, CV_16S);
  sum += n;
  sum.convertTo(gray, CV_8U);
  return gray;
}

// A bounce: free fall reaching the plate at t_c with vertical velocity -v0, leaving it with +e v0,
// horizontal velocity vx before and ux after; sampled at `fps` from phase, with Gaussian noise.
std::vector<track::TrackedPoint> bounce(double t_c, double v0, double e, double vx, double ux, double fps, double noise,
                                        std::uint64_t seed, int frames_before = 20, int frames_after = 20) {
  const double g = 9.81, z_c = 5e-3;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0.0, noise);
  std::vector<track::TrackedPoint> out;
  const double first = std::ceil((t_c - frames_before / fps) * fps) / fps;
  for (int k = 0; k < frames_before + frames_after; ++k) {
    const double t = first + k / fps, s = t - t_c;
    const double z = s < 0 ? z_c - v0 * s - 0.5 * g * s * s : z_c + e * v0 * s - 0.5 * g * s * s;
    const double x = s < 0 ? vx * s : ux * s;
    out.push_back({t, x + n(rng), z + n(rng)});
  }
  return out;
}

}  // namespace

namespace {

struct Errors {
  double worst = 0.0, mean_x = 0.0, mean_y = 0.0, sd = 0.0;
};

// Centroid errors (tracked - projected centre) over a set of frames.
Errors errors_of(const std::vector<cv::Point2d>& d) {
  Errors e;
  for (const auto& p : d) {
    e.worst = std::max(e.worst, std::hypot(p.x, p.y));
    e.mean_x += p.x / d.size();
    e.mean_y += p.y / d.size();
  }
  for (const auto& p : d) e.sd += (std::pow(p.x - e.mean_x, 2) + std::pow(p.y - e.mean_y, 2)) / (d.size() - 1);
  e.sd = std::sqrt(e.sd);
  return e;
}

render::Lighting flat_light() {
  render::Lighting l;
  l.ambient = 1.0;  // every particle pixel the same shade
  return l;
}

}  // namespace

TEST_CASE("The centroid of a rendered sphere is its projected centre within a tenth of a pixel", "[unit]") {
  // A disc 25 px across: the pixel quantisation of its edge scatters the binary centroid by about
  // 0.05 px (measured; up to 0.16 px). With flat shading the edge is symmetric; with the default Lambert shading the antialiased edge
  // of the lit side is lighter, so a threshold between particle and backdrop erodes it: a constant
  // shift of the centroid towards the shadow (measured 0.1-0.2 px), the same in every frame, which
  // a velocity does not see. What matters for the fits is the scatter, not the shift.
  const auto camera = side_camera();
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> shift(-0.01, 0.01);
  std::vector<cv::Point2d> flat, shaded;
  for (int i = 0; i < 20; ++i) {
    const std::array<double, 3> centre{shift(rng), 0.0, shift(rng)};
    const cv::Point2d truth = render::project(centre, camera);
    for (bool lit : {false, true}) {
      const cv::Mat bgr = lit ? render::render({{centre, 2.5e-3}}, camera) : render::render({{centre, 2.5e-3}}, camera, flat_light());
      const auto blob = track::find_centroid(noisy_gray(bgr, 2.0, 100 + i));
      REQUIRE(blob.found);
      CHECK_FALSE(blob.touches_edge);
      CHECK(blob.area_px == Approx(M_PI * 12.5 * 12.5).epsilon(0.03));  // radius 12.5 px
      (lit ? shaded : flat).push_back(blob.centroid - truth);
    }
  }
  const auto f = errors_of(flat), l = errors_of(shaded);
  INFO("flat: worst " << f.worst << " px; shaded: mean (" << l.mean_x << ", " << l.mean_y << ") px, sd " << l.sd);
  CHECK(f.sd < 0.08);
  CHECK(f.worst < 0.25);
  CHECK(std::hypot(f.mean_x, f.mean_y) < 0.05);
  CHECK(l.sd < 0.1);
  CHECK(std::hypot(l.mean_x, l.mean_y) < 0.3);
}

TEST_CASE("The centroid of a tilted chain of spheres is its projected centre at every tilt", "[unit]") {
  // A centrally symmetric body has a centrally symmetric silhouette at any orientation, so binary
  // moments give its projected centre; shading adds the lit-edge shift above, which now varies a
  // little with the tilt (the velocity of a turning stalk sees that variation).
  const auto camera = side_camera();
  std::vector<cv::Point2d> flat, shaded;
  for (double tilt_deg : {0.0, 20.0, 45.0, 70.0, 90.0}) {
    const double a = tilt_deg * M_PI / 180.0;
    std::vector<render::Sphere> chain;
    for (int k = -2; k <= 2; ++k) {
      const double s = 3e-3 * k;
      chain.push_back({{1e-3 + s * std::cos(a), 2e-4 * k, -2e-3 + s * std::sin(a)}, 2.2e-3});
    }
    const cv::Point2d truth = render::project({1e-3, 0.0, -2e-3}, camera);
    for (bool lit : {false, true}) {
      const auto blob = track::find_centroid(lit ? render::render(chain, camera) : render::render(chain, camera, flat_light()));
      REQUIRE(blob.found);
      (lit ? shaded : flat).push_back(blob.centroid - truth);
    }
  }
  const auto f = errors_of(flat), l = errors_of(shaded);
  INFO("flat: worst " << f.worst << " px; shaded: mean (" << l.mean_x << ", " << l.mean_y << ") px, sd " << l.sd);
  CHECK(f.worst < 0.05);
  CHECK(l.sd < 0.1);
  CHECK(l.worst < 0.3);
}

TEST_CASE("An empty frame shows no particle and the largest object wins over a speck", "[unit]") {
  const auto camera = side_camera();
  const cv::Mat empty = noisy_gray(render::render({}, camera), 3.0, 1);
  CHECK_FALSE(track::find_centroid(empty).found);
  const std::array<double, 3> big{0.01, 0.0, 0.0}, speck{-0.02, 0.0, 0.01};
  const auto blob = track::find_centroid(render::render({{big, 3e-3}, {speck, 0.4e-3}}, camera));
  REQUIRE(blob.found);
  const cv::Point2d truth = render::project(big, camera);
  CHECK(std::abs(blob.centroid.x - truth.x) < 0.05);
  const auto cut = track::find_centroid(render::render({{{0.032, 0.0, 0.0}, 3e-3}}, camera));
  REQUIRE(cut.found);
  CHECK(cut.touches_edge);
  track::CentroidOptions automatic;
  automatic.object = Polarity::automatic;
  CHECK_THROWS_AS(track::find_centroid(empty, automatic), std::invalid_argument);
}

TEST_CASE("Free-flight fits give back the approach and rebound velocities of a bounce at any frame phase", "[unit]") {
  track::FlightOptions options;
  for (int i = 0; i < 10; ++i) {
    const double t_c = 0.2 + i * 0.000197;  // ten phases across one 1.96 ms frame interval
    // 3 um of centroid noise: 0.015 px at 0.2 mm per pixel, the scatter measured on rendered frames
    const auto points = bounce(t_c, 2.4, 0.56, 0.0, 0.3, 510.0, 3e-6, 40 + i);
    const auto b = track::analyse_bounce(points, options, "synthetic");
    INFO("phase " << i << ": t_c " << b.impact_time << " vs " << t_c << ", V_0 " << b.approach_vz << ", V_i "
                  << b.rebound_vz << ", g " << b.approach.acceleration() << " / " << b.rebound.acceleration());
    CHECK(b.fits_meet);
    CHECK(b.impact_time == Approx(t_c).margin(1e-4));
    CHECK(b.approach_vz == Approx(-2.4).epsilon(0.003));
    CHECK(b.rebound_vz == Approx(0.56 * 2.4).epsilon(0.005));
    CHECK(b.rebound_vx == Approx(0.3).margin(0.005));
    CHECK(b.approach_vx == Approx(0.0).margin(0.005));
    CHECK(b.rebound_speed() / b.approach_speed() == Approx(std::hypot(0.3, 0.56 * 2.4) / 2.4).epsilon(0.006));
    CHECK(b.approach.acceleration() == Approx(-9.81).epsilon(0.05));
    CHECK(b.approach.count == 10);
    CHECK(b.rebound.count == 10);
  }
}

TEST_CASE("Fitting the rebound with g known reads its velocity as well as a free parabola does", "[unit]") {
  track::FlightOptions options;
  options.fit_gravity = false;
  const auto b = track::analyse_bounce(bounce(0.1003, 2.0, 0.4, 0.0, 0.0, 510.0, 3e-6, 3), options, "synthetic");
  CHECK(b.approach.acceleration() == Approx(-9.81));
  CHECK(b.approach_vz == Approx(-2.0).epsilon(0.002));
  CHECK(b.rebound_vz == Approx(0.8).epsilon(0.004));
}

TEST_CASE("Two touch-downs a few frames apart are one impact, fitted after the second", "[unit]") {
  // A tumbling stalk: one end hits (vertical velocity -2.4 -> +0.3 m/s), 4.9 ms later the other end
  // hits (-> +1.0 m/s). The camera must fit the rebound after the second contact.
  const double g = 9.81, fps = 510.0, t1 = 0.2001, t2 = t1 + 0.0049;
  const auto z_at = [&](double t) {
    if (t < t1) return 5e-3 - 2.4 * (t - t1) - 0.5 * g * (t - t1) * (t - t1);
    if (t < t2) return 5e-3 + 0.3 * (t - t1) - 0.5 * g * (t - t1) * (t - t1);
    const double z2 = 5e-3 + 0.3 * (t2 - t1) - 0.5 * g * (t2 - t1) * (t2 - t1);
    return z2 + 1.0 * (t - t2) - 0.5 * g * (t - t2) * (t - t2);
  };
  std::vector<track::TrackedPoint> points;
  for (int k = -20; k < 25; ++k) {
    const double t = 0.2 + k / fps;
    points.push_back({t, 0.0, z_at(t)});
  }
  const auto b = track::analyse_bounce(points, {}, "synthetic");
  CHECK(b.contact_stencils >= 2);
  CHECK(points[b.rebound.first].time > t2);
  CHECK(points[b.approach.first + b.approach.count - 1].time < t1);
  // Without the plate, both velocities are read where the fits meet, between the two contacts:
  // the approach is then too fast and the rebound too slow by g times the distance to each.
  CHECK_FALSE(b.timed_by_plate);
  CHECK(b.impact_time > t1);
  CHECK(b.impact_time < t2);
  CHECK(b.approach_vz == Approx(-2.4 - g * (b.impact_time - t1)).epsilon(0.002));
  CHECK(b.rebound_vz == Approx(1.0 - g * (b.impact_time - t2)).epsilon(0.002));

  // With the plate line and the silhouette's bottom, the touch and the release are found, and the
  // velocities are the ones at those moments.
  // The second contact is the other end: the centre is then higher above the plate, at z(t2).
  for (auto& p : points) p.bottom = p.time < t2 ? p.z - 5e-3 : p.z - z_at(t2);
  track::FlightOptions with_plate;
  with_plate.plate_height = 0.0;
  const auto c = track::analyse_bounce(points, with_plate, "synthetic");
  CHECK(c.timed_by_plate);
  CHECK(c.touch_time == Approx(t1).margin(1e-5));
  CHECK(c.release_time == Approx(t2).margin(1e-5));
  CHECK(c.approach_vz == Approx(-2.4).epsilon(1e-3));
  CHECK(c.rebound_vz == Approx(1.0).epsilon(1e-3));
}

TEST_CASE("A film without an impact, or with too little flight on one side, is refused with the reason", "[unit]") {
  std::vector<track::TrackedPoint> fall;
  for (int k = 0; k < 30; ++k) {
    const double t = k / 510.0;
    fall.push_back({t, 0.0, 0.2 - 0.5 * 9.81 * t * t});
  }
  CHECK_THROWS_WITH(track::analyse_bounce(fall, {}, "clip 3"), Catch::Contains("clip 3") && Catch::Contains("no impact"));
  const auto short_rebound = bounce(0.2, 2.4, 0.56, 0.0, 0.0, 510.0, 0.0, 1, 20, 3);
  CHECK_THROWS_WITH(track::analyse_bounce(short_rebound, {}, "clip 4"), Catch::Contains("free flight of only"));
  track::FlightOptions bad;
  bad.fit_frames = 2;
  CHECK_THROWS_WITH(track::analyse_bounce(short_rebound, bad, "clip 5"), Catch::Contains("fit_frames"));
}
