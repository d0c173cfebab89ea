// The cylinder's lifting speed in the repose test: 50 mm/s by a universal testing machine in both
// the physical and the simulated test (Liu et al., cotton stalk DEM calibration, open access,
// sections 2.4.1-2.4.2). A real machine's speed, its start-up and a hand-held lift differ; the
// effect scales the configured apparatus.lift_speed.
// Neutral: factor 1.
#include "bench/gap/effect.hpp"

namespace calbench::gap {
namespace {

std::vector<std::string> overrides(const std::string&, const EffectValue& v, const config::Table& baseline) {
  return {assign("apparatus.lift_speed", number_of(v) * baseline.table("apparatus").number("lift_speed"))};
}

}  // namespace

const EffectRegistration lift_speed{
    {"lift_speed", "procedure", "the repose cylinder lifted faster or slower than the 50 mm/s of section 2.4.1",
     {"lift_speed_factor", "1", "factor on apparatus.lift_speed (0.050 m/s)", 1.0, 0.25, 4.0, {}},
     {"repose"},
     overrides}};

}  // namespace calbench::gap
