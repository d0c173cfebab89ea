#include <catch2/catch.hpp>

#include <cmath>
#include <utility>

#include "imaging/repose_image.hpp"
#include "tests/imaging/pile_fixtures.hpp"

namespace im = calbench::imaging;
using calbench::test::photograph;

namespace {

im::ReposeImageResult measure(const im::synthetic::PileImageSpec& spec, bool cut_toe_strays = true) {
  im::ReposeImageOptions options;
  options.cut_toe_strays = cut_toe_strays;
  return im::measure_repose_image(im::synthetic::make_pile_image(spec).image, options, "cluttered");
}

}  // namespace

TEST_CASE("A stray stalk lying against the left toe is left out of the left side's fit", "[unit]") {
  auto on_floor = photograph(27.0, 31.0, false, 51);
  auto on_plate = photograph(29.0, 27.0, false, 52);
  on_plate.base_plate_px = 60;
  for (const auto& [name, clean] : {std::pair{"on the floor", on_floor}, std::pair{"on a plate", on_plate}}) {
    INFO(name);
    // A stalk 40% of the pile's height long and 10% thick, at 20 degrees, one end on the floor.
    auto spec = clean;
    spec.stray_length_fraction = 0.4;
    spec.stray_thickness_fraction = 0.1;
    spec.stray_angle_deg = 20.0;
    const auto reference = measure(clean);
    CHECK(reference.toe_stray_columns == 0);
    const auto r = measure(spec);
    CHECK(r.toe_stray_columns > 0);
    CHECK(std::fabs(r.left.angle_deg - reference.left.angle_deg) <= 0.3);
    CHECK(std::fabs(r.right.angle_deg - reference.right.angle_deg) <= 0.3);
    // Left in, the stalk flattens the left side by a degree or more.
    const auto kept = measure(spec, false);
    CHECK(reference.left.angle_deg - kept.left.angle_deg > 1.0);
  }
}

TEST_CASE("A tripod leg and the lifted cylinder entering the frame are not taken as pile", "[unit]") {
  auto on_floor = photograph(28.0, 30.0, false, 53);
  auto on_plate = photograph(30.0, 28.0, true, 54);
  on_plate.base_plate_px = 60;
  for (auto [name, clean] : {std::pair{"on the floor", on_floor}, std::pair{"on a plate", on_plate}}) {
    INFO(name);
    clean.margin_fraction = 0.12;  // room for the leg beside the pile
    auto spec = clean;
    spec.edge_objects = true;
    const auto reference = measure(clean);
    const auto r = measure(spec);
    CHECK(std::fabs(r.left.angle_deg - reference.left.angle_deg) <= 0.3);
    CHECK(std::fabs(r.right.angle_deg - reference.right.angle_deg) <= 0.3);
    CHECK(r.height_px == Approx(reference.height_px).margin(2.0));
    // On the plate the leg joins the object through the plate and is excluded from it.
    if (clean.base_plate_px > 0) CHECK(r.excluded_area_px > 5000.0);
  }
}

TEST_CASE("The toe-stray and elevation rules leave clean side views alone", "[unit]") {
  int seed = 60;
  for (const double angle : {18.0, 26.0, 34.0, 42.0})
    for (const bool light : {false, true}) {
      auto spec = photograph(angle, angle + 2.0, light, ++seed);
      spec.base_plate_px = light ? 50 : 0;
      INFO("angle " << angle << ", seed " << seed);
      const auto r = measure(spec);
      CHECK(r.toe_stray_columns == 0);
      // Photographed from the side: no elevation read into the flat bottom edge, no warning.
      if (!spec.base_plate_px) CHECK(std::fabs(r.view_elevation_deg) < 1.0);
      CHECK(r.warnings.empty());
    }
}
