// The drop height of the restitution test, which the paper does not print (Liu et al., cotton
// stalk DEM calibration, open access, section 2.3.3). A higher drop hits faster; with Hertz-Mindlin
// damping e does not depend on speed for one sphere, but a tumbling stalk's eq. (7) reading does.
// The effect scales the configured drop.height_mm.
// Neutral: factor 1.
#include "bench/gap/effect.hpp"

namespace calbench::gap {
namespace {

std::vector<std::string> overrides(const std::string&, const EffectValue& v, const config::Table& baseline) {
  return {assign("drop.height_mm", number_of(v) * baseline.table("drop").number("height_mm"))};
}

}  // namespace

const EffectRegistration drop_height{
    {"drop_height", "procedure", "the stalk dropped from higher or lower than configured (2.3.3 prints no height)",
     {"drop_height_factor", "1", "factor on drop.height_mm", 1.0, 0.5, 2.0, {}},
     {"restitution"},
     overrides}};

}  // namespace calbench::gap
