// Which part of the pile's flank the boundary line is fitted to. The paper fits "the extracted
// stacking boundary" by least squares (Liu et al., cotton stalk DEM calibration, open access,
// section 2.4.1, Figure 6f) without saying where the fit starts and ends; imaging/line_fit.hpp fits
// between toe_fraction and apex_fraction of the pile height. The effect moves that band up (+) or
// down (-) by a fraction of the height: a rounded apex or a spread toe then changes the angle.
// Neutral: shift 0.
#include "bench/gap/effect.hpp"

namespace calbench::gap {
namespace {

std::vector<std::string> overrides(const std::string&, const EffectValue& v, const config::Table& baseline) {
  const auto m = baseline.table("measurement");
  const double d = number_of(v);
  return {assign("measurement.toe_fraction", m.number("toe_fraction") + d),
          assign("measurement.apex_fraction", m.number("apex_fraction") + d)};
}

}  // namespace

const EffectRegistration fit_band{
    {"fit_band", "observation", "the flank's fitted band moved up or down the pile (2.4.1 does not say where it lies)",
     {"band_shift", "1", "added to measurement.toe_fraction and apex_fraction (0.15 and 0.85)", 0.0, -0.1, 0.1, {}},
     {"repose"},
     overrides}};

}  // namespace calbench::gap
