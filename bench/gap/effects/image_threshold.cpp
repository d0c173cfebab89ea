// How the pictures are binarised. The paper names no method for the high-speed frames of the
// restitution test (Liu et al., cotton stalk DEM calibration, open access, sections 2.3.2-2.3.3) and
// its repose image route (2.4.1, Figure 6c) binarises in MATLAB without naming a level; both virtual
// cameras use Otsu's level (imaging/threshold.hpp). A fixed gray level or the adaptive rule moves the
// object's edge: in the drop film the tracked centroid, the fitted velocities and eq. (7) move with
// it, in the pile's views the boundary line, its angle, height and base.
// Neutral: "otsu", as configured (restitution: tracking.threshold; repose: measurement.threshold).
#include "bench/gap/effect.hpp"

namespace calbench::gap {
namespace {

std::vector<std::string> overrides(const std::string& test, const EffectValue& v, const config::Table&) {
  return {assign(test == "repose" ? "measurement.threshold" : "tracking.threshold", std::get<std::string>(v))};
}

}  // namespace

const EffectRegistration image_threshold{
    {"image_threshold", "observation",
     "the drop film and the pile's views binarised at a fixed gray level or adaptively instead of Otsu's level "
     "(2.3.3 and 2.4.1 name none)",
     {"threshold", "", "tracking.threshold (restitution), measurement.threshold (repose); imaging/threshold.hpp",
      std::string("otsu"), 0.0, 0.0, {"otsu", "adaptive", "64", "96", "128", "160", "192"}},
     {"restitution", "repose"},
     overrides}};

}  // namespace calbench::gap
