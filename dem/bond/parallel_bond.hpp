#pragma once
// The parallel bond of Potyondy and Cundall [PotyondyCundall2004: "A bonded-particle model for
// rock", Int. J. Rock Mech. Min. Sci. 41 (2004) 1329-1364, section 2.2], as EDEM calls it
// "Hertz-Mindlin with bonding": a disc of cement of radius R_b between two spheres, elastic in
// all six relative motions, that breaks for good when its peak stress exceeds a strength.
//
// Geometry of the disc (R_b = radius_multiplier * min(r_i, r_j)):
//   A = pi R_b^2,   I = pi R_b^4 / 4 (bending),   J = pi R_b^4 / 2 (twisting).
// Forces and moments grow incrementally from the relative motion at the bond point, with
// k_n, k_s the stiffnesses per unit area [Pa/m]:
//   dF_n = -k_n A dU_n   (F_n > 0 pushes i away from j, so a stretched bond has F_n < 0)
//   dF_s = -k_s A dU_s,  dM_t = -k_s J dtheta_n,  dM_b = -k_n I dtheta_s
// (U: relative displacement of i's side against j's at the bond point, theta: relative
// rotation omega_i - omega_j, subscripts n along and s across the bond axis). The peak stresses
// on the disc's rim are
//   sigma = -F_n / A + |M_b| R_b / I     (tension positive),
//   tau   = |F_s| / A + |M_t| R_b / J,
// and the bond breaks when sigma > critical_normal_stress or tau > critical_shear_stress; it
// then carries nothing and the two spheres meet through the contact law like any others.
//
// Validity: small relative rotations per step (the shear force and bending moment are turned
// with the bond axis each step), linear elastic cement, brittle failure; no plasticity, no
// softening. A uniform chain of touching spheres of radius r and bond length L_b = 2 r, with
// R_b = r, behaves as a rod of cross-section A and Young's modulus E = k_n L_b, and bending
// stiffness E I (tests/dem/test_bond_beam.cpp).
#include <array>
#include <cmath>

#include "dem/parameter.hpp"
#include "dem/vector.hpp"

namespace calbench::dem::bond {

/// What one bond is made of (immutable; many bonds share one).
struct BondParameters {
  double normal_stiffness = 1e12;   ///< [Pa/m] k_n, normal stiffness per unit area
  double shear_stiffness = 5e11;    ///< [Pa/m] k_s, shear stiffness per unit area
  double radius_multiplier = 1.0;   ///< [1] R_b / min(r_i, r_j)
  double critical_normal_stress = INFINITY;  ///< [Pa] tensile strength sigma_c
  double critical_shear_stress = INFINITY;   ///< [Pa] shear strength tau_c
  /// [1] zeta, fraction of critical damping of each bond spring (a dashpot beside it, see
  /// bond_damping_coefficient). EDEM and [PotyondyCundall2004] have none (PFC damps each sphere
  /// instead), so 0 is the default and reproduces them; quasi-static lab tests set a few tenths
  /// so that the elastic waves of a loading die out. Damping forces never count toward the
  /// stresses that break a bond.
  double damping_ratio = 0.0;

  static constexpr std::array<ParameterSpec, 6> parameters{{
      {"normal_stiffness", "Pa/m", 1e12, 0.0, 1e20, "bond normal stiffness per unit area k_n"},
      {"shear_stiffness", "Pa/m", 5e11, 0.0, 1e20, "bond shear stiffness per unit area k_s"},
      {"radius_multiplier", "1", 1.0, 1e-3, 10.0, "bond disc radius over the smaller sphere radius"},
      {"critical_normal_stress", "Pa", unbounded, 0.0, unbounded, "tensile strength sigma_c of the bond"},
      {"critical_shear_stress", "Pa", unbounded, 0.0, unbounded, "shear strength tau_c of the bond"},
      {"damping_ratio", "1", 0.0, 0.0, 10.0, "fraction of critical damping of the bond springs (EDEM: 0)"},
  }};

  /// Throws std::invalid_argument naming `where`, the key, the value and the range.
  void validate(std::string_view where) const {
    const double values[] = {normal_stiffness,       shear_stiffness,       radius_multiplier,
                             critical_normal_stress, critical_shear_stress, damping_ratio};
    for (std::size_t k = 0; k < parameters.size(); ++k) parameters[k].check(values[k], where);
  }
};

/// Section properties of the bond disc of radius R_b.
struct BondSection {
  double radius;  ///< [m] R_b
  double area;    ///< [m^2] A = pi R_b^2
  double bending_inertia;  ///< [m^4] I = pi R_b^4 / 4
  double polar_inertia;    ///< [m^4] J = pi R_b^4 / 2
};

inline BondSection bond_section(double bond_radius) {
  const double r2 = bond_radius * bond_radius;
  return {bond_radius, M_PI * r2, 0.25 * M_PI * r2 * r2, 0.5 * M_PI * r2 * r2};
}

/// sigma = -F_n / A + |M_b| R_b / I [Pa], the largest tensile stress on the rim.
inline double max_tensile_stress(double normal_force, double bending_moment, const BondSection& s) {
  return -normal_force / s.area + std::abs(bending_moment) * s.radius / s.bending_inertia;
}

/// tau = |F_s| / A + |M_t| R_b / J [Pa], the largest shear stress on the rim.
inline double max_shear_stress(double shear_force, double twisting_moment, const BondSection& s) {
  return std::abs(shear_force) / s.area + std::abs(twisting_moment) * s.radius / s.polar_inertia;
}

/// Dashpot coefficient c = 2 zeta sqrt(K m) of a spring of stiffness K between two bodies of
/// effective mass (or moment of inertia) m: zeta = 1 is critical damping of the pair alone.
inline double bond_damping_coefficient(double damping_ratio, double stiffness, double effective_inertia) {
  return 2.0 * damping_ratio * std::sqrt(stiffness * effective_inertia);
}

}  // namespace calbench::dem::bond
