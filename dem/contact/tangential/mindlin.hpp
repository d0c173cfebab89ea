#pragma once
#include <algorithm>
#include <cmath>

#include "dem/contact/contact.hpp"

namespace calbench::dem::contact::tangential {

/// Mindlin no-slip tangential spring with history and Coulomb cap [Paper 000, eq. 1–2;
/// Mindlin 1949; EDEM Hertz–Mindlin (no slip)]:
///   F_t = -S_t delta_t - c_t v_t,  S_t = 8 G* sqrt(r* delta_n),  |F_t| <= mu_s |F_n|.
/// delta_t accumulates v_t dt; each step it is first rotated onto the current tangent plane
/// (projected, then rescaled to keep its length) so a rolling pair does not store a spurious
/// normal component. The cap mu_s max(F_n, 0) (no friction under a net pull) bounds the spring
/// (delta_t is rescaled, LIGGGHTS' rule) and then the total with the dashpot. Resetting delta_t
/// from the capped total instead (as if the dashpot were part of the spring) reverses the spring
/// early in an impact, when the dashpot ~delta^1/4 dominates, and drives the slip forward.
/// G* is Mindlin's ((2-nu_i)/G_i + (2-nu_j)/G_j)^-1 as EDEM and LIGGGHTS use it; the paper's
/// eq. (2) writes G* = E*/(2(1+nu)), a looser form that gives a 1.9x stiffer spring for nu = 0.35.
struct MindlinTangential {
  static constexpr const char* name = "mindlin";
  void evaluate(const ContactInput& in, ContactHistory& history, ContactOutput& out) const {
    const Vec3& n = in.normal;
    Vec3& displacement = history.tangential_displacement;
    const double old_length_sq = displacement.squaredNorm();
    if (old_length_sq > 0.0) {
      displacement -= n * n.dot(displacement);
      const double new_length_sq = displacement.squaredNorm();
      if (new_length_sq > 0.0) displacement *= std::sqrt(old_length_sq / new_length_sq);
    }
    const Vec3 tangential_velocity = in.relative_velocity - n * n.dot(in.relative_velocity);
    displacement += tangential_velocity * in.time_step;

    const double stiffness = 8.0 * in.pair->effective_shear_modulus * in.contact_radius;
    const double limit = in.pair->measured.sliding_friction * std::max(out.normal_force, 0.0);
    Vec3 force = -stiffness * displacement;
    const double spring_sq = force.squaredNorm();
    if (spring_sq > limit * limit) {
      // Gross sliding: the spring is held at the Coulomb limit and friction alone dissipates.
      const double scale = limit / std::sqrt(spring_sq);
      displacement *= scale;
      force *= scale;
    } else {
      force -= out.tangential_damping_factor * std::sqrt(stiffness) * tangential_velocity;
      const double total_sq = force.squaredNorm();
      if (total_sq > limit * limit) force *= limit / std::sqrt(total_sq);  // the dashpot obeys Coulomb too
    }
    out.tangential_force = force;
  }
};

}  // namespace calbench::dem::contact::tangential
