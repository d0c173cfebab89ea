// Which sizes the particle factory delivers. The paper declares a uniform size law of 0.5 to 1 times
// the stalk (Liu et al., cotton stalk DEM calibration, open access, section 2.2.2). A factory that
// draws every batch afresh and keeps what fits into a nearly full region delivers mostly small stalks
// (a mean factor of 0.65 instead of 0.75); the default draws each stalk up front and inserts them in
// that order, so the pile holds the declared law.
// Neutral: "as_drawn", as configured.
#include "bench/gap/effect.hpp"

namespace calbench::gap {
namespace {

std::vector<std::string> overrides(const std::string&, const EffectValue& v, const config::Table&) {
  return {assign("procedure.size_delivery", std::get<std::string>(v))};
}

}  // namespace

const EffectRegistration size_delivery{
    {"size_delivery", "procedure",
     "the factory filling gaps with whatever stalks fit instead of delivering the declared size law (2.2.2)",
     {"size_delivery", "", "procedure.size_delivery of the repose test", std::string("as_drawn"), 0.0, 0.0,
      {"as_drawn", "fill_gaps"}},
     {"repose"},
     overrides}};

}  // namespace calbench::gap
