// The time step. The paper runs EDEM at 20 % of the Rayleigh time (Liu et al., cotton stalk DEM
// calibration, open access, section 2.4.2); at about 11 steps per contact the damping of eq. (3-4)
// no longer returns the input restitution exactly (0.45 comes back as 0.445), and a coarser or finer
// step moves every impact a little. The effect scales the configured fraction of the Rayleigh time.
// Neutral: factor 1.
#include "bench/gap/effect.hpp"

namespace calbench::gap {
namespace {

std::vector<std::string> overrides(const std::string& test, const EffectValue& v, const config::Table& baseline) {
  // The restitution test keeps its step with the contact model, the repose test with its procedure.
  const std::string table = test == "repose" ? "procedure" : "contact";
  return {assign(table + ".time_step_fraction", number_of(v) * baseline.table(table).number("time_step_fraction"))};
}

}  // namespace

const EffectRegistration time_step{
    {"time_step", "procedure", "a coarser or finer time step than the paper's 20 % of the Rayleigh time (2.4.2)",
     {"time_step_factor", "1", "factor on the test's time_step_fraction (0.2 of the Rayleigh time)", 1.0, 0.25, 1.5,
      {}},
     {"restitution", "repose"},
     overrides}};

}  // namespace calbench::gap
