#pragma once
#include <algorithm>
#include <cmath>

#include "dem/contact/contact.hpp"

namespace calbench::dem::contact::rolling {

/// Relative-velocity-dependent constant torque (EDEM's "RVD Rolling Resistance"; Ai, Chen, Rotter,
/// Ooi 2011, "type A"):
///   T_i = -mu_r F_n r* omega_hat_r = -T_j,   omega_hat_r = (omega_i - omega_j) / |omega_i - omega_j|,
/// with r* the pair's effective radius (the sphere's radius against a wall) and F_n the repulsive
/// normal force (>= 0, damping included). Equal and opposite, so it conserves angular momentum.
struct RvdRolling {
  static constexpr const char* name = "rvd";
  void evaluate(const ContactInput& in, ContactHistory&, ContactOutput& out) const {
    const double spin = in.relative_angular_velocity.norm();
    if (spin == 0.0) return;
    const double scale =
        in.pair->measured.rolling_friction * std::max(out.normal_force, 0.0) * in.effective_radius / spin;
    out.rolling_torque_i = in.relative_angular_velocity * (-scale);
    out.rolling_torque_j = -out.rolling_torque_i;
  }
};

}  // namespace calbench::dem::contact::rolling
