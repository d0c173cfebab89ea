// The mass a multi-sphere stalk's contacts are damped with. The paper's damping (eq. 3-4 of Liu et
// al., cotton stalk DEM calibration, open access, section 2.2.1) uses the pair's effective mass; for a
// multi-sphere particle the code must choose whose mass a constituent sphere's contact carries. The
// whole stalk's (LIGGGHTS's multisphere, calbench's default) makes N contacts that close together
// act as one contact damped sqrt(N) times harder: a coarse stalk dropped flat rebounds at 0.29 for
// 0.56. The sphere's volume share of the stalk's mass returns the pair's restitution there.
// Neutral: "body", the lab tests' default.
#include "bench/gap/effect.hpp"

namespace calbench::gap {
namespace {

std::vector<std::string> overrides(const std::string&, const EffectValue& v, const config::Table&) {
  return {assign("contact.clump_mass", std::get<std::string>(v))};
}

}  // namespace

const EffectRegistration clump_mass{
    {"clump_mass", "contact",
     "a stalk's contacts damped with each sphere's volume share of its mass instead of the whole stalk's",
     {"clump_mass", "", "contact.clump_mass of the restitution and repose tests", std::string("body"), 0.0, 0.0,
      {"body", "share"}},
     {"restitution", "repose"},
     overrides}};

}  // namespace calbench::gap
