#include "dem/simulation.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <optional>
#include <ranges>
#include <span>
#include <stdexcept>

#include "dem/bytes.hpp"
#include "dem/integrate/time_step.hpp"

namespace calbench::dem {
namespace {

// Rotation of a free rigid body by the flow of H_k = L_k^2 / (2 I_k) for `dt`: a turn about body
// axis k by dt L_k / I_k; in body axes the (space-fixed) momentum turns the other way.
void rotate_about_body_axis(int k, double dt, Quaternion& q, Vec3& body_momentum, const Vec3& inertia) {
  const double angle = dt * body_momentum[k] / inertia[k];
  if (angle == 0.0) return;
  // The turn is the unit quaternion (cos(angle/2), sin(angle/2) e_k): q is multiplied by it and the
  // momentum turned back by the angle about body axis k. Both are Eigen's general formulas (the
  // quaternion product; the rotation matrix of AngleAxis(-angle, e_k) applied to a vector) with the
  // terms left out that are products with the turn's zero components: those are +-0 and leave every
  // sum unchanged, so the numbers are Eigen's to the bit, without the matrix and the 16-term product.
  // glibc's sincos is its sin and cos, bit for bit, in one argument reduction.
  const int a = (k + 1) % 3, b = (k + 2) % 3;
  double sh, ch;
  ::sincos(0.5 * angle, &sh, &ch);
  const double qw = q.w(), qk = q.coeffs()[k], qa = q.coeffs()[a], qb = q.coeffs()[b];
  q.w() = qw * ch - qk * sh;
  q.coeffs()[k] = qw * sh + ch * qk;
  q.coeffs()[a] = ch * qa + qb * sh;
  q.coeffs()[b] = ch * qb - qa * sh;
  double s, c;
  ::sincos(-angle, &s, &c);
  const double ma = body_momentum[a], mb = body_momentum[b];
  body_momentum[k] = ((1.0 - c) + c) * body_momentum[k];
  body_momentum[a] = c * ma - s * mb;
  body_momentum[b] = s * ma + c * mb;
}

double rolling_inertia_of(double mass, double radius) { return 1.4 * mass * radius * radius; }

}  // namespace

Simulation::Simulation(material::PairTable table, contact::ContactLaw law)
    : table_(std::move(table)), law_(std::move(law)) {
  table_.finalise();
}

void Simulation::set_threads(int threads) {
  if (threads < 1) throw std::invalid_argument("threads = " + std::to_string(threads) + ": expected at least 1");
  threads_ = threads;
  buffers_.clear();
}

std::size_t Simulation::add_sphere(const Vec3& position, double radius, int material, const Vec3& velocity,
                                   const Vec3& angular_velocity) {
  if (!(radius > 0)) throw std::invalid_argument("sphere radius " + std::to_string(radius) + " m must be positive");
  if (material < 0 || material >= table_.material_count())
    throw std::invalid_argument("sphere material index " + std::to_string(material) + " is not in the pair table");
  const double mass = table_.material(material).density * 4.0 / 3.0 * M_PI * radius * radius * radius;
  const auto i = spheres_.add(position, velocity, angular_velocity, radius, mass, 0.4 * mass * radius * radius,
                              material, -1, next_id_++);
  body_offset_.push_back(Vec3::Zero());
  for (auto& h : wall_history_) h.emplace_back();
  forces_valid_ = false;
  wall_candidates_valid_ = false;
  active_valid_ = false;
  return i;
}

void Simulation::set_clump_contact_mass(ClumpContactMass m) {
  clump_contact_mass_ = m;
  for (std::size_t c = 0; c < clumps_.size(); ++c) assign_contact_masses(c);
  forces_valid_ = false;
}

void Simulation::assign_contact_masses(std::size_t c) {
  const std::size_t first = clumps_.first_sphere[c], count = clumps_.sphere_count[c];
  double cubes = 0.0;
  for (std::size_t k = first; k < first + count; ++k) cubes += spheres_.radius[k] * spheres_.radius[k] * spheres_.radius[k];
  for (std::size_t k = first; k < first + count; ++k) {
    const double r = spheres_.radius[k];
    spheres_.mass[k] =
        clump_contact_mass_ == ClumpContactMass::body ? clumps_.mass[c] : clumps_.mass[c] * (r * r * r / cubes);
  }
}

std::size_t Simulation::add_clump(const clump::ClumpShape& shape, int material, const Vec3& position,
                                  const Quaternion& orientation, const Vec3& velocity, const Vec3& angular_velocity) {
  if (material < 0 || material >= table_.material_count())
    throw std::invalid_argument("clump material index " + std::to_string(material) + " is not in the pair table");
  return add_clump(shape, clump::mass_properties(shape, table_.material(material).density), material, position,
                   orientation, velocity, angular_velocity);
}

std::size_t Simulation::add_clump(const clump::ClumpShape& shape, const clump::MassProperties& properties, int material,
                                  const Vec3& position, const Quaternion& orientation, const Vec3& velocity,
                                  const Vec3& angular_velocity) {
  sync_members();  // the others' constituents first: the new clump has no spheres yet
  const std::size_t c = clumps_.size();
  // Body axes are the principal axes; the user's orientation turns the shape frame.
  const Quaternion body_to_space = (orientation * Quaternion(properties.principal_axes)).normalized();
  const Vec3 principal = properties.principal_moments;
  clumps_.position.push_back(position);
  clumps_.velocity.push_back(velocity);
  clumps_.orientation.push_back(body_to_space);
  clumps_.body_angular_momentum.push_back(principal.cwiseProduct(body_to_space.conjugate() * angular_velocity));
  clumps_.principal_inertia.push_back(principal);
  clumps_.mass.push_back(properties.mass);
  clumps_.force.push_back(Vec3::Zero());
  clumps_.torque.push_back(Vec3::Zero());
  clumps_.fixed.push_back(0);
  clumps_.first_sphere.push_back(static_cast<std::uint32_t>(spheres_.size()));
  clumps_.sphere_count.push_back(static_cast<std::uint32_t>(shape.radii.size()));
  const Mat3 to_body = properties.principal_axes.transpose();
  double reach = 0.0;
  for (std::size_t k = 0; k < shape.radii.size(); ++k) {
    const Vec3 offset = to_body * (shape.centres[k] - properties.centre);
    spheres_.add(position + body_to_space * offset, velocity, angular_velocity, shape.radii[k], properties.mass,
                 properties.principal_moments.mean(), material, static_cast<int>(c), next_id_++);
    body_offset_.push_back(offset);
    reach = std::max(reach, offset.norm());
    for (auto& h : wall_history_) h.emplace_back();
  }
  clump_reach_.push_back(reach);
  assign_contact_masses(c);
  update_members_of(c);
  forces_valid_ = false;
  wall_candidates_valid_ = false;
  active_valid_ = false;
  return c;
}

std::size_t Simulation::add_wall(const walls::Wall& wall) {
  if (wall.material < 0 || wall.material >= table_.material_count())
    throw std::invalid_argument("wall material index " + std::to_string(wall.material) + " is not in the pair table");
  walls_.push_back(wall);
  wall_history_.emplace_back(spheres_.size());
  wall_force_.push_back(Vec3::Zero());
  wall_torque_.push_back(Vec3::Zero());
  forces_valid_ = false;
  wall_candidates_valid_ = false;
  return walls_.size() - 1;
}

std::size_t Simulation::add_bond(std::size_t i, std::size_t j, const bond::BondParameters& parameters) {
  const std::size_t k = bonds_.add(static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j), parameters, spheres_);
  neighbours_.invalidate();  // the next build leaves the bonded pair out
  forces_valid_ = false;
  return k;
}

std::size_t Simulation::body_count() const {
  std::size_t free = 0;
  for (int b : spheres_.body) free += b < 0;
  return free + clumps_.size();
}

double Simulation::rayleigh_time() const {
  double smallest = INFINITY;
  for (std::size_t i = 0; i < spheres_.size(); ++i) {
    const auto& m = table_.material(spheres_.material[i]);
    smallest = std::min(smallest, integrate::rayleigh_time(spheres_.radius[i], m.density, m.shear_modulus(),
                                                           m.poisson_ratio));
  }
  return smallest;
}

int Simulation::team_size_for(std::size_t spheres) const {
  // Small systems run on one thread: a parallel region costs more than their whole step.
  return spheres >= 256 ? threads_ : 1;
}

void Simulation::fix_sphere(std::size_t i) {
  if (i >= spheres_.size()) throw std::invalid_argument("fix_sphere: no sphere " + std::to_string(i));
  if (spheres_.body[i] >= 0)
    throw std::invalid_argument("fix_sphere: sphere " + std::to_string(i) + " belongs to clump " +
                                std::to_string(spheres_.body[i]) + "; fix the clump");
  spheres_.fixed[i] = 1;
  spheres_.velocity[i] = spheres_.angular_velocity[i] = Vec3::Zero();
  neighbours_.invalidate();
  forces_valid_ = false;
}

void Simulation::fix_clump(std::size_t c) {
  if (c >= clumps_.size()) throw std::invalid_argument("fix_clump: no clump " + std::to_string(c));
  clumps_.fixed[c] = 1;
  clumps_.velocity[c] = clumps_.body_angular_momentum[c] = Vec3::Zero();
  for (std::uint32_t k = 0; k < clumps_.sphere_count[c]; ++k) {
    const std::size_t m = clumps_.first_sphere[c] + k;
    spheres_.fixed[m] = 1;
    spheres_.velocity[m] = spheres_.angular_velocity[m] = Vec3::Zero();
  }
  neighbours_.invalidate();
  forces_valid_ = false;
}

void Simulation::advance(bool fuse_next) {
  if (!forces_valid_) {
    compute_forces();
    drifted_ = false;
  }
  const double dt = time_step_, half_dt = 0.5 * dt;
  auto& s = spheres_;
  auto& c = clumps_;
  const std::size_t n = s.size();
  const bool list_valid = neighbours_.valid(n);
  bool moved = !list_valid || !active_valid_;
  if (drifted_) {
    moved = moved || drift_moved_;
  } else {
    // First half kick and drift in one pass (free spheres, then clumps with their constituents),
    // which also asks whether any sphere left its Verlet skin.
#pragma omp parallel num_threads(team_size_for(n)) reduction(|| : moved)
    {
#pragma omp for schedule(static) nowait
      for (std::size_t i = 0; i < n; ++i) {
        if (s.body[i] >= 0 || s.fixed[i]) continue;
        s.velocity[i] += half_dt * ((1.0 / s.mass[i]) * s.force[i] + gravity_);
        s.angular_velocity[i] += (half_dt / s.inertia[i]) * s.torque[i];
        s.position[i] += dt * s.velocity[i];
        moved = moved || (list_valid && neighbours_.moved_too_far(i, s.position[i]));
      }
#pragma omp for schedule(static) nowait
      for (std::size_t k = 0; k < c.size(); ++k) {
        if (c.fixed[k]) continue;
        c.velocity[k] += half_dt * (c.force[k] / c.mass[k] + gravity_);
        c.body_angular_momentum[k] += half_dt * (c.orientation[k].conjugate() * c.torque[k]);
        drift_clump(k, dt);
        if (active_valid_) {
          update_active_members_of(k);
          moved = moved || clump_moved_too_far(k);
        } else {
          update_members_of(k);
        }
      }
    }
  }
  drifted_ = false;
  if (c.size() > 0) members_stale_ = true;
  for (auto& w : walls_) w.advance(time_, dt);
  time_ += dt;
  ++step_count_;
  evaluate(moved, half_dt, fuse_next);
}

void Simulation::drift_clump(std::size_t k, double dt) {
  // Symmetric splitting of the free rotor (Dullweber, Leimkuhler, McLachlan 1997, the
  // "NO_SQUISH" family): symplectic, |L| exact, energy error bounded, correct for any inertia.
  clumps_.position[k] += dt * clumps_.velocity[k];
  Quaternion& q = clumps_.orientation[k];
  Vec3& momentum = clumps_.body_angular_momentum[k];
  const Vec3& inertia = clumps_.principal_inertia[k];
  rotate_about_body_axis(0, 0.5 * dt, q, momentum, inertia);
  rotate_about_body_axis(1, 0.5 * dt, q, momentum, inertia);
  rotate_about_body_axis(2, dt, q, momentum, inertia);
  rotate_about_body_axis(1, 0.5 * dt, q, momentum, inertia);
  rotate_about_body_axis(0, 0.5 * dt, q, momentum, inertia);
  q.normalize();
}

template <class Members>
void Simulation::place_members(std::size_t c, const Members& members) const {
  const Mat3 rotation = clumps_.orientation[c].toRotationMatrix();
  const Vec3 omega = clumps_.angular_velocity(c);
  for (const std::size_t s : members) {
    const Vec3 arm = rotation * body_offset_[s];
    spheres_.position[s] = clumps_.position[c] + arm;
    spheres_.velocity[s] = clumps_.velocity[c] + omega.cross(arm);
    spheres_.angular_velocity[s] = omega;
  }
}

void Simulation::update_members_of(std::size_t c) const {
  place_members(c, std::views::iota(std::size_t{clumps_.first_sphere[c]},
                                    std::size_t{clumps_.first_sphere[c]} + clumps_.sphere_count[c]));
}

void Simulation::update_active_members_of(std::size_t c) {
  place_members(c, std::span<const std::uint32_t>(active_members_.data() + active_offsets_[c],
                                                  active_offsets_[c + 1] - active_offsets_[c]));
}

void Simulation::sync_members() const {
  if (!members_stale_) return;
  for (std::size_t c = 0; c < clumps_.size(); ++c)
    if (!clumps_.fixed[c]) update_members_of(c);
  members_stale_ = false;
}

bool Simulation::clump_moved_too_far(std::size_t c) const {
  // For a unit quaternion |vec| = sin(theta/2), and |(R_now - R_build) p| <= 2 sin(theta/2) |p|.
  const Quaternion turn = clump_orientation_at_build_[c].conjugate() * clumps_.orientation[c];
  const double travel = (clumps_.position[c] - clump_position_at_build_[c]).norm() + 2.0 * turn.vec().norm() * clump_reach_[c];
  return travel > 0.5 * skin_;
}

void Simulation::find_active_members() {
  auto& s = spheres_;
  const std::size_t n = s.size();
  std::vector<char> active(n, 0);
  const auto& offsets = neighbours_.offsets();
  const auto& partners = neighbours_.neighbours();
  for (std::size_t i = 0; i < n; ++i) {
    if (s.body[i] < 0 || wall_candidate_offsets_[i + 1] > wall_candidate_offsets_[i]) active[i] = 1;
    if (offsets[i + 1] > offsets[i]) active[i] = 1;
    for (std::uint32_t k = offsets[i]; k < offsets[i + 1]; ++k) active[partners[k]] = 1;
  }
  force_rows_.clear();
  for (std::size_t i = 0; i < n; ++i)
    if (active[i]) {
      force_rows_.push_back(static_cast<std::uint32_t>(i));
    } else {
      // An inactive constituent gets no force until it is active again: none is left over.
      s.force[i] = s.torque[i] = Vec3::Zero();
    }
  active_offsets_.assign(1, 0);
  active_members_.clear();
  for (std::size_t c = 0; c < clumps_.size(); ++c) {
    for (std::uint32_t m = clumps_.first_sphere[c]; m < clumps_.first_sphere[c] + clumps_.sphere_count[c]; ++m)
      if (active[m]) active_members_.push_back(m);
    active_offsets_.push_back(static_cast<std::uint32_t>(active_members_.size()));
  }
  active_valid_ = true;
}

void Simulation::compute_forces() {
  sync_members();
  evaluate(!neighbours_.valid(spheres_.size()) || !active_valid_ || neighbours_.needs_rebuild(spheres_.position, threads_),
           0.0);
}

void Simulation::evaluate(bool moved, double half_dt, bool drift_next) {
  auto& s = spheres_;
  const std::size_t n = s.size();
  const std::size_t wall_count = walls_.size();
  if (n > 0 && skin_ < 0) skin_ = 0.1 * *std::max_element(s.radius.begin(), s.radius.end());
  if (moved || !wall_candidates_valid_ || walls_moved_beyond_skin()) {
    // Renumbering pays off only once positions have mixed; every few builds is enough, and it
    // saves carrying the whole list's history through a permutation at every build.
    if (spatial_sorting_ && clumps_.size() == 0 && n > 1 && builds_since_sort_++ % 8 == 0) sort_spatially();
    sync_members();
    neighbours_.build(s.position, s.radius, s.body, s.fixed, skin_, threads_,
                      bonds_.empty() ? nullptr : &bonds_.excluded_pairs(n));
    build_wall_candidates();
    find_active_members();
    clump_position_at_build_ = clumps_.position;
    clump_orientation_at_build_ = clumps_.orientation;
  }
  const int team = team_size_for(n);
  buffers_.resize(team);
  std::size_t team_size = 1;
  const auto& offsets = neighbours_.offsets();
  const auto& list = neighbours_.neighbours();
  auto& history = neighbours_.history();
  auto& pair_touching = neighbours_.touching();
  const double dt = time_step_;
  const double t_now = time_;
  const bool kick = half_dt > 0.0;
  // Only the EPSD rolling model reads the pair's rolling inertia; skip its divisions otherwise.
  const bool needs_rolling_inertia = std::holds_alternative<contact::rolling::EpsdRolling>(law_.rolling);
  const bool needs_body_arms = law_.needs_body_arms();
  const Vec3* const clump_centre = clumps_.position.data();
  auto& clumps = clumps_;
  const bool has_bonds = !bonds_.empty();
  std::size_t broken_bonds = 0;
  bool next_moved = false;
  // Per thread: its force buffer and the rows [first, last) it can have written this evaluation.
  std::vector<std::pair<std::size_t, std::size_t>> written(static_cast<std::size_t>(team));
  std::vector<Vec3*> team_force(static_cast<std::size_t>(team)), team_torque(static_cast<std::size_t>(team));

#pragma omp parallel num_threads(team) reduction(|| : next_moved)
  {
#pragma omp single nowait
    team_size = static_cast<std::size_t>(omp_get_num_threads());
    ThreadBuffer& buffer = buffers_[omp_get_thread_num()];
    // The sums below leave every buffer at zero for the next evaluation; fill only when that
    // did not happen (first use, a new sphere count, an evaluation cut short by an exception).
    if (!buffer.zeroed || buffer.force.size() != n) {
      buffer.force.assign(n, Vec3::Zero());
      buffer.torque.assign(n, Vec3::Zero());
    }
    buffer.zeroed = false;
    buffer.contacts = 0;
    buffer.wall_contacts = 0;
    Vec3* force = buffer.force.data();
    Vec3* torque = buffer.torque.data();

    // Contiguous rows of equal estimated work (VerletList::rows_for), not halves by count: a dense
    // bed under sparse rain then no longer falls to one thread. Not interleaved chunks either:
    // chunks of 64 measured 2x slower in 2-thread settling (compare.sh, N = 5000: 21 against 40
    // million particle-steps/s). The split is fixed by the list, so runs repeat bit for bit.
    const auto [first_row, last_row] = neighbours_.rows_for(omp_get_thread_num(), omp_get_num_threads());
    // Arrays and the law in locals: a store to a byte (pair_touching) may alias anything, so
    // without them every vector's data pointer is reloaded after it (callgrind: +5 % a step).
    const Vec3* const position = s.position.data();
    const Vec3* const velocity = s.velocity.data();
    const Vec3* const angular_velocity = s.angular_velocity.data();
    const double* const radius = s.radius.data();
    const double* const mass = s.mass.data();
    const char* const is_fixed = s.fixed.data();
    const int* const material_index = s.material.data();
    const int* const body_of = s.body.data();
    const std::uint32_t* const row_offsets = offsets.data();
    const std::uint32_t* const partners = list.data();
    contact::ContactHistory* const pair_history = history.data();
    std::uint8_t* const touched = pair_touching.data();
    const contact::ContactLaw law = law_;
    std::size_t contacts = 0;
    std::size_t last_written = last_row;
    for (std::size_t i = first_row; i < last_row; ++i) {
      const std::uint32_t row_begin = row_offsets[i], row_end = row_offsets[i + 1];
      // Rows without partners are common (the top of a half list, sparse rain): nothing to load.
      if (row_begin == row_end) continue;
      // Rows are sorted: the last partner is the highest sphere this row can write.
      last_written = std::max<std::size_t>(last_written, partners[row_end - 1] + 1);
      // Everything of sphere i is loaded once and its force summed locally: the compiler cannot
      // prove that writes to force[j] leave sphere i's fields alone.
      const Vec3 xi = position[i], vi = velocity[i], wi = angular_velocity[i];
      const double ri = radius[i], mi = mass[i];
      const bool fixed_i = is_fixed[i];
      const material::MixedPair* pair_row = &table_.pair(material_index[i], 0);
      Vec3 force_i = Vec3::Zero(), torque_i = Vec3::Zero();
      const std::size_t contacts_before = contacts;
      for (std::uint32_t k = row_begin; k < row_end; ++k) {
        const std::uint32_t j = partners[k];
        const Vec3 d = xi - position[j];
        const double rj = radius[j];
        const double reach = ri + rj;
        const double distance_sq = d.squaredNorm();
        if (distance_sq >= reach * reach) {
          if (touched[k]) {
            pair_history[k].clear();
            touched[k] = 0;
          }
          continue;
        }
        touched[k] = 1;
        contact::ContactHistory& h = pair_history[k];
        const double distance = std::sqrt(distance_sq);
        const Vec3 normal = d * (1.0 / distance);
        const double overlap = reach - distance;
        const double arm_i = ri - 0.5 * overlap, arm_j = rj - 0.5 * overlap;
        const Vec3 wj = angular_velocity[j];
        const Vec3 relative_velocity = vi - velocity[j] - (arm_i * wi + arm_j * wj).cross(normal);
        const double mj = mass[j];
        // A fixed body is immovable, as a wall: the pair's effective mass is the other's.
        const double effective_mass = fixed_i ? mj : is_fixed[j] ? mi : mi * mj / (mi + mj);
        double rolling_inertia = 0.0;
        if (needs_rolling_inertia) {
          const double rolling_i = rolling_inertia_of(mi, ri), rolling_j = rolling_inertia_of(mj, rj);
          rolling_inertia = fixed_i ? rolling_j : is_fixed[j] ? rolling_i : rolling_i * rolling_j / (rolling_i + rolling_j);
        }
        const double effective_radius = ri * rj / reach;
        double body_arm_i = 0.0, body_arm_j = 0.0;
        if (needs_body_arms) {
          // The contact point is xi - arm_i n; its distance from each body's centre of mass.
          const int bi = body_of[i], bj = body_of[j];
          body_arm_i = bi < 0 ? arm_i : (xi - clump_centre[bi] - arm_i * normal).norm();
          body_arm_j = bj < 0 ? arm_j : (position[j] - clump_centre[bj] + arm_j * normal).norm();
        }
        const contact::ContactInput in{overlap,
                                       std::sqrt(effective_radius * overlap),
                                       normal,
                                       relative_velocity,
                                       wi - wj,
                                       wi,
                                       wj,
                                       effective_radius,
                                       effective_mass,
                                       ri,
                                       rj,
                                       body_arm_i,
                                       body_arm_j,
                                       rolling_inertia,
                                       dt,
                                       pair_row + material_index[j]};
        const contact::ContactOutput out = law.evaluate(in, h);
        const Vec3 f = out.normal_force * normal + out.tangential_force;
        const Vec3 normal_cross_tangential = normal.cross(out.tangential_force);
        force_i += f;
        force[j] -= f;
        torque_i += out.rolling_torque_i - arm_i * normal_cross_tangential;
        torque[j] += out.rolling_torque_j - arm_j * normal_cross_tangential;
        ++contacts;
      }
      // A row without a contact adds +0.0, which changes no sum: skip the buffer's read and write.
      if (contacts != contacts_before) {
        force[i] += force_i;
        torque[i] += torque_i;
      }
    }
    buffer.contacts = contacts;
    // The bonds below write anywhere in thread 0's buffer.
    written[omp_get_thread_num()] = {omp_get_thread_num() == 0 ? 0 : first_row, has_bonds && omp_get_thread_num() == 0 ? n : last_written};
    team_force[omp_get_thread_num()] = force;
    team_torque[omp_get_thread_num()] = torque;
#pragma omp barrier

    // Bonds (serial: a stalk has a few thousand) into thread 0's buffer, after every pair force and
    // before the sums and the kick; `single` ends with a barrier.
    if (has_bonds) {
#pragma omp single
      broken_bonds = bonds_.add_forces(s, buffers_[0].force.data(), buffers_[0].torque.data(), dt);
    }

    // Sum the threads' forces, add the walls', and (in a step) give free spheres their second half
    // kick at once, while their data is in cache. Arrays in locals as in the pair loop (this pass
    // took ~250 instructions a sphere through the members, callgrind, N = 50,000 rain). Buffer b
    // is read only over the rows its thread can have written (see `written`): elsewhere it holds
    // +0.0, and leaving out a +0.0 keeps the sum's bits (a sum started at +0.0 is never -0.0).
    Vec3* const sphere_force = s.force.data();
    Vec3* const sphere_torque = s.torque.data();
    Vec3* const sphere_position = s.position.data();
    Vec3* const sphere_velocity = s.velocity.data();
    Vec3* const sphere_angular_velocity = s.angular_velocity.data();
    const double* const sphere_mass = s.mass.data();
    const double* const sphere_inertia = s.inertia.data();
    const double* const sphere_radius = s.radius.data();
    const int* const sphere_body = s.body.data();
    const char* const sphere_fixed = s.fixed.data();
    const std::uint32_t* const wall_offsets = wall_candidate_offsets_.data();
    const Vec3 gravity = gravity_;
    // Wall loads and counts in this thread's own memory until the end of the pass: the buffers'
    // small wall arrays of two threads can share a cache line, which every wall contact would
    // then pass back and forth between the cores.
    std::vector<Vec3> wall_force(wall_count, Vec3::Zero()), wall_torque(wall_count, Vec3::Zero());
    std::size_t wall_contacts = 0;
    // The team's buffers, in locals after the barrier (`team_size` and the vectors are shared and
    // would be reloaded for every sphere: 61 instructions a sphere on 2 threads, callgrind).
    const std::size_t buffer_count = team_size;
    Vec3* const* const buffer_force = team_force.data();
    Vec3* const* const buffer_torque = team_torque.data();
    const std::pair<std::size_t, std::size_t>* const buffer_rows = written.data();
    // Free spheres and the clumps' active constituents: the others have no contact and no wall.
    const std::uint32_t* const rows = force_rows_.data();
    const std::size_t row_count = force_rows_.size();
#pragma omp for schedule(static) nowait
    for (std::size_t r = 0; r < row_count; ++r) {
      const std::size_t i = rows[r];
      Vec3 f = Vec3::Zero(), tq = Vec3::Zero();
      if (buffer_count == 1) {
        // One thread: its buffer is the whole sum (rows it did not write hold +0.0, and +0.0 + x
        // is x to the bit, so taking it as is gives the sum's numbers without its tests).
        f = buffer_force[0][i];
        tq = buffer_torque[0][i];
        buffer_force[0][i] = buffer_torque[0][i] = Vec3::Zero();
      } else {
        for (std::size_t b = 0; b < buffer_count; ++b) {
          if (i < buffer_rows[b].first || i >= buffer_rows[b].second) continue;
          f += buffer_force[b][i];
          tq += buffer_torque[b][i];
          buffer_force[b][i] = buffer_torque[b][i] = Vec3::Zero();
        }
      }
      const double ri = sphere_radius[i];
      const bool fixed_i = sphere_fixed[i];
      const std::uint32_t row_end = wall_offsets[i + 1];
      for (std::uint32_t k = wall_offsets[i]; k < row_end && !fixed_i;) {
        const std::uint32_t w = wall_candidates_[k].wall;
        const walls::Wall& wall = walls_[w];
        contact::ContactHistory& h = wall_history_[w][i];
        // One contact per wall: for a mesh the deepest of the nearby triangles, so a sphere over a
        // shared edge is not pushed twice and the wall's one history is advanced once per step.
        std::optional<walls::WallContact> deepest;
        for (; k < row_end && wall_candidates_[k].wall == w; ++k) {
          const auto c = walls::closest_contact(wall, static_cast<int>(wall_candidates_[k].element), s.position[i], ri);
          if (c && (!deepest || c->overlap > deepest->overlap)) deepest = c;
        }
        const bool touching = deepest.has_value();
        if (touching) {
          const auto& c = deepest;
          const double arm = ri - c->overlap;
          const Vec3 relative_velocity =
              s.velocity[i] - arm * s.angular_velocity[i].cross(c->normal) - wall.velocity_at(c->point, t_now);
          const int body = sphere_body[i];
          const double body_arm =
              !needs_body_arms ? 0.0 : body < 0 ? arm : (s.position[i] - clump_centre[body] - arm * c->normal).norm();
          const Vec3 wall_spin = wall.angular_velocity(t_now);
          const contact::ContactInput in{c->overlap,
                                         std::sqrt(ri * c->overlap),
                                         c->normal,
                                         relative_velocity,
                                         s.angular_velocity[i] - wall_spin,
                                         s.angular_velocity[i],
                                         wall_spin,
                                         ri,
                                         s.mass[i],
                                         ri,
                                         0.0,
                                         body_arm,
                                         0.0,
                                         rolling_inertia_of(s.mass[i], ri),
                                         dt,
                                         &table_.pair(s.material[i], wall.material)};
          const contact::ContactOutput out = law_.evaluate(in, h);
          const Vec3 fw = out.normal_force * c->normal + out.tangential_force;
          f += fw;
          tq += out.rolling_torque_i - arm * c->normal.cross(out.tangential_force);
          wall_force[w] -= fw;
          wall_torque[w] += (c->point - wall.motion.rotation_centre - wall.translation).cross(-fw) +
                            out.rolling_torque_j;
          ++wall_contacts;
        }
        if (!touching) h.clear();
      }
      // Within run() the next step's first kick is done here and nothing reads the stored total
      // before the next evaluation rewrites it, so only the last step of a run() (and a clump's
      // constituents, summed below) store it: one write of 48 bytes a sphere a step fewer.
      if (!(kick && drift_next) || sphere_body[i] >= 0) {
        sphere_force[i] = f;
        sphere_torque[i] = tq;
      }
      if (kick && sphere_body[i] < 0 && !fixed_i) {
        const Vec3 dv = half_dt * ((1.0 / sphere_mass[i]) * f + gravity), dw = (half_dt / sphere_inertia[i]) * tq;
        Vec3 v = sphere_velocity[i] + dv, w = sphere_angular_velocity[i] + dw;
        if (drift_next) {  // advance()'s first pass, for the next step
          v += dv;
          w += dw;
          const Vec3 x = sphere_position[i] + dt * v;
          sphere_position[i] = x;
          next_moved = next_moved || neighbours_.moved_too_far(i, x);
        }
        sphere_velocity[i] = v;
        sphere_angular_velocity[i] = w;
      }
    }
    buffer.wall_force = std::move(wall_force);
    buffer.wall_torque = std::move(wall_torque);
    buffer.wall_contacts = wall_contacts;

    // Clumps: total force and torque about the centre from their constituents, then their kick.
    // (Every thread sees the same clump count, so all or none meet at the barrier.)
    if (clumps.size() > 0) {
#pragma omp barrier
#pragma omp for schedule(static) nowait
    for (std::size_t c = 0; c < clumps.size(); ++c) {
      Vec3 f = Vec3::Zero(), tq = Vec3::Zero();
      // Only active constituents carry a force (the others' +0.0 would change no bit of the sums).
      for (std::uint32_t k = active_offsets_[c]; k < active_offsets_[c + 1]; ++k) {
        const std::size_t m = active_members_[k];
        f += s.force[m];
        tq += s.torque[m] + (s.position[m] - clumps.position[c]).cross(s.force[m]);
      }
      clumps.force[c] = f;
      clumps.torque[c] = tq;
      if (kick && !clumps.fixed[c]) {
        clumps.velocity[c] += half_dt * (f / clumps.mass[c] + gravity_);
        clumps.body_angular_momentum[c] += half_dt * (clumps.orientation[c].conjugate() * tq);
        if (drift_next) {  // advance()'s first pass; the members' velocities at the step are never read
          clumps.velocity[c] += half_dt * (f / clumps.mass[c] + gravity_);
          clumps.body_angular_momentum[c] += half_dt * (clumps.orientation[c].conjugate() * tq);
          drift_clump(c, dt);
          update_active_members_of(c);
          next_moved = next_moved || clump_moved_too_far(c);
        } else {
          update_active_members_of(c);
        }
      }
    }
    }
  }

  for (std::size_t t = 0; t < team_size; ++t) buffers_[t].zeroed = true;
  if (kick && clumps_.size() > 0) members_stale_ = true;  // clumps kicked (and drifted): see spheres()
  pair_contacts_ = wall_contacts_ = 0;
  for (std::size_t w = 0; w < wall_count; ++w) wall_force_[w] = wall_torque_[w] = Vec3::Zero();
  for (std::size_t t = 0; t < team_size; ++t) {
    const ThreadBuffer& b = buffers_[t];
    pair_contacts_ += b.contacts;
    wall_contacts_ += b.wall_contacts;
    for (std::size_t w = 0; w < wall_count; ++w) {
      wall_force_[w] += b.wall_force[w];
      wall_torque_[w] += b.wall_torque[w];
    }
  }
  // A bond that breaks leaves its pair to the contact law from the next step on.
  if (broken_bonds > 0) neighbours_.invalidate();
  forces_valid_ = true;
  drifted_ = drift_next && kick;
  drift_moved_ = next_moved;
}

void Simulation::sort_spatially() {
  // Morton (z-order) keys of cells of one diameter: neighbours in space become neighbours in
  // memory, at the cost of an O(N log N) sort per list build.
  auto& s = spheres_;
  const std::size_t n = s.size();
  Vec3 lo = s.position[0];
  for (const auto& x : s.position) lo = lo.cwiseMin(x);
  const double cell = 2.0 * *std::max_element(s.radius.begin(), s.radius.end());
  auto spread = [](std::uint64_t v) {  // 21 bits -> every third bit
    v &= 0x1FFFFF;
    v = (v | v << 32) & 0x1F00000000FFFFULL;
    v = (v | v << 16) & 0x1F0000FF0000FFULL;
    v = (v | v << 8) & 0x100F00F00F00F00FULL;
    v = (v | v << 4) & 0x10C30C30C30C30C3ULL;
    v = (v | v << 2) & 0x1249249249249249ULL;
    return v;
  };
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keys(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Array3d c = ((s.position[i] - lo) / cell).array().floor();
    keys[i] = {spread(static_cast<std::uint64_t>(c.x())) | spread(static_cast<std::uint64_t>(c.y())) << 1 |
                   spread(static_cast<std::uint64_t>(c.z())) << 2,
               static_cast<std::uint32_t>(i)};
  }
  std::sort(keys.begin(), keys.end());
  std::vector<std::uint32_t> old_to_new(n);
  bool identity = true;
  for (std::size_t k = 0; k < n; ++k) {
    old_to_new[keys[k].second] = static_cast<std::uint32_t>(k);
    identity = identity && keys[k].second == k;
  }
  if (identity) return;
  s.permute(old_to_new);
  std::vector<Vec3> offsets(n);
  for (std::size_t i = 0; i < n; ++i) offsets[old_to_new[i]] = body_offset_[i];
  body_offset_ = std::move(offsets);
  for (auto& h : wall_history_) {
    std::vector<contact::ContactHistory> moved(n);
    for (std::size_t i = 0; i < n; ++i) moved[old_to_new[i]] = h[i];
    h = std::move(moved);
  }
  neighbours_.permute(old_to_new);
  bonds_.permute(old_to_new);
}

bool Simulation::walls_moved_beyond_skin() const {
  for (std::size_t w = 0; w < walls_.size(); ++w)
    if ((walls_[w].translation - wall_translation_at_build_[w]).squaredNorm() > 0.25 * skin_ * skin_) return true;
  return false;
}

void Simulation::build_wall_candidates() {
  const auto& s = spheres_;
  const std::size_t n = s.size();
  wall_translation_at_build_.resize(walls_.size());
  for (std::size_t w = 0; w < walls_.size(); ++w) wall_translation_at_build_[w] = walls_[w].translation;
  // A sphere moves at most skin/2 and a translating wall at most skin/2 before the next build,
  // so a margin of one skin finds every contact; rotation has no such bound, so rotating walls
  // (and walls that will start rotating) are checked against every sphere.
  std::vector<char> always(walls_.size());
  for (std::size_t w = 0; w < walls_.size(); ++w) always[w] = !walls_[w].motion.angular_velocity.isZero(0.0);
  // Each thread lists a contiguous block of spheres into its own buffer (no allocation per
  // sphere), then the blocks are joined in order: the same list whatever the thread count.
  const int team = n > 4096 ? threads_ : 1;
  std::vector<std::vector<WallCandidate>> local(static_cast<std::size_t>(team));
  wall_candidate_offsets_.assign(n + 1, 0);
#pragma omp parallel num_threads(team)
  {
    const std::size_t t = static_cast<std::size_t>(omp_get_thread_num()), parts = local.size();
    auto& rows = local[t];
    for (std::size_t i = n * t / parts; i < n * (t + 1) / parts; ++i) {
      const std::size_t row_start = rows.size();
      for (std::size_t w = 0; w < walls_.size() && !s.fixed[i]; ++w) {  // a fixed body feels no walls
        bool near = false;
        for (int e = 0, m = walls::element_count(walls_[w]); e < m; ++e)
          if (always[w] || walls::closest_contact(walls_[w], e, s.position[i], s.radius[i], skin_)) {
            rows.push_back({static_cast<std::uint32_t>(w), static_cast<std::uint32_t>(e)});
            near = true;
          }
        // A wall no longer near a sphere forgets their contact, so it starts afresh if they meet again.
        if (!near) wall_history_[w][i].clear();
      }
      if (s.fixed[i])
        for (auto& h : wall_history_) h[i].clear();
      wall_candidate_offsets_[i + 1] = static_cast<std::uint32_t>(rows.size() - row_start);
    }
  }
  std::partial_sum(wall_candidate_offsets_.begin(), wall_candidate_offsets_.end(), wall_candidate_offsets_.begin());
  wall_candidates_.clear();
  wall_candidates_.reserve(wall_candidate_offsets_[n]);
  for (const auto& rows : local) wall_candidates_.insert(wall_candidates_.end(), rows.begin(), rows.end());
  wall_candidates_valid_ = true;
}

double Simulation::translational_kinetic_energy() const {
  double energy = 0.0;
  for (std::size_t i = 0; i < spheres_.size(); ++i)
    if (spheres_.body[i] < 0) energy += 0.5 * spheres_.mass[i] * spheres_.velocity[i].squaredNorm();
  for (std::size_t c = 0; c < clumps_.size(); ++c) energy += 0.5 * clumps_.mass[c] * clumps_.velocity[c].squaredNorm();
  return energy;
}

double Simulation::kinetic_energy() const {
  double energy = translational_kinetic_energy();
  for (std::size_t i = 0; i < spheres_.size(); ++i)
    if (spheres_.body[i] < 0) energy += 0.5 * spheres_.inertia[i] * spheres_.angular_velocity[i].squaredNorm();
  for (std::size_t c = 0; c < clumps_.size(); ++c)
    energy += 0.5 * clumps_.body_angular_momentum[c].cwiseAbs2().cwiseQuotient(clumps_.principal_inertia[c]).sum();
  return energy;
}

double Simulation::coordination_number() const {
  return spheres_.size() == 0 ? 0.0 : 2.0 * static_cast<double>(pair_contacts_) / static_cast<double>(spheres_.size());
}

std::size_t Simulation::remove_outside(const Box& box) {
  const std::size_t n = spheres_.size();
  std::vector<char> keep(n, 1);
  std::vector<char> keep_clump(clumps_.size(), 1);
  std::size_t removed = 0;
  sync_members();
  for (std::size_t c = 0; c < clumps_.size(); ++c)
    if (!box.contains(clumps_.position[c])) {
      keep_clump[c] = 0;
      ++removed;
    }
  for (std::size_t i = 0; i < n; ++i) {
    const int b = spheres_.body[i];
    keep[i] = b >= 0 ? keep_clump[b] : box.contains(spheres_.position[i]);
    if (b < 0 && !keep[i]) ++removed;
  }
  if (removed == 0) return 0;
  std::vector<long> clump_map(clumps_.size(), -1);
  ClumpStore kept;
  std::vector<double> kept_reach;
  for (std::size_t c = 0; c < clumps_.size(); ++c) {
    if (!keep_clump[c]) continue;
    clump_map[c] = static_cast<long>(kept.size());
    kept.position.push_back(clumps_.position[c]);
    kept.velocity.push_back(clumps_.velocity[c]);
    kept.orientation.push_back(clumps_.orientation[c]);
    kept.body_angular_momentum.push_back(clumps_.body_angular_momentum[c]);
    kept.principal_inertia.push_back(clumps_.principal_inertia[c]);
    kept.mass.push_back(clumps_.mass[c]);
    kept.force.push_back(clumps_.force[c]);
    kept.torque.push_back(clumps_.torque[c]);
    kept.fixed.push_back(clumps_.fixed[c]);
    kept.first_sphere.push_back(clumps_.first_sphere[c]);
    kept.sphere_count.push_back(clumps_.sphere_count[c]);
    kept_reach.push_back(clump_reach_[c]);
  }
  clump_reach_ = std::move(kept_reach);
  active_valid_ = false;
  const std::vector<long> map = spheres_.compact(keep);
  for (auto& b : spheres_.body) b = b >= 0 ? static_cast<int>(clump_map[b]) : -1;
  for (auto& first : kept.first_sphere) first = static_cast<std::uint32_t>(map[first]);
  clumps_ = std::move(kept);
  std::vector<Vec3> offsets(spheres_.size());
  for (std::size_t i = 0; i < n; ++i)
    if (map[i] >= 0) offsets[map[i]] = body_offset_[i];
  body_offset_ = std::move(offsets);
  for (auto& h : wall_history_) {
    std::vector<contact::ContactHistory> kept_history(spheres_.size());
    for (std::size_t i = 0; i < n; ++i)
      if (map[i] >= 0) kept_history[map[i]] = h[i];
    h = std::move(kept_history);
  }
  neighbours_.remap(map);
  bonds_.remap(map);
  neighbours_.invalidate();  // rebuild (and the wall candidates with it) on the next evaluation
  forces_valid_ = false;
  return removed;
}

std::vector<std::uint8_t> Simulation::save_state() const {
  sync_members();
  ByteWriter out;
  out.put<std::uint32_t>(0x44454D34);  // "DEM4": the clumps' poses at the last build
  out.put(time_);
  out.put(step_count_);
  out.put(next_id_);
  out.put(skin_);
  out.put(forces_valid_);
  out.put(spatial_sorting_);
  const auto& s = spheres_;
  out.put_vector(s.position);
  out.put_vector(s.velocity);
  out.put_vector(s.angular_velocity);
  out.put_vector(s.force);
  out.put_vector(s.torque);
  out.put_vector(s.radius);
  out.put_vector(s.mass);
  out.put_vector(s.inertia);
  out.put_vector(s.material);
  out.put_vector(s.body);
  out.put_vector(s.id);
  out.put_vector(s.fixed);
  out.put_vector(body_offset_);
  const auto& c = clumps_;
  out.put_vector(c.position);
  out.put_vector(c.velocity);
  out.put_vector(c.orientation);
  out.put_vector(c.body_angular_momentum);
  out.put_vector(c.principal_inertia);
  out.put_vector(c.mass);
  out.put_vector(c.force);
  out.put_vector(c.torque);
  out.put_vector(c.first_sphere);
  out.put_vector(c.sphere_count);
  out.put_vector(c.fixed);
  out.put(builds_since_sort_);
  out.put<std::uint64_t>(walls_.size());
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    out.put(walls_[w].translation);
    out.put(walls_[w].rotation);
    out.put_vector(wall_history_[w]);
  }
  out.put_vector(wall_force_);
  out.put_vector(wall_torque_);
  out.put(pair_contacts_);
  out.put(wall_contacts_);
  bonds_.save(out);
  neighbours_.save(out);
  out.put_vector(wall_candidate_offsets_);
  out.put_vector(wall_candidates_);
  out.put_vector(wall_translation_at_build_);
  out.put(wall_candidates_valid_);
  out.put_vector(clump_position_at_build_);
  out.put_vector(clump_orientation_at_build_);
  return out.take();
}

void Simulation::load_state(const std::vector<std::uint8_t>& bytes) {
  ByteReader in(bytes);
  if (in.get<std::uint32_t>() != 0x44454D34)
    throw std::invalid_argument("checkpoint: not a calbench DEM state (or one written by an older version)");
  time_ = in.get<double>();
  step_count_ = in.get<std::uint64_t>();
  next_id_ = in.get<std::uint64_t>();
  skin_ = in.get<double>();
  forces_valid_ = in.get<bool>();
  spatial_sorting_ = in.get<bool>();
  auto& s = spheres_;
  s.position = in.get_vector<Vec3>();
  s.velocity = in.get_vector<Vec3>();
  s.angular_velocity = in.get_vector<Vec3>();
  s.force = in.get_vector<Vec3>();
  s.torque = in.get_vector<Vec3>();
  s.radius = in.get_vector<double>();
  s.mass = in.get_vector<double>();
  s.inertia = in.get_vector<double>();
  s.material = in.get_vector<int>();
  s.body = in.get_vector<int>();
  s.id = in.get_vector<std::uint64_t>();
  s.fixed = in.get_vector<char>();
  body_offset_ = in.get_vector<Vec3>();
  auto& c = clumps_;
  c.position = in.get_vector<Vec3>();
  c.velocity = in.get_vector<Vec3>();
  c.orientation = in.get_vector<Quaternion>();
  c.body_angular_momentum = in.get_vector<Vec3>();
  c.principal_inertia = in.get_vector<Vec3>();
  c.mass = in.get_vector<double>();
  c.force = in.get_vector<Vec3>();
  c.torque = in.get_vector<Vec3>();
  c.first_sphere = in.get_vector<std::uint32_t>();
  c.sphere_count = in.get_vector<std::uint32_t>();
  c.fixed = in.get_vector<char>();
  builds_since_sort_ = in.get<std::uint64_t>();
  const auto wall_count = in.get<std::uint64_t>();
  if (wall_count != walls_.size())
    throw std::invalid_argument("checkpoint: the state has " + std::to_string(wall_count) +
                                " walls but this simulation has " + std::to_string(walls_.size()));
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    walls_[w].translation = in.get<Vec3>();
    walls_[w].rotation = in.get<Quaternion>();
    wall_history_[w] = in.get_vector<contact::ContactHistory>();
  }
  wall_force_ = in.get_vector<Vec3>();
  wall_torque_ = in.get_vector<Vec3>();
  pair_contacts_ = in.get<std::size_t>();
  wall_contacts_ = in.get<std::size_t>();
  bonds_.load(in);
  neighbours_.load(in);
  neighbours_.weigh_rows(s.radius);
  wall_candidate_offsets_ = in.get_vector<std::uint32_t>();
  wall_candidates_ = in.get_vector<WallCandidate>();
  wall_translation_at_build_ = in.get_vector<Vec3>();
  wall_candidates_valid_ = in.get<bool>();
  clump_position_at_build_ = in.get_vector<Vec3>();
  clump_orientation_at_build_ = in.get_vector<Quaternion>();
  if (!in.done()) throw std::invalid_argument("checkpoint: trailing bytes after the state");
  members_stale_ = false;  // the state holds every constituent where its clump puts it
  clump_reach_.assign(clumps_.size(), 0.0);
  for (std::size_t k = 0; k < clumps_.size(); ++k)
    for (std::uint32_t m = clumps_.first_sphere[k]; m < clumps_.first_sphere[k] + clumps_.sphere_count[k]; ++m)
      clump_reach_[k] = std::max(clump_reach_[k], body_offset_[m].norm());
  active_valid_ = false;
  if (neighbours_.valid(s.size()) && wall_candidates_valid_ && clump_position_at_build_.size() == clumps_.size())
    find_active_members();
}

}  // namespace calbench::dem
