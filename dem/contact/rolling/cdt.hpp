#pragma once
#include <algorithm>
#include <cmath>

#include "dem/contact/contact.hpp"

namespace calbench::dem::contact::rolling {

/// Constant directional torque (EDEM's standard rolling friction, Ai et al. 2011 "type A"):
///   T_i = -mu_r F_n R_i omega_hat,   omega_hat = (omega_i - omega_j)/|omega_i - omega_j|
/// [Paper 000, eq. 5; Zhou et al. 1999]. The paper writes omega_i; EDEM and this model use the
/// unit vector of the relative angular velocity, so the torque does not scale with spin rate.
/// F_n is the repulsive normal force (>= 0). Each body gets the torque with its own radius, as in
/// EDEM. Known limitation: the direction flips when omega changes sign, so a body at rest
/// chatters at round-off level instead of holding a static rolling moment (use EPSD for that).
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
