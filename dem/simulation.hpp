#pragma once
// The DEM core's one object: spheres (free or grouped into rigid clumps), walls, a pair table and
// a contact law, advanced by velocity Verlet. A lab test builds one, fills it, runs it in chunks
// and reads probes between chunks. It knows no file format: scenarios are read in bench/.
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "dem/bond/bond_store.hpp"
#include "dem/clump/mass_properties.hpp"
#include "dem/contact/contact_law.hpp"
#include "dem/material/material.hpp"
#include "dem/neighbour/verlet_list.hpp"
#include "dem/particles/spheres.hpp"
#include "dem/walls/wall.hpp"

namespace calbench::dem {

/// Rigid clumps in structure-of-arrays form. Orientation maps body (principal) axes to space;
/// angular momentum is kept in body axes, which is what the rotation splitting advances.
struct ClumpStore {
  std::vector<Vec3> position;                  ///< [m] centre of mass
  std::vector<Vec3> velocity;                  ///< [m/s]
  std::vector<Quaternion> orientation;         ///< body -> space
  std::vector<Vec3> body_angular_momentum;     ///< [kg m^2/s] in body axes
  std::vector<Vec3> principal_inertia;         ///< [kg m^2]
  std::vector<double> mass;                    ///< [kg]
  std::vector<Vec3> force, torque;             ///< [N], [N m] about the centre, space axes
  std::vector<std::uint32_t> first_sphere, sphere_count;
  std::vector<char> fixed;                     ///< 1: frozen in place (see Simulation::fix_clump)
  std::size_t size() const { return mass.size(); }
  Vec3 angular_velocity(std::size_t c) const {
    return orientation[c] * body_angular_momentum[c].cwiseQuotient(principal_inertia[c]);
  }
};

/// Axis-aligned box [lo, hi].
struct Box {
  Vec3 lo, hi;
  bool contains(const Vec3& x) const { return (x.array() >= lo.array()).all() && (x.array() <= hi.array()).all(); }
};

/// The mass a clump's constituent brings to its contacts (their effective mass m* and so the damping
/// of eq. 3-4, and EPSD's rolling inertia). `body`: the whole clump's, as LIGGGHTS's multisphere
/// does; N spheres landing together then act as one contact damped sqrt(N) times harder than one
/// contact of the N-fold stiffness (a flat 4-sphere stalk rebounds at half its restitution).
/// `share`: the constituent's volume share m r_k^3 / sum r^3 of the clump's mass; N equal contacts
/// closing together then damp as that one contact does. The clump's motion uses its mass either way.
enum class ClumpContactMass { body, share };

class Simulation {
 public:
  /// The table is finalised here (throws std::invalid_argument naming a missing pair).
  Simulation(material::PairTable table, contact::ContactLaw law);

  // Setup -------------------------------------------------------------------------------
  void set_gravity(const Vec3& g) { gravity_ = g; }         ///< [m/s^2]
  void set_time_step(double dt) { time_step_ = dt; }       ///< [s]; see integrate/time_step.hpp
  void set_skin(double skin) { skin_ = skin; neighbours_.invalidate(); }  ///< [m] Verlet skin
  void set_threads(int threads);                            ///< OpenMP threads for this object
  /// See ClumpContactMass (default `body`); applies to the clumps already added and to later ones.
  void set_clump_contact_mass(ClumpContactMass m);
  ClumpContactMass clump_contact_mass() const { return clump_contact_mass_; }
  /// Renumber spheres along a space-filling order at neighbour-list builds, so neighbours are
  /// near in memory (a large speed-up for big systems). Indices then change: follow spheres by
  /// `spheres().id`. Ignored while there are clumps (their spheres stay contiguous).
  void set_spatial_sorting(bool on) { spatial_sorting_ = on; }
  /// Adds a free sphere of the material's density; returns its index.
  std::size_t add_sphere(const Vec3& position, double radius, int material, const Vec3& velocity = Vec3::Zero(),
                         const Vec3& angular_velocity = Vec3::Zero());
  /// Adds a rigid clump of `shape` (sphere centres in the shape frame), its mass properties
  /// from the union of the spheres; the shape's centre of mass goes to `position`, its axes are
  /// turned by `orientation`. Returns the clump index.
  std::size_t add_clump(const clump::ClumpShape& shape, int material, const Vec3& position,
                        const Quaternion& orientation = Quaternion::Identity(), const Vec3& velocity = Vec3::Zero(),
                        const Vec3& angular_velocity = Vec3::Zero());
  std::size_t add_clump(const clump::ClumpShape& shape, const clump::MassProperties& properties, int material,
                        const Vec3& position, const Quaternion& orientation, const Vec3& velocity,
                        const Vec3& angular_velocity);
  std::size_t add_wall(const walls::Wall& wall);
  /// Freezes a free sphere or a whole clump where it is (a paved base, a fixture): it takes no
  /// kicks, keeps zero velocity and acts on others as an immovable body (a pair's effective mass is
  /// the moving body's, as against a wall). Two fixed bodies do not interact; a fixed body feels no
  /// walls. There is no unfixing: build a new Simulation for that.
  void fix_sphere(std::size_t i);
  void fix_clump(std::size_t c);
  /// Joins free spheres i and j with a parallel bond (dem/bond/parallel_bond.hpp), unloaded at
  /// their current positions; while it is intact the pair feels the bond instead of the contact
  /// law. Indices are those of now (spatial sorting renumbers the bonds with the spheres).
  /// Returns the bond's index in bonds().
  std::size_t add_bond(std::size_t i, std::size_t j, const bond::BondParameters& parameters);

  /// Removes free spheres and whole clumps whose centre lies outside `box`; returns how many
  /// bodies were removed.
  std::size_t remove_outside(const Box& box);

  // Running ------------------------------------------------------------------------------
  /// Smallest Rayleigh time over all spheres (their radius and material).
  double rayleigh_time() const;
  /// One velocity-Verlet step: half kick, drift (and rotate clumps), move walls, rebuild the
  /// neighbour list if needed, forces, half kick.
  void step() { advance(false); }
  /// `steps` steps. Each step's second half kick shares its pass over the spheres with the next
  /// step's first half kick and drift (the same operations in the same order, so the numbers are
  /// those of `steps` calls of step(), bit for bit): one sweep of the arrays and one thread team
  /// fewer per step.
  void run(std::size_t steps) {
    for (std::size_t s = 0; s < steps; ++s) advance(s + 1 < steps);
  }
  /// Computes forces for the current state without moving anything (called by the first step).
  void compute_forces();

  // State and probes -----------------------------------------------------------------------
  double time() const { return time_; }
  std::uint64_t step_count() const { return step_count_; }
  double time_step() const { return time_step_; }
  /// The spheres, clump constituents at their clump's current pose. Between neighbour-list builds
  /// only the constituents that can touch something (listed in a pair or near a wall) are moved
  /// each step; the others are brought up to date here, on demand.
  const particles::SphereStore& spheres() const {
    sync_members();
    return spheres_;
  }
  particles::SphereStore& spheres() {
    sync_members();
    return spheres_;
  }
  /// Clump constituents moved every step (they can touch something before the next build), of all.
  std::size_t active_member_count() const { return active_members_.size(); }
  const ClumpStore& clumps() const { return clumps_; }
  ClumpStore& clumps() { return clumps_; }
  const std::vector<walls::Wall>& walls() const { return walls_; }
  std::vector<walls::Wall>& walls() { return walls_; }
  const material::PairTable& pair_table() const { return table_; }
  const contact::ContactLaw& law() const { return law_; }
  std::size_t body_count() const;  ///< free spheres + clumps

  double kinetic_energy() const;             ///< [J] translational + rotational, all bodies
  double translational_kinetic_energy() const;
  /// Force and torque (about the wall's current rotation centre) the particles exert on wall w,
  /// from the last force evaluation.
  Vec3 wall_force(std::size_t w) const { return wall_force_.at(w); }
  Vec3 wall_torque(std::size_t w) const { return wall_torque_.at(w); }
  std::size_t pair_contact_count() const { return pair_contacts_; }
  std::size_t wall_contact_count() const { return wall_contacts_; }
  /// Mean number of sphere-sphere contacts per sphere, 2 C / N.
  double coordination_number() const;
  std::size_t neighbour_list_builds() const { return neighbours_.builds(); }
  const bond::BondStore& bonds() const { return bonds_; }
  std::size_t bond_count() const { return bonds_.intact_count(); }         ///< intact bonds
  std::size_t broken_bond_count() const { return bonds_.broken_count(); }

  /// The whole dynamic state (bodies, walls' poses, contact histories, neighbour list, forces)
  /// as bytes; load_state() on a Simulation built with the same table, law and walls continues
  /// the run bit for bit.
  std::vector<std::uint8_t> save_state() const;
  void load_state(const std::vector<std::uint8_t>& bytes);

 private:
  /// One step; with `fuse_next` the next step's first half kick and drift are done in this step's
  /// last pass (see run()).
  void advance(bool fuse_next);
  /// Forces for the current state, rebuilding the lists first if `moved`; with half_dt > 0 also
  /// the second half kick of a step, fused into the same pass, and with `drift_next` the next
  /// step's first half kick and drift after it (drifted_, drift_moved_ tell the next step).
  void evaluate(bool moved, double half_dt, bool drift_next = false);
  void drift_clump(std::size_t c, double dt);
  /// Puts the listed constituents of clump c at its pose, with its velocity and spin.
  template <class Members>
  void place_members(std::size_t c, const Members& members) const;
  void update_members_of(std::size_t c) const;          ///< all of c's constituents
  void update_active_members_of(std::size_t c);         ///< those moved between builds
  /// Brings every constituent of a moving clump to its clump's pose (see spheres()).
  void sync_members() const;
  /// Whether some constituent of clump c may have moved more than half the skin since the last
  /// build: |dx| + 2 sin(theta/2) rho, with theta the turn since the build and rho the clump's
  /// farthest constituent centre, bounds every constituent's travel.
  bool clump_moved_too_far(std::size_t c) const;
  /// After a build: which constituents are listed in a pair or near a wall, and the clumps' poses.
  void find_active_members();
  int team_size_for(std::size_t spheres) const;
  bool walls_moved_beyond_skin() const;
  void sort_spatially();
  void build_wall_candidates();
  std::uint64_t next_id_ = 0;

  material::PairTable table_;
  contact::ContactLaw law_;
  // Mutable: the constituents not moved every step are brought up to date by const readers.
  mutable particles::SphereStore spheres_;
  mutable bool members_stale_ = false;  // some constituent is behind its clump's pose
  ClumpStore clumps_;
  std::vector<Vec3> body_offset_;  // per sphere, in its clump's body axes (zero when free)
  std::vector<double> clump_reach_;  // per clump: the largest |body_offset_| of its constituents
  // Between builds only the active constituents (listed in a pair or with a wall candidate) are
  // moved, summed and given forces: CSR by clump, and the spheres the force pass visits (free
  // spheres and active constituents, ascending). Poses at the build bound the clumps' travel.
  std::vector<std::uint32_t> active_offsets_{0}, active_members_, force_rows_;
  std::vector<Vec3> clump_position_at_build_;
  std::vector<Quaternion> clump_orientation_at_build_;
  bool active_valid_ = false;  // the above match the current spheres, list and wall candidates
  std::vector<walls::Wall> walls_;
  std::vector<std::vector<contact::ContactHistory>> wall_history_;  // [wall][sphere]
  neighbour::VerletList neighbours_;
  bond::BondStore bonds_;
  // Walls each sphere may touch before the next rebuild (CSR by sphere), found with the skin as
  // margin; a rotating wall is listed for every sphere. Poses at the build bound the wall travel.
  // Each candidate is one element (a mesh triangle; the whole wall for an analytic one), grouped by
  // wall within a sphere's row, so a step tests only the triangles near the sphere.
  struct WallCandidate {
    std::uint32_t wall, element;
  };
  std::vector<std::uint32_t> wall_candidate_offsets_{0};
  std::vector<WallCandidate> wall_candidates_;
  std::vector<Vec3> wall_translation_at_build_;
  bool wall_candidates_valid_ = false;

  Vec3 gravity_ = Vec3(0, 0, -9.81);
  double time_step_ = 1e-6;
  double skin_ = -1.0;  // negative: 0.1 of the largest radius
  int threads_ = 1;
  double time_ = 0.0;
  std::uint64_t step_count_ = 0;
  bool forces_valid_ = false;
  bool drifted_ = false;      // the last evaluation already did this step's first half kick and drift
  bool drift_moved_ = false;  // ... and some sphere then left its skin
  bool spatial_sorting_ = false;
  ClumpContactMass clump_contact_mass_ = ClumpContactMass::body;
  /// Gives clump c's constituents their contact mass under clump_contact_mass_.
  void assign_contact_masses(std::size_t c);
  std::uint64_t builds_since_sort_ = 0;

  struct ThreadBuffer {
    std::vector<Vec3> force, torque;
    bool zeroed = false;  ///< force and torque are all zero (the last evaluation's sums cleared them)
    std::vector<Vec3> wall_force, wall_torque;
    std::size_t contacts = 0, wall_contacts = 0;
  };
  std::vector<ThreadBuffer> buffers_;
  std::vector<Vec3> wall_force_, wall_torque_;
  std::size_t pair_contacts_ = 0, wall_contacts_ = 0;
};

}  // namespace calbench::dem
