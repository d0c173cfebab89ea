// The tilting rate of the inclined plate: "rise uniformly" (Liu et al., cotton stalk DEM
// calibration, open access, section 2.3.4) at a rate the paper does not print. A faster tilt reads
// the slip angle later (the camera sees the motion after some travel), so mu_s = tan(gamma) of eq.
// (8) comes out higher. The effect scales the configured plate.tilt_rate_deg_per_s.
// Neutral: factor 1.
#include "bench/gap/effect.hpp"

namespace calbench::gap {
namespace {

std::vector<std::string> overrides(const std::string&, const EffectValue& v, const config::Table& baseline) {
  return {assign("plate.tilt_rate_deg_per_s", number_of(v) * baseline.table("plate").number("tilt_rate_deg_per_s"))};
}

}  // namespace

const EffectRegistration tilt_rate{
    {"tilt_rate", "procedure", "the incline tilted faster or slower than configured (2.3.4 prints no rate)",
     {"tilt_rate_factor", "1", "factor on plate.tilt_rate_deg_per_s", 1.0, 0.25, 4.0, {}},
     {"incline"},
     overrides}};

}  // namespace calbench::gap
