#pragma once
#include <cmath>

#include "dem/contact/contact.hpp"

namespace calbench::dem::contact::rolling {

/// LIGGGHTS 3.8's `rolling_friction cdt` (src/rolling_model_cdt.h), as that code computes it:
///   T = mu_r F_n^el R omega_hat_r,  less its component along the contact normal (no twist),
///   T_i = -T,  T_j = +T,
/// with omega_hat_r the unit relative angular velocity (normalised before the normal part is
/// removed, so a twisting contact gets less than mu_r F_n R), F_n^el the elastic normal force only
/// (k_n delta_n, no damping), R = r* between two spheres; against a wall R = r_i - delta_n / 2 and
/// omega_hat the sphere's own spin (the wall's rotation is not subtracted). LIGGGHTS hands a
/// multisphere body's angular velocity to each of its spheres, as here.
struct LiggghtsCdtRolling {
  static constexpr const char* name = "liggghts_cdt";
  void evaluate(const ContactInput& in, ContactHistory&, ContactOutput& out) const {
    const bool wall = in.radius_j == 0.0;
    const Vec3& omega = wall ? in.angular_velocity_i : in.relative_angular_velocity;
    const double spin = omega.norm();
    if (spin == 0.0) return;
    const double arm = wall ? in.radius_i - 0.5 * in.overlap : in.effective_radius;
    Vec3 torque = omega * (in.pair->measured.rolling_friction * out.elastic_normal_force * arm / spin);
    torque -= in.normal * in.normal.dot(torque);
    out.rolling_torque_i = -torque;
    out.rolling_torque_j = torque;
  }
};

}  // namespace calbench::dem::contact::rolling
