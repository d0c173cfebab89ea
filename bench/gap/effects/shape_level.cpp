// Shape fidelity of the stalk particle: the clump level one step finer or coarser than the test's
// configured one, in the order coarse (4 spheres) < medium (49) < paper (596, the model of section
// 2.2.2 and Figure 3 of Liu et al., cotton stalk DEM calibration, open access). A coarser chain has
// bumps where the real stalk has a smooth side and flat ends, so it rolls and packs differently.
// Neutral: shift 0, the configured level itself (set explicitly).
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "bench/gap/effect.hpp"

namespace calbench::gap {
namespace {

const std::vector<std::string> order{"coarse", "medium", "paper"};

std::string shifted(const config::Table& table, const std::string& key, double shift) {
  const std::string level = table.string(key);
  const auto it = std::find(order.begin(), order.end(), level);
  if (it == order.end())
    throw std::invalid_argument("effect 'shape_level': the baseline's " + table.path() + "." + key + " = '" + level +
                                "' is not one of coarse, medium, paper");
  const long index = (it - order.begin()) + std::lround(shift);
  if (index < 0 || index >= static_cast<long>(order.size()))
    throw std::invalid_argument("effect 'shape_level': no level " + std::to_string(std::lround(shift)) +
                                " step(s) from '" + level + "' (" + table.path() + "." + key +
                                "); the levels are coarse, medium, paper");
  return order[static_cast<std::size_t>(index)];
}

std::vector<std::string> overrides(const std::string& test, const EffectValue& v, const config::Table& baseline) {
  const double shift = number_of(v);
  if (shift != std::round(shift))
    throw std::invalid_argument("effect 'shape_level': expected a whole number of level steps, got " +
                                to_config_text(v));
  if (test == "repose") return {assign("particles.level", shifted(baseline.table("particles"), "level", shift))};
  std::vector<std::string> out{assign("particle.level", shifted(baseline.table("particle"), "level", shift))};
  if (test == "density") out.push_back(assign("bulk.level", shifted(baseline.table("bulk"), "level", shift)));
  return out;
}

}  // namespace

const EffectRegistration shape_level{
    {"shape_level", "particle",
     "shape fidelity: the stalk clump one level finer (+1) or coarser (-1) than configured (coarse < medium < paper)",
     {"level_shift", "1", "whole steps along coarse (4 spheres) < medium (49) < paper (596)", 0.0, -2.0, 2.0, {}},
     {"restitution", "rolling", "incline", "density", "repose"},
     overrides}};

}  // namespace calbench::gap
