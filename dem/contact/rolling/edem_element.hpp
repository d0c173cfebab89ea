#pragma once
#include <algorithm>
#include <cmath>

#include "dem/contact/contact.hpp"

namespace calbench::dem::contact::rolling {

/// EDEM's standard rolling friction read per element: the documented formula
///   T_i = -mu_r F_n R_i omega_hat_i
/// (Altair EDEM documentation, "Standard Rolling Friction Model"; [Paper 000, eq. 5] calls R_i
/// "the radius of particle i") with R_i the distance of the contact point from the centre of the
/// contacting sphere element (r_i - delta/2 against a sphere, r_i - delta against a wall), not from
/// the multi-sphere body's centre of mass as in edem_standard. Which of the two a multi-sphere
/// particle gets in EDEM is not documented; for a free sphere they are the same law. The spin is
/// the body's own (relative to a wall against a wall, as edem_standard), so each body is braked
/// against its own spin and a wall takes no torque. For the paper's 1 mm epidermis spheres on a
/// 5 mm-radius stalk the torque is about five times smaller than edem_standard's.
struct EdemElementRolling {
  static constexpr const char* name = "edem_element";
  void evaluate(const ContactInput& in, ContactHistory&, ContactOutput& out) const {
    const double load = in.pair->measured.rolling_friction * std::max(out.normal_force, 0.0);
    const bool wall = in.radius_j == 0.0;
    const Vec3& omega_i = wall ? in.relative_angular_velocity : in.angular_velocity_i;
    const double arm_i = in.radius_i - (wall ? in.overlap : 0.5 * in.overlap);
    const double spin_i = omega_i.norm(), spin_j = in.angular_velocity_j.norm();
    if (spin_i > 0.0) out.rolling_torque_i = omega_i * (-load * arm_i / spin_i);
    if (spin_j > 0.0 && !wall)
      out.rolling_torque_j = in.angular_velocity_j * (-load * (in.radius_j - 0.5 * in.overlap) / spin_j);
  }
};

}  // namespace calbench::dem::contact::rolling
