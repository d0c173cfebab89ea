#pragma once
// What one contact evaluation sees and produces. The contact law calls its axes in one fixed
// order (LIGGGHTS src/contact_models.h): normal -> damping -> tangential -> rolling -> cohesion;
// each axis reads what the earlier ones wrote into ContactOutput and adds its own part.
#include "dem/material/material.hpp"
#include "dem/vector.hpp"

namespace calbench::dem::contact {

/// Geometry and kinematics of a contact between body i and body j (j may be a wall).
struct ContactInput {
  double overlap;               ///< [m] delta_n > 0 when in contact
  double contact_radius;        ///< [m] Hertz contact radius a = sqrt(r* delta_n), shared by the axes
  Vec3 normal;                  ///< unit vector from j towards i
  Vec3 relative_velocity;       ///< [m/s] velocity of i relative to j at the contact point
  Vec3 relative_angular_velocity;  ///< [rad/s] omega_i - omega_j
  Vec3 angular_velocity_i;      ///< [rad/s] body i's own (a clump's, for its spheres)
  Vec3 angular_velocity_j;      ///< [rad/s] body j's own; a wall's rotation rate
  double effective_radius;      ///< [m] r* = r_i r_j / (r_i + r_j), eq. (2); r_i for a wall
  double effective_mass;        ///< [kg] m* = (1/m_i + 1/m_j)^-1, eq. (4); m_i for a wall
  double radius_i, radius_j;    ///< [m] radius_j = 0 for a wall
  /// [m] distance from the contact point to the centre of mass of body i / j (a clump's, for its
  /// spheres; the sphere's own centre for a free sphere); 0 for a wall. Filled only for a rolling
  /// model that reads it (ContactLaw::needs_body_arms), else 0.
  double body_arm_i, body_arm_j;
  double rolling_inertia;       ///< [kg m^2] effective inertia for rolling about the contact (EPSD)
  double time_step;             ///< [s]
  const material::MixedPair* pair;
};

/// State carried by a contact from one step to the next (MercuryDPM's Interaction).
struct ContactHistory {
  Vec3 tangential_displacement = Vec3::Zero();  ///< [m] delta_t of eq. (1)
  Vec3 rolling_spring_torque = Vec3::Zero();    ///< [N m] EPSD spring torque M^k

  /// Forgets the contact; writes only when there is something to forget (most listed pairs are
  /// not touching, and rewriting their history every step costs memory bandwidth).
  void clear() {
    if (!tangential_displacement.isZero(0.0) || !rolling_spring_torque.isZero(0.0)) *this = ContactHistory{};
  }
};

/// Forces and torques on body i (j receives the reaction, see the torque fields).
struct ContactOutput {
  double normal_force = 0.0;         ///< [N] along `normal`, positive pushes i away from j
  double elastic_normal_force = 0.0; ///< [N] the normal axis's part of normal_force (before damping)
  double normal_stiffness = 0.0;     ///< [N/m] S_n of eq. (4), written by the normal axis
  double tangential_damping_factor = 0.0;  ///< [kg^0.5] c_t = factor * sqrt(S_t), from the damping axis
  Vec3 tangential_force = Vec3::Zero();    ///< [N] on i, in the tangent plane
  Vec3 rolling_torque_i = Vec3::Zero();    ///< [N m] extra torque on i (beyond r x F)
  Vec3 rolling_torque_j = Vec3::Zero();    ///< [N m] extra torque on j
};

}  // namespace calbench::dem::contact
