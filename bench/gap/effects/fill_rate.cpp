// How fast the repose cylinder was filled. The paper's particle factory generates the stalks at the
// top of the cylinder (Liu et al., cotton stalk DEM calibration, open access, section 2.4.2) at a rate
// it does not print; a faster factory drops the stalks onto a looser, still moving bed. The effect
// scales the configured rate, i.e. divides procedure.insertion_interval (a batch every 0.1 s).
// Neutral: factor 1.
#include "bench/gap/effect.hpp"

namespace calbench::gap {
namespace {

std::vector<std::string> overrides(const std::string&, const EffectValue& v, const config::Table& baseline) {
  return {assign("procedure.insertion_interval", baseline.table("procedure").number("insertion_interval") / number_of(v))};
}

}  // namespace

const EffectRegistration fill_rate{
    {"fill_rate", "procedure", "the repose cylinder filled faster or slower than configured (2.4.2 prints no rate)",
     {"insertion_rate_factor", "1", "factor on the factory's batch rate, 1 / procedure.insertion_interval (0.1 s)", 1.0,
      0.25, 4.0, {}},
     {"repose"},
     overrides}};

}  // namespace calbench::gap
