// How the cylinder of the repose test was filled. The paper generates the stalks "at the top of the
// cylinder" and lets them settle (Liu et al., cotton stalk DEM calibration, open access, sections
// 2.4.1-2.4.2) without saying how high the particle factory is or how the physical cylinder was
// filled by hand. A deeper factory region drops part of the stalks from lower down: they land
// slower, pack looser and flow out of the lifted cylinder differently. The effect scales the
// configured procedure.insertion_depth (0.08 m of the 0.2 m cylinder); at 2.5 the factory fills the
// whole cylinder height.
// Neutral: factor 1.
#include "bench/gap/effect.hpp"

namespace calbench::gap {
namespace {

std::vector<std::string> overrides(const std::string&, const EffectValue& v, const config::Table& baseline) {
  return {assign("procedure.insertion_depth", number_of(v) * baseline.table("procedure").number("insertion_depth"))};
}

}  // namespace

const EffectRegistration fill_height{
    {"fill_height", "procedure",
     "the repose cylinder filled from a deeper or shallower factory region than configured (2.4.2 prints none)",
     {"insertion_depth_factor", "1", "factor on procedure.insertion_depth of the repose test (0.08 m)", 1.0, 0.5, 2.5,
      {}},
     {"repose"},
     overrides}};

}  // namespace calbench::gap
