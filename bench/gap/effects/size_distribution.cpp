// The size distribution of the chopped stalks. The paper generates particles "at random from 0.5 to
// 1 times" the 20 x 10 mm model (Liu et al., cotton stalk DEM calibration, open access, section
// 2.2.2) while the real stalks were 5-15 mm across and 10-20 mm long (section 2.1); the lower end of
// the uniform size factor is the effect's parameter (the upper stays at the template's 1).
// Neutral: 0.5, the template's min_factor (data/particles/cotton_stalk.toml).
#include "bench/gap/effect.hpp"

namespace calbench::gap {
namespace {

std::vector<std::string> overrides(const std::string& test, const EffectValue& v, const config::Table&) {
  // The repose test's pile is made of [particles] (many), the plate tests' of one [particle].
  return {assign(test == "repose" ? "particles.size_min_factor" : "particle.size_min_factor", number_of(v))};
}

}  // namespace

const EffectRegistration size_distribution{
    {"size_distribution", "particle",
     "lower end of the uniform size factor of section 2.2.2 (0.5 to 1 times the 20 x 10 mm stalk)",
     {"size_min_factor", "1", "smallest size factor of the uniform size law (upper: 1)", 0.5, 0.3, 1.0, {}},
     {"rolling", "incline", "density", "repose"},
     overrides}};

}  // namespace calbench::gap
