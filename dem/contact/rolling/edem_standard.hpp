#pragma once
#include <algorithm>
#include <cmath>

#include "dem/contact/contact.hpp"

namespace calbench::dem::contact::rolling {

/// EDEM's standard rolling friction (Altair EDEM documentation, "Standard Rolling Friction Model";
/// Sakaguchi et al. 1993), the model the paper's EDEM runs used [Paper 000, eq. 5]:
///   T_i = -mu_r F_n R_i omega_hat_i,   T_j = -mu_r F_n R_j omega_hat_j,
/// with R_i the distance of the contact point from body i's centre of mass and omega_hat_i the unit
/// vector of body i's own angular velocity (not the relative one). Each body is braked against its
/// own spin, so the two torques are not equal and opposite; a wall (R_j = 0) takes none. For a
/// free sphere R_i is its radius less half the overlap; for a clump's sphere it is the distance to
/// the clump's centre, which for a stalk's end spheres is several times the sphere's radius.
/// F_n is the repulsive normal force (>= 0, damping included). Valid as long as the body spins:
/// like every constant-torque law it flips direction with omega and holds no static moment.
/// Against a wall the spin is taken relative to the wall's rotation (our reading: the documented
/// formula has fixed geometry in mind, and a body's own spin would brake a stalk carried round by
/// a tilting plate, pushing it to roll on a plate it rests on); for a fixed wall the two agree.
struct EdemStandardRolling {
  static constexpr const char* name = "edem_standard";
  void evaluate(const ContactInput& in, ContactHistory&, ContactOutput& out) const {
    const double load = in.pair->measured.rolling_friction * std::max(out.normal_force, 0.0);
    const Vec3& omega_i = in.radius_j == 0.0 ? in.relative_angular_velocity : in.angular_velocity_i;
    const double spin_i = omega_i.norm(), spin_j = in.angular_velocity_j.norm();
    if (spin_i > 0.0) out.rolling_torque_i = omega_i * (-load * in.body_arm_i / spin_i);
    if (spin_j > 0.0 && in.body_arm_j > 0.0)
      out.rolling_torque_j = in.angular_velocity_j * (-load * in.body_arm_j / spin_j);
  }
};

}  // namespace calbench::dem::contact::rolling
