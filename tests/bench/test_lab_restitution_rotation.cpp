// The rebound's angular velocity as the drop camera sees it (bench/lab/restitution.*; the filmed
// drop of Liu et al., cotton stalk DEM calibration, open access, sections 2.3.2-2.3.3; the angular
// velocity itself is ours, an observable of the gap diagnosis): the blob's major axis from image
// moments, unwrapped over the rebound frames, against the stalk's true axis in the simulation.
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "bench/lab/restitution.hpp"
#include "bench/particle/stalk_template.hpp"

using namespace calbench::lab::restitution;

TEST_CASE("The axis angle's slope is unwrapped across the pi turn and skips round blobs", "[unit]") {
  const double rate = 37.0, frame_rate = 510.0;  // 0.073 rad per frame
  std::vector<double> t, angle, elongation;
  for (int i = 0; i < 40; ++i) {  // 2.9 rad: the axis passes +-pi/2 once
    t.push_back(i / frame_rate);
    double a = 1.2 + rate * t.back();
    a -= M_PI * std::round(a / M_PI);
    angle.push_back(a);
    elongation.push_back(i % 7 == 3 ? 1.05 : 2.0);
  }
  int used = 0;
  CHECK(angular_velocity(t, angle, elongation, 1.3, &used) == Approx(rate).epsilon(1e-9));
  CHECK(used == 40 - 6);
  // Backwards too, and the rounder frames' angles do not count even when wrong.
  for (auto& a : angle) a = -a;
  angle[3] = 0.9;
  CHECK(angular_velocity(t, angle, elongation, 1.3) == Approx(-rate).epsilon(1e-9));
  CHECK(std::isnan(angular_velocity({0.0, 0.1}, {0.0, 0.1}, {2.0, 2.0}, 1.3)));
}

TEST_CASE("The camera's rebound angular velocity is the stalk's true in-plane rotation within the film's resolution",
          "[physics]") {
  // The quick test's drop: coarse stalk, 150 mm, 0.4 mm pixels at 510 fps.
  Settings s;
  s.stalk = calbench::particle::load_stalk_template(calbench::particle::default_stalk_template);
  s.level = "coarse";
  s.drop_height = 0.15;
  s.record_after_impact = 0.05;
  s.width_px = 320;
  s.height_px = 256;
  s.supersampling = 1;
  const double pixel = s.field_width / s.width_px;
  int measured = 0, turning = 0;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    Drop d;
    try {
      d = run_drop(s, seed);
    } catch (const Unmeasured&) {
      continue;
    }
    if (!std::isfinite(d.camera_angular_velocity)) continue;
    ++measured;
    if (d.true_angular_velocity_in_plane > 5.0) ++turning;
    // Tolerance from the film: the axis angle of a blob L px long is fixed to about half a pixel
    // at its ends, sigma_theta = 0.5 px / (L / 2); the least-squares slope of N frames dt apart has
    // sd sigma_theta sqrt(12 / (N (N^2 - 1))) / dt. Four of those, and the projected length is at
    // most l: the stalk seen side-on (its foreshortened frames are the rounder ones, left out below
    // an elongation of 1.3, i.e. a projected length over 1.3 diameters).
    const int n = d.angle_frames;
    const double length_px = 1.3 * 2.0 * d.radius / pixel;
    const double sigma_theta = 0.5 / (0.5 * length_px);
    const double tolerance = 4.0 * sigma_theta * std::sqrt(12.0 / (n * (n * n - 1.0))) * s.frame_rate;
    INFO("seed " << seed << ": camera " << d.camera_angular_velocity << " rad/s, true in plane "
                 << d.true_angular_velocity_in_plane << ", |omega_y| " << d.true_angular_velocity_y << ", |omega| "
                 << d.true_angular_velocity << ", frames " << n << ", tolerance " << tolerance);
    CHECK(n >= 3);
    CHECK(d.camera_angular_velocity == Approx(d.true_angular_velocity_in_plane).margin(tolerance));
  }
  CHECK(measured >= 3);
  CHECK(turning >= 1);  // not a comparison of two zeros
}
