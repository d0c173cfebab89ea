#include <catch2/catch.hpp>

#include <cmath>
#include <optional>
#include <stdexcept>
#include <utility>

#include "imaging/repose_image.hpp"
#include "tests/imaging/pile_fixtures.hpp"

namespace im = calbench::imaging;
using calbench::test::photograph;

namespace {

im::ReposeImageResult measure(im::synthetic::PileImageSpec spec, double roll_deg, bool level = true) {
  spec.roll_deg = roll_deg;
  im::ReposeImageOptions options;
  options.level = level;
  return im::measure_repose_image(im::synthetic::make_pile_image(spec).image, options, "rolled");
}

}  // namespace

TEST_CASE("A camera rolled by 3 degrees either way gives the level view's angles and reports the roll", "[unit]") {
  // The base line three ways: the pile's own bottom edge, a plate's lower edge, the top edge of a
  // table running out of the frame (read beside the pile, between the rolled-out particles).
  auto on_floor = photograph(27.0, 31.0, false, 41);
  auto on_plate = photograph(33.0, 29.0, true, 42);
  on_plate.base_plate_px = 60;
  auto on_table = photograph(28.0, 26.0, false, 43);
  on_table.base_plate_px = 200;
  for (const auto& [name, spec] :
       {std::pair{"on the floor", on_floor}, std::pair{"on a plate", on_plate}, std::pair{"on a table", on_table}}) {
    const auto level = measure(spec, 0.0);
    CHECK(std::fabs(level.roll_deg) < im::level_deadband_deg);
    CHECK(!level.levelled);
    for (const double roll : {3.0, -3.0}) {
      INFO(name << ", roll " << roll << " deg");
      const auto r = measure(spec, roll);
      CHECK(r.base_line_found);
      CHECK(r.levelled);
      CHECK(r.roll_deg == Approx(roll).margin(0.05));
      CHECK(r.base_strip == level.base_strip);
      CHECK(std::fabs(r.left.angle_deg - level.left.angle_deg) <= 0.3);
      CHECK(std::fabs(r.right.angle_deg - level.right.angle_deg) <= 0.3);
      // Without levelling the roll goes into the angles (one side steeper, one flatter), or a
      // tilted plate reaches the frame's side above the toe and the image is refused.
      std::optional<im::ReposeImageResult> raw;
      try {
        raw = measure(spec, roll, false);
      } catch (const std::invalid_argument&) {
      }
      if (raw) {
        CHECK(std::fabs(raw->left.angle_deg - level.left.angle_deg) > 2.0);
        CHECK(std::fabs(raw->right.angle_deg - level.right.angle_deg) > 2.0);
      } else {
        CHECK(level.base_strip);
      }
    }
  }
}

TEST_CASE("A camera above the base plane is recognised from the base's ellipse and its angle bias warned of",
          "[physics]") {
  for (const double elevation : {0.0, 4.0, 8.0, 12.0}) {
    INFO("elevation " << elevation << " deg");
    im::synthetic::PileImageSpec spec;
    spec.left_angle_deg = spec.right_angle_deg = 27.0;
    spec.apex_cap_fraction = 0.0;
    spec.view_elevation_deg = elevation;
    const auto r = im::measure_repose_image(im::synthetic::make_pile_image(spec).image, {}, "elevated");
    // The closed form of an orthographic cone's silhouette: tan t' = sqrt(tan^2 t cos^2 e - sin^2 e).
    const double e = elevation * 3.14159265358979323846 / 180.0, t = 27.0 * 3.14159265358979323846 / 180.0;
    const double apparent =
        std::atan(std::sqrt(std::tan(t) * std::tan(t) * std::cos(e) * std::cos(e) - std::sin(e) * std::sin(e))) * 180.0 /
        3.14159265358979323846;
    UNSCOPED_INFO("measured " << r.angle_deg() << ", closed form " << apparent << ", elevation found "
                              << r.view_elevation_deg << ", bias " << r.elevation_bias_deg);
    CHECK(r.view_elevation_deg == Approx(elevation).margin(0.5));
    // Up to 8 deg the measured angle less the bias is the cone's. Higher, the base ellipse's arc,
    // which turns vertical at its ends, rises into the fitted band (at 12 deg the ellipse's half
    // height is 30% of the pile's) and steepens the fit beyond the closed form's silhouette.
    if (elevation <= 8.0) CHECK(r.angle_deg() - r.elevation_bias_deg == Approx(27.0).margin(0.3));
    CHECK(r.warnings.empty() == (27.0 - apparent <= im::elevation_warning_deg));
  }
}
