#pragma once
// The bonds of a simulation in structure-of-arrays form, and the one function that turns them
// into forces (the parallel bond of dem/bond/parallel_bond.hpp). An empty store is the `none`
// case: no call touches a sphere, and the neighbour list excludes nothing, so a simulation
// without bonds is bit for bit the one before bonds existed (tests/dem/test_bond_neutral.cpp).
//
// A bond joins two free spheres (not clump members: a rigid body needs no cement). While it is
// intact the pair is left out of the neighbour list, so the contact law does not also push the
// (usually overlapping) spheres apart; when it breaks the pair is listed again at the next list
// build and meets through the contact law like any other pair.
#include <cstdint>
#include <unordered_set>
#include <vector>

#include "dem/bond/parallel_bond.hpp"
#include "dem/bytes.hpp"
#include "dem/neighbour/verlet_list.hpp"
#include "dem/particles/spheres.hpp"

namespace calbench::dem::bond {

/// One bond as a probe sees it.
struct BondState {
  std::uint32_t first, second;  ///< sphere indices (i, j); the normal points from j to i
  bool intact;
  double normal_force;          ///< [N] elastic, > 0 compression (pushes i away from j)
  Vec3 shear_force;             ///< [N] elastic, on i
  double twisting_moment;       ///< [N m] on i, about the bond axis
  Vec3 bending_moment;          ///< [N m] on i
  double tensile_stress;        ///< [Pa] sigma of parallel_bond.hpp
  double shear_stress;          ///< [Pa] tau
  double length;                ///< [m] centre distance at the last evaluation
  double rest_length;           ///< [m] centre distance when the bond was made
};

class BondStore {
 public:
  /// Adds a bond between spheres i and j of `spheres` at their current positions (the bond is
  /// then unloaded). Throws std::invalid_argument for i == j, an index out of range, a clump
  /// member, a pair already bonded, coincident centres or parameters out of range.
  std::size_t add(std::uint32_t i, std::uint32_t j, const BondParameters& parameters,
                  const particles::SphereStore& spheres);

  std::size_t size() const { return first_.size(); }
  bool empty() const { return first_.empty(); }
  std::size_t intact_count() const { return size() - broken_; }
  std::size_t broken_count() const { return broken_; }
  BondState state(std::size_t k) const;
  const BondParameters& parameters(std::size_t k) const { return parameter_sets_[parameter_index_[k]]; }

  /// Adds every intact bond's force and torque on sphere i to force[i] and torque[i] (arrays of
  /// spheres.size(), e.g. the spheres' own sums or a thread's buffer that is summed later),
  /// advancing the bonds' incremental state by `dt`, and breaks the bonds whose stress exceeds
  /// their strength (their force is then not applied). Reads positions and (half-step)
  /// velocities only. Serial: bonds are few beside contacts. Returns the number of bonds broken
  /// in this call; the caller must then rebuild its neighbour list.
  std::size_t add_forces(const particles::SphereStore& spheres, Vec3* force, Vec3* torque, double dt);

  /// Pairs of intact bonds, for VerletList::build; recomputed after bonds change or move.
  const neighbour::ExcludedPairs& excluded_pairs(std::size_t sphere_count);

  /// Estimate from above of the highest angular frequency of the bond network [rad/s]: the
  /// largest row sum of |M^-1/2 K M^-1/2| (Gershgorin's circle theorem) over each sphere's
  /// translation and rotation, taking every spring at its largest stiffness and every 3 x 3
  /// block as a scalar; dampers left out. Velocity Verlet is stable below dt = 2 / omega_max;
  /// 0 without bonds.
  double highest_frequency_estimate(const particles::SphereStore& spheres) const;
  /// The same estimate of the highest decay rate gamma = c / m of the bond dampers [1/s]; 0
  /// without damping. Dampers add up over a sphere's bonds: with ten to forty bonds per sphere
  /// (the paper-level stalk) gamma exceeds omega for damping ratios above about 0.2.
  double highest_damping_rate_estimate(const particles::SphereStore& spheres) const;
  /// A time step below which velocity Verlet is stable on the bond network, 2 / (omega + gamma)
  /// (it is 2 / omega undamped and tends to 2 / gamma, the explicit damper's limit, when the
  /// damping dominates); infinite without bonds. Take a fraction of it (a quarter, say).
  double stable_time_step(const particles::SphereStore& spheres) const;

  /// Spheres were renumbered: old index i is now old_to_new[i] (a permutation).
  void permute(const std::vector<std::uint32_t>& old_to_new);
  /// Spheres were removed (old_to_new[i] = -1): their bonds go, the others are renumbered.
  void remap(const std::vector<long>& old_to_new);

  void save(ByteWriter& out) const;
  void load(ByteReader& in);

 private:
  double row_sum_bound(const particles::SphereStore& spheres, bool damping) const;

  std::vector<std::uint32_t> first_, second_;
  std::vector<std::uint32_t> parameter_index_;
  std::vector<BondParameters> parameter_sets_;
  std::vector<double> radius_;        // [m] R_b
  std::vector<double> rest_length_;   // [m]
  std::vector<double> length_;        // [m] at the last evaluation
  std::vector<Vec3> axis_;            // unit, from j to i, at the last evaluation
  std::vector<double> normal_force_;  // [N]
  std::vector<Vec3> shear_force_;     // [N]
  std::vector<double> twisting_moment_;  // [N m]
  std::vector<Vec3> bending_moment_;     // [N m]
  std::vector<std::uint8_t> intact_;
  std::size_t broken_ = 0;
  neighbour::ExcludedPairs excluded_;
  bool excluded_valid_ = false;
  std::unordered_set<std::uint64_t> keys_;  // intact pairs (lower index high), for add()'s check
  bool keys_valid_ = false;
};

}  // namespace calbench::dem::bond
