#pragma once
#include <algorithm>
#include <cmath>

#include "dem/contact/contact.hpp"

namespace calbench::dem::contact::rolling {

/// Constant directional torque with each sphere's own radius and the relative spin:
///   T_i = -mu_r F_n r_i omega_hat_r,  T_j = +mu_r F_n r_j omega_hat_r,
///   omega_hat_r = (omega_i - omega_j)/|omega_i - omega_j|.
/// A mix of two conventions, and neither peer's: EDEM's standard model (edem_standard) takes the
/// distance of the contact point from the body's centre and the body's own spin, EDEM's RVD and
/// LIGGGHTS's cdt take r* and the relative spin. For a free sphere on a wall it equals
/// edem_standard to O(delta/r); for a clump's small spheres its torque is several times smaller.
/// Kept to reproduce results made with it. F_n is the repulsive normal force (>= 0). The
/// direction flips when omega changes sign, so a body at rest chatters at round-off level instead
/// of holding a static rolling moment (use EPSD for that).
struct ConstantDirectionalTorqueRolling {
  static constexpr const char* name = "cdt";
  void evaluate(const ContactInput& in, ContactHistory&, ContactOutput& out) const {
    const double spin = in.relative_angular_velocity.norm();
    if (spin == 0.0) return;
    const double scale = in.pair->measured.rolling_friction * std::max(out.normal_force, 0.0) / spin;
    const Vec3 direction_times_load = in.relative_angular_velocity * scale;
    out.rolling_torque_i = -direction_times_load * in.radius_i;
    out.rolling_torque_j = direction_times_load * in.radius_j;
  }
};

}  // namespace calbench::dem::contact::rolling
