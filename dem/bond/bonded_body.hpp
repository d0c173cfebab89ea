#pragma once
// A particle of overlapping spheres (a clump shape, such as the cotton stalk of
// dem/particle/stalk.hpp) built as free spheres held together by parallel bonds instead of as a
// rigid clump: the form for compression and for flexible-stalk studies (the paper builds its
// stalk "by bonding the elements of nonequal-diameter basic particles", section 2.2.2 of
// Liu et al., "Calibration and Test of Contact Parameters between Chopped Cotton Stalks Using
// Response Surface Methodology").
#include <cstdint>
#include <utility>
#include <vector>

#include "dem/bond/parallel_bond.hpp"
#include "dem/clump/mass_properties.hpp"
#include "dem/particle/stalk.hpp"
#include "dem/simulation.hpp"

namespace calbench::dem::bond {

/// The pairs (i < j) of a shape whose spheres overlap or touch: centre distance at most
/// (r_i + r_j) (1 + relative_tolerance). These are the pairs a bonded body bonds.
std::vector<std::pair<std::uint32_t, std::uint32_t>> touching_pairs(const clump::ClumpShape& shape,
                                                                    double relative_tolerance = 1e-9);

/// Where a bonded body lives in the simulation.
struct BondedBody {
  std::size_t first_sphere = 0, sphere_count = 0;  ///< its spheres are contiguous
  std::size_t first_bond = 0, bond_count = 0;
  double mass = 0.0;          ///< [kg] total, = the union mass of `properties`
  double mass_scale = 1.0;    ///< [1] sphere masses over (material density x sphere volume)
};

/// Adds `shape` as free spheres of `material`, its centre of mass (`properties.centre`) at
/// `position`, turned by `orientation`, all moving with `velocity`, and bonds every touching
/// pair with `parameters`. The spheres overlap, so their volumes add up to more than the union's:
/// each sphere's mass and moment of inertia are scaled by the same factor so that the total mass
/// is the union's, `properties.mass` (the density is applied to the union volume, as for the
/// clump). Throws std::invalid_argument if the bonds do not connect all spheres into one body.
BondedBody add_bonded_body(Simulation& sim, const clump::ClumpShape& shape, const clump::MassProperties& properties,
                           int material, const BondParameters& parameters, const Vec3& position,
                           const Quaternion& orientation = Quaternion::Identity(),
                           const Vec3& velocity = Vec3::Zero());

/// The stalk particle of dem/particle/stalk.hpp (any level) as a bonded body; its mass
/// properties were computed at the template's density.
inline BondedBody add_bonded_stalk(Simulation& sim, const particle::StalkParticle& stalk, int material,
                                   const BondParameters& parameters, const Vec3& position,
                                   const Quaternion& orientation = Quaternion::Identity(),
                                   const Vec3& velocity = Vec3::Zero()) {
  return add_bonded_body(sim, stalk.shape, stalk.mass, material, parameters, position, orientation, velocity);
}

}  // namespace calbench::dem::bond
