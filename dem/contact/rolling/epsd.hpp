#pragma once
#include <algorithm>
#include <cmath>

#include "dem/contact/contact.hpp"

namespace calbench::dem::contact::rolling {

/// Elastic–plastic spring–dashpot rolling resistance [Ai, Chen, Rotter, Ooi 2011, "type C"]:
///   M^k += -k_r dtheta_r,  k_r = 2.25 S_n mu_r^2 r*^2,  |M^k| <= M_m = mu_r r* F_n,
///   M^d = -C_r omega_r,    C_r = 2 eta_r sqrt(I_r k_r),  M^d = 0 once M^k reaches M_m (f = 0),
/// with dtheta_r = omega_r dt the relative rolling rotation (twist about the normal removed) and
/// I_r the effective inertia of the pair about the contact point. Holds a static moment (a ball
/// can rest on a slope), unlike the constant directional torque.
struct EpsdRolling {
  static constexpr const char* name = "epsd";
  double viscous_damping_ratio = 0.3;  ///< [1] eta_r, Ai et al. recommend 0.3

  void evaluate(const ContactInput& in, ContactHistory& history, ContactOutput& out) const {
    const Vec3& n = in.normal;
    Vec3 rolling_velocity = in.relative_angular_velocity - n * n.dot(in.relative_angular_velocity);
    const double mu_r = in.pair->measured.rolling_friction;
    const double radius = in.effective_radius;
    const double stiffness = 2.25 * out.normal_stiffness * mu_r * mu_r * radius * radius;
    Vec3& spring = history.rolling_spring_torque;
    spring -= n * n.dot(spring);  // keep it in the current tangent plane
    spring -= stiffness * in.time_step * rolling_velocity;
    const double limit = mu_r * radius * std::max(out.normal_force, 0.0);
    Vec3 torque;
    const double magnitude = spring.norm();
    if (magnitude >= limit) {
      if (magnitude > 0.0) spring *= limit / magnitude;
      torque = spring;
    } else {
      const double damping = 2.0 * viscous_damping_ratio * std::sqrt(in.rolling_inertia * stiffness);
      torque = spring - damping * rolling_velocity;
    }
    out.rolling_torque_i = torque;
    out.rolling_torque_j = -torque;
  }
};

}  // namespace calbench::dem::contact::rolling
