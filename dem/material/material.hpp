#pragma once
// Materials and the material-pair table. Material properties belong to one material; contact
// parameters (restitution, friction, cohesion) belong to a pair of materials and are measured as
// such (the paper's Table 1: stalk–stalk, stalk–steel). The table also holds the mixed values of
// eq. (2) so the contact loop never recomputes them. Models are immutable; the table is data.
#include <array>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "dem/parameter.hpp"

namespace calbench::dem::material {

/// Intrinsic properties of one material.
struct Material {
  std::string name;
  double density;          ///< [kg/m^3]
  double youngs_modulus;   ///< [Pa]
  double poisson_ratio;    ///< [1]

  static constexpr std::array<ParameterSpec, 3> parameters{{
      {"density", "kg/m^3", 1000.0, 1e-3, 1e6, "mass per unit volume of the solid"},
      {"youngs_modulus", "Pa", 1e7, 1e2, 1e13, "Young's modulus E used by the Hertz contact"},
      {"poisson_ratio", "1", 0.3, -0.99, 0.4999, "Poisson's ratio nu"},
  }};

  /// Shear modulus G = E / (2 (1 + nu)) [Pa].
  double shear_modulus() const { return youngs_modulus / (2.0 * (1.0 + poisson_ratio)); }

  /// Throws std::invalid_argument naming the material and the key when a value is out of range.
  void validate() const;
};

/// Contact parameters of one pair of materials, as measured for that pair.
struct PairParameters {
  double restitution = 0.5;              ///< [1] coefficient of restitution e
  double sliding_friction = 0.5;         ///< [1] static (Coulomb) friction coefficient mu_s
  double rolling_friction = 0.0;         ///< [1] rolling friction coefficient mu_r
  double cohesion_energy_density = 0.0;  ///< [J/m^3] EDEM linear cohesion k
  double surface_energy = 0.0;           ///< [J/m^2] JKR surface energy gamma

  static constexpr std::array<ParameterSpec, 5> parameters{{
      {"restitution", "1", 0.5, 1e-4, 1.0, "coefficient of restitution e of a head-on impact"},
      {"sliding_friction", "1", 0.5, 0.0, 10.0, "Coulomb friction coefficient mu_s"},
      {"rolling_friction", "1", 0.0, 0.0, 1.0, "rolling friction coefficient mu_r (eq. 5)"},
      {"cohesion_energy_density", "J/m^3", 0.0, 0.0, 1e9, "linear cohesion: force per contact area"},
      {"surface_energy", "J/m^2", 0.0, 0.0, 1e3, "JKR surface energy gamma"},
  }};

  void validate(const std::string& where) const;
};

/// The mixed values of eq. (2) and (4) for a pair, computed once when the table is built.
struct MixedPair {
  PairParameters measured;
  double effective_youngs_modulus;  ///< [Pa] E* = (((1-nu_i^2)/E_i + (1-nu_j^2)/E_j))^-1, eq. (2)
  double effective_shear_modulus;   ///< [Pa] G* = ((2-nu_i)/G_i + (2-nu_j)/G_j)^-1 (Mindlin, EDEM)
  double damping_ratio;             ///< [1] beta = ln e / sqrt(ln^2 e + pi^2), eq. (4); <= 0
};

/// Materials plus one PairParameters per unordered pair of them. Every pair must be set before the
/// table is used; `finalise` says which one is missing.
class PairTable {
 public:
  /// Adds a material; returns its index. Names are unique.
  int add_material(const Material& material);
  /// Sets the contact parameters of the unordered pair (a, b), by name.
  void set_pair(const std::string& a, const std::string& b, const PairParameters& parameters);
  /// Computes the mixed values; throws std::invalid_argument naming a missing pair.
  void finalise();
  /// The time-scale knob EDEM users know as "reduced shear modulus": every material's Young's
  /// modulus (and with it, at fixed nu, its shear modulus) times `factor`, 0 < factor <= 1. The
  /// Rayleigh step grows as factor^(-1/2); restitution and friction coefficients are kept, so what
  /// changes is how soft contacts are (Hertz overlaps grow as factor^(-2/5) at a given impact speed,
  /// as factor^(-2/3) under a given load). Call before the table is used (finalise() again after).
  /// tests/dem/test_modulus_scale.cpp measures how far bulk results move.
  void scale_moduli(double factor);

  int material_count() const { return static_cast<int>(materials_.size()); }
  const Material& material(int index) const { return materials_.at(index); }
  std::optional<int> find(const std::string& name) const;
  int index_of(const std::string& name) const;  ///< throws naming the unknown material

  /// The mixed pair for material indices (a, b); valid after finalise().
  const MixedPair& pair(int a, int b) const { return mixed_[a * materials_.size() + b]; }
  const std::vector<Material>& materials() const { return materials_; }

 private:
  std::vector<Material> materials_;
  std::vector<std::optional<PairParameters>> measured_;  // n x n, symmetric
  std::vector<MixedPair> mixed_;
};

/// beta of eq. (4): ln e / sqrt(ln^2 e + pi^2) [Paper 000, eq. 4; EDEM Hertz–Mindlin (no slip)].
inline double damping_ratio_from_restitution(double restitution) {
  const double log_e = std::log(restitution);
  return log_e / std::sqrt(log_e * log_e + M_PI * M_PI);
}

}  // namespace calbench::dem::material
