// How the drop film is binarised before the centroid is tracked. The paper names no method for the
// high-speed frames of the restitution test (Liu et al., cotton stalk DEM calibration, open access,
// sections 2.3.2-2.3.3; its image route of 2.4.1 binarises in MATLAB without naming a level); the
// virtual camera uses Otsu's level (imaging/threshold.hpp). A fixed gray level or the adaptive rule
// moves the blob's edge, so the tracked centroid, the fitted velocities and eq. (7) move with it.
// Neutral: "otsu", as configured.
#include "bench/gap/effect.hpp"

namespace calbench::gap {
namespace {

std::vector<std::string> overrides(const std::string&, const EffectValue& v, const config::Table&) {
  return {assign("tracking.threshold", std::get<std::string>(v))};
}

}  // namespace

const EffectRegistration image_threshold{
    {"image_threshold", "observation",
     "the drop film binarised at a fixed gray level or adaptively instead of Otsu's level (2.3.3 names none)",
     {"threshold", "", "tracking.threshold of the restitution test (imaging/threshold.hpp)", std::string("otsu"), 0.0,
      0.0, {"otsu", "adaptive", "64", "96", "128", "160", "192"}},
     {"restitution"},
     overrides}};

}  // namespace calbench::gap
