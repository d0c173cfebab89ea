#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "imaging/repose_image.hpp"
#include "tests/imaging/pile_fixtures.hpp"

namespace im = calbench::imaging;
using calbench::test::photograph;

namespace {

struct Case {
  double left_deg, right_deg;
  bool light_pile;
  int base_plate_px;
};

// 15-45 deg, unequal sides, both polarities; some stand on a full-width plate in the pile's colour.
const std::vector<Case> cases = {
    {15.0, 17.0, false, 0}, {15.0, 17.0, true, 0},  {20.0, 22.5, false, 30}, {20.0, 22.5, true, 0},
    {26.45, 27.0, false, 0}, {26.45, 27.0, true, 30}, {33.0, 30.0, false, 0},  {33.0, 30.0, true, 0},
    {40.0, 38.0, false, 30}, {40.0, 38.0, true, 0},  {45.0, 44.0, false, 0},  {45.0, 44.0, true, 30},
};

}  // namespace

TEST_CASE("The pipeline measures synthetic photographs of piles from 15 to 45 degrees within half a degree",
          "[physics]") {
  std::uint64_t seed = 1;
  for (const auto& c : cases) {
    auto spec = photograph(c.left_deg, c.right_deg, c.light_pile, seed++);
    spec.base_plate_px = c.base_plate_px;
    const auto pile = im::synthetic::make_pile_image(spec);
    const auto r = im::measure_repose_image(pile.image, im::ReposeImageOptions{}, "synthetic");
    INFO("truth " << c.left_deg << " / " << c.right_deg << (c.light_pile ? " light" : " dark") << " plate "
                  << c.base_plate_px << ": measured " << r.left.angle_deg << " / " << r.right.angle_deg);
    CHECK(std::fabs(r.angle_deg() - 0.5 * (c.left_deg + c.right_deg)) <= 0.5);
    // One side on its own carries the roughness of its own outline (sd 0.2-0.3 deg at 15 deg).
    CHECK(std::fabs(r.left.angle_deg - c.left_deg) <= 1.0);
    CHECK(std::fabs(r.right.angle_deg - c.right_deg) <= 1.0);
    CHECK(r.polarity == (c.light_pile ? im::Polarity::light : im::Polarity::dark));
    CHECK(r.base_strip == (c.base_plate_px > 0));
    CHECK(r.left.line.r_squared > 0.95);
    CHECK(r.right.line.r_squared > 0.95);
  }
}

TEST_CASE("Without rough sides the pipeline's error on a degraded photograph is below a tenth of a degree per side",
          "[physics]") {
  // Noise, blur, 40% uneven light, clutter and JPEG, but straight sides: what is left is the
  // pipeline's own error, not the randomness of a rough outline.
  std::uint64_t seed = 100;
  for (const auto& c : cases) {
    auto spec = photograph(c.left_deg, c.right_deg, c.light_pile, seed++);
    spec.bump_radius_min_px = spec.bump_radius_max_px = 0.0;
    spec.toe_particles = 0;
    const auto pile = im::synthetic::make_pile_image(spec);
    const auto r = im::measure_repose_image(pile.image, im::ReposeImageOptions{}, "synthetic");
    INFO("truth " << c.left_deg << " / " << c.right_deg << (c.light_pile ? " light" : " dark") << ": measured "
                  << r.left.angle_deg << " / " << r.right.angle_deg);
    CHECK(std::fabs(r.left.angle_deg - c.left_deg) <= 0.1);
    CHECK(std::fabs(r.right.angle_deg - c.right_deg) <= 0.1);
  }
}

TEST_CASE("At stalk-sized roughness the measured angle is unbiased, with a spread like the paper's repeat tests",
          "[statistics]") {
  // Discs of 4-12 px on a pile about 480 px in half-width (1-2.5%; the paper's 5-15 mm stalks on a
  // ~125 mm half-width pile are 2-6%). A single image then carries about a degree of error per
  // side from its own outline; over 16 images the mean error must lie within 4 standard errors of
  // zero (a false alarm once in ~16000 runs if the pipeline is unbiased).
  const int n = 16;
  std::vector<double> errors;
  for (int i = 0; i < n; ++i) {
    auto spec = photograph(26.45, 27.0, i % 2 == 1, 1000 + i);
    spec.bump_radius_min_px = 4.0;
    spec.bump_radius_max_px = 12.0;
    spec.bump_spacing_px = 8.0;
    const auto r = im::measure_repose_image(im::synthetic::make_pile_image(spec).image, {}, "synthetic");
    errors.push_back(r.angle_deg() - 0.5 * (26.45 + 27.0));
  }
  double mean = 0.0, variance = 0.0;
  for (double e : errors) mean += e / n;
  for (double e : errors) variance += (e - mean) * (e - mean) / (n - 1);
  const double standard_error = std::sqrt(variance / n);
  INFO("mean error " << mean << " deg, sd of one image " << std::sqrt(variance) << " deg");
  CHECK(std::fabs(mean) <= 4.0 * standard_error);
  CHECK(std::sqrt(variance) < 1.5);
}
