// Where the high-speed camera of the restitution test looks from: 500 mm from the sample (Liu et
// al., cotton stalk DEM calibration, open access, section 2.3.2), at a height the paper does not
// give. A stalk that leaves the drop plane is seen out of place by (z - h) dy / 500 mm, so the
// fitted velocities and eq. (7) shift with the camera's height h. The effect offsets the
// configured camera.optical_axis_height_mm.
// Range [-50, +20] mm: raised by 25 or 50 mm the camera loses the impact (the validation suite,
// --quick, two seeds: none of 10 drops measurable, "every frame is in free flight"), while +20
// and -50 still measure all drops; an observation effect that only makes the test fail says
// nothing the diagnosis can fit.
// Neutral: offset 0 mm.
#include "bench/gap/effect.hpp"

namespace calbench::gap {
namespace {

std::vector<std::string> overrides(const std::string&, const EffectValue& v, const config::Table& baseline) {
  return {assign("camera.optical_axis_height_mm",
                 baseline.table("camera").number("optical_axis_height_mm") + number_of(v))};
}

}  // namespace

const EffectRegistration camera_axis_offset{
    {"camera_axis_offset", "observation",
     "the drop camera's optical axis higher or lower than configured (perspective error of 2.3.2-2.3.3)",
     {"offset_mm", "mm", "added to camera.optical_axis_height_mm (30 mm)", 0.0, -50.0, 20.0, {}},
     {"restitution"},
     overrides}};

}  // namespace calbench::gap
