// The rolling-resistance model. The paper uses EDEM's constant directional torque (CDT, eq. 5 of
// Liu et al., cotton stalk DEM calibration, open access, section 2.2.1), which cannot hold a body at
// rest on a slope; the elastic-plastic spring-dashpot (EPSD, Ai et al. 2011 type C) can
// (dem/contact/rolling/). Same mu_r in both; only the law changes.
// Neutral: "cdt", the model every lab test's config names.
#include "bench/gap/effect.hpp"

namespace calbench::gap {
namespace {

std::vector<std::string> overrides(const std::string&, const EffectValue& v, const config::Table&) {
  return {assign("contact.rolling", std::get<std::string>(v))};
}

}  // namespace

const EffectRegistration rolling_model{
    {"rolling_model", "contact",
     "rolling resistance as EPSD (holds a static moment) instead of the paper's constant directional torque (eq. 5)",
     {"rolling", "", "rolling-resistance model of dem/contact/rolling/", std::string("cdt"), 0.0, 0.0, {"cdt", "epsd"}},
     {"restitution", "rolling", "incline", "density", "repose"},
     overrides}};

}  // namespace calbench::gap
