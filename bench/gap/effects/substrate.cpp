// The substrate under the repose pile: the paper paves a circular chassis with stalks so that only
// stalk-stalk contacts matter (Liu et al., cotton stalk DEM calibration, open access, section 2.4.1,
// Figure 5a). A bare steel plate (a chassis that was not paved, or stalks that slid off it) gives
// the pile's toe the stalk-steel friction instead.
// Neutral: "paved", as configured.
#include "bench/gap/effect.hpp"

namespace calbench::gap {
namespace {

std::vector<std::string> overrides(const std::string&, const EffectValue& v, const config::Table&) {
  return {assign("apparatus.chassis", std::get<std::string>(v))};
}

}  // namespace

const EffectRegistration substrate{
    {"substrate", "procedure", "the repose pile on bare steel instead of the stalk-paved chassis of Figure 5a",
     {"chassis", "", "apparatus.chassis of the repose test", std::string("paved"), 0.0, 0.0, {"paved", "none"}},
     {"repose"},
     overrides}};

}  // namespace calbench::gap
