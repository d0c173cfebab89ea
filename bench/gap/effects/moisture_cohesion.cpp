// Moisture cohesion in every contact of a stalk. The stalks were tested at 22.03-36.16 % moisture
// (Liu et al., cotton stalk DEM calibration, open access, section 2.1), yet the paper's contact
// model, Hertz-Mindlin (no slip), has no cohesion. Here the simplified JKR of
// dem/contact/cohesion/jkr.hpp: a constant pull-off F_c = 3/2 pi gamma r* while in contact.
// The plate tests (rolling, incline) have one pair, stalk-steel; in the repose test the same gamma
// wets the stalk-stalk contacts of the pile and the stalk-steel ones of cylinder and plate
// (contact.surface_energy serves both there).
// Range: the real stalks slid and rolled on the steel plate (sections 2.3.4-2.3.5), so their
// cohesion must leave the plate tests working. Measured at --quick (seed 5; stalk-steel mu_s
// 0.63 and mu_r 0.111 at gamma = 0): gamma = 0.0033 / 0.0067 / 0.01 J/m^2 give mu_s 0.70 / 0.78 /
// 0.86 and mu_r 0.117 / 0.124 / 0.131; at 0.02 one of three stalks no longer slides (mu_s 1.2 for
// the other two), at 0.05 none does. The pull-off acts at every sphere of the clump touching the
// plate, several per stalk, so it reaches the weight long before the one-contact estimate
// 1.5 pi gamma r* (r* ~ 5 mm: 0.024 mN per 0.001 J/m^2 against a weight of ~5 mN) says. Hence
// [0, 0.015]: up to the edge of what the plate tests can still measure. A range reaching 0.5
// would put both signature probes where no stalk slides, and the effect would have no signature.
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
      0.0, 0.015, {}},
     {"rolling", "incline", "repose"},
     overrides}};

}  // namespace calbench::gap
