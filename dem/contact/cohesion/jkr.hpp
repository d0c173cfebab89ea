#pragma once
#include <cmath>

#include "dem/contact/contact.hpp"

namespace calbench::dem::contact::cohesion {

/// Simplified JKR: the JKR pull-off force F_c = 3/2 pi gamma r* [Johnson, Kendall, Roberts
/// 1971] applied as a constant attraction while the bodies overlap. It reproduces the pull-off
/// load of JKR but not its force–overlap curve or the neck that persists at negative overlap.
struct JkrCohesion {
  static constexpr const char* name = "jkr";
  void evaluate(const ContactInput& in, ContactHistory&, ContactOutput& out) const {
    out.normal_force -= 1.5 * M_PI * in.pair->measured.surface_energy * in.effective_radius;
  }
};

}  // namespace calbench::dem::contact::cohesion
