#pragma once
#include <cmath>

#include "dem/contact/contact.hpp"

namespace calbench::dem::contact::damping {

/// EDEM Hertz–Mindlin (no slip) damping [Paper 000, eq. 3–4; Tsuji et al. 1992 form]:
///   F_n^d = -2 sqrt(5/6) beta sqrt(S_n m*) v_n,   F_t^d = -2 sqrt(5/6) beta sqrt(S_t m*) v_t,
///   beta = ln e / sqrt(ln^2 e + pi^2) (<= 0), so both forces oppose the relative velocity.
/// The paper writes sqrt(10 S m*/3), which is the same number. beta is the linear-spring value, yet
/// with the Hertz stiffness S_n = 2 E* sqrt(r* delta) and the factor 2 sqrt(5/6) the contact returns e
/// exactly (integrated by CVODE: within 1e-9 over e = 0.05-0.95, tests/dem/test_impact.cpp); what
/// misses e is the explicit time step (up to 0.016 at 20 % of the Rayleigh time).
struct HertzMindlinDamping {
  static constexpr const char* name = "hertz_mindlin";
  void evaluate(const ContactInput& in, ContactHistory&, ContactOutput& out) const {
    const double two_sqrt_five_sixths = 1.8257418583505538;  // 2 sqrt(5/6)
    const double factor = -two_sqrt_five_sixths * in.pair->damping_ratio * std::sqrt(in.effective_mass);
    const double normal_speed = in.relative_velocity.dot(in.normal);
    out.normal_force -= factor * std::sqrt(out.normal_stiffness) * normal_speed;
    out.tangential_damping_factor = factor;
  }
};

}  // namespace calbench::dem::contact::damping
