// The rolling-resistance model. The paper uses EDEM's standard rolling friction (a constant torque,
// eq. 5 of Liu et al., cotton stalk DEM calibration, open access, section 2.2.1), which cannot hold
// a body at rest on a slope; the elastic-plastic spring-dashpot (EPSD, Ai et al. 2011 type C) can
// (dem/contact/rolling/); EDEM's formula read per element (edem_element) brakes a stalk's contacts
// at their sphere's radius instead of their distance from the stalk's centre. Same mu_r in all;
// only the law changes.
// Neutral: "edem_standard", the model every lab test's config names.
#include "bench/gap/effect.hpp"

namespace calbench::gap {
namespace {

std::vector<std::string> overrides(const std::string&, const EffectValue& v, const config::Table&) {
  return {assign("contact.rolling", std::get<std::string>(v))};
}

}  // namespace

const EffectRegistration rolling_model{
    {"rolling_model", "contact",
     "rolling resistance as EPSD (holds a static moment) or EDEM's torque per element instead of per stalk (eq. 5)",
     {"rolling", "", "rolling-resistance model of dem/contact/rolling/", std::string("edem_standard"), 0.0, 0.0,
      {"edem_standard", "edem_element", "epsd"}},
     {"restitution", "rolling", "incline", "density", "repose"},
     overrides}};

}  // namespace calbench::gap
