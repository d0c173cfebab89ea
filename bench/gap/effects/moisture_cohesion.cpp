// Moisture cohesion in every contact of a stalk. The stalks were tested at 22.03-36.16 % moisture
// (Liu et al., cotton stalk DEM calibration, open access, section 2.1), yet the paper's contact
// model, Hertz-Mindlin (no slip), has no cohesion. Here the simplified JKR of
// dem/contact/cohesion/jkr.hpp: a constant pull-off F_c = 3/2 pi gamma r* while in contact.
// The plate tests (rolling, incline) have one pair, stalk-steel; in the repose test the same gamma
// wets the stalk-stalk contacts of the pile and the stalk-steel ones of cylinder and plate
// (contact.surface_energy serves both there).
// Range: at gamma = 0.2 J/m^2 a full-size stalk (r* ~ 5 mm on a plate) is pulled with
// 1.5 pi 0.2 0.005 = 4.7 mN, about its own weight (326 kg/m^3 x pi 5^2 x 20 mm^3 x g = 5.0 mN);
// 0.5 J/m^2 is well past where it would stick to a tilted plate. Between two coarse-level stalks
// (spheres of ~5 mm, r* ~ 2.5 mm) the pull-off is half that per contact.
// Neutral: gamma = 0 with the JKR model switched on (a zero pull-off).
#include "bench/gap/effect.hpp"

namespace calbench::gap {
namespace {

std::vector<std::string> overrides(const std::string&, const EffectValue& v, const config::Table&) {
  return {assign("contact.cohesion", std::string("jkr")), assign("contact.surface_energy", number_of(v))};
}

}  // namespace

const EffectRegistration moisture_cohesion{
    {"moisture_cohesion", "contact",
     "moisture (22-36 %, section 2.1) as a simplified JKR pull-off 3/2 pi gamma r* in every stalk contact",
     {"surface_energy", "J/m^2", "JKR surface energy gamma of the stalk-steel pair (repose: and stalk-stalk)", 0.0,
      0.0, 0.5, {}},
     {"rolling", "incline", "repose"},
     overrides}};

}  // namespace calbench::gap
