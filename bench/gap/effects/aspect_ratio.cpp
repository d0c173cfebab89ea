// The stalk's aspect ratio. The model stalk is a 20 x 10 mm cylinder (L/d = 2; Liu et al., cotton
// stalk DEM calibration, open access, section 2.2.2) while the chopped stalks were 10-20 mm long and
// 5-15 mm across (section 2.1): L/d from 0.7 to 4. A longer, thinner stalk tumbles differently on
// impact (eq. (7) itself carries l^2 / r^2), packs and interlocks differently in a pile. The effect
// multiplies L/d at the same volume (L x f^(2/3), d x f^(-1/3)), so mass and size stay and only the
// shape changes; each level's sphere layout is rebuilt for the new cylinder (dem/particle/stalk.hpp).
// Neutral: factor 1.
#include "bench/gap/effect.hpp"

namespace calbench::gap {
namespace {

std::vector<std::string> overrides(const std::string& test, const EffectValue& v, const config::Table&) {
  return {assign(test == "repose" ? "particles.aspect_ratio_factor" : "particle.aspect_ratio_factor", number_of(v))};
}

}  // namespace

const EffectRegistration aspect_ratio{
    {"aspect_ratio", "particle",
     "the stalk longer and thinner (or shorter and thicker) than the 20 x 10 mm model of 2.2.2, at the same volume",
     {"aspect_ratio_factor", "1", "factor on L/d (2) at the same volume", 1.0, 0.5, 2.0, {}},
     {"restitution", "repose"},
     overrides}};

}  // namespace calbench::gap
