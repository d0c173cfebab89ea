#include "dem/bond/bond_store.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>
#include <stdexcept>
#include <string>

namespace calbench::dem::bond {
namespace {

// The bond point divides the centre line in the ratio of the radii, so it stays between the
// centres however much the spheres overlap (the stalk's spheres overlap by up to their radius,
// where r - overlap / 2 would put it behind a centre), and the two arms add up to the distance,
// so a rigid motion of the pair loads nothing.
double arm_of_first(double distance, double r_i, double r_j) { return distance * r_i / (r_i + r_j); }

std::uint64_t pair_key(std::uint32_t i, std::uint32_t j) {
  return static_cast<std::uint64_t>(std::min(i, j)) << 32 | std::max(i, j);
}

}  // namespace

std::size_t BondStore::add(std::uint32_t i, std::uint32_t j, const BondParameters& parameters,
                           const particles::SphereStore& s) {
  const std::string where = "bond " + std::to_string(i) + "-" + std::to_string(j);
  if (i == j) throw std::invalid_argument(where + ": a sphere cannot be bonded to itself");
  if (i >= s.size() || j >= s.size())
    throw std::invalid_argument(where + ": sphere index out of range (there are " + std::to_string(s.size()) +
                                " spheres)");
  if (s.body[i] >= 0 || s.body[j] >= 0)
    throw std::invalid_argument(where + ": only free spheres can be bonded (one is a clump member)");
  parameters.validate(where);
  if (!keys_valid_) {
    keys_.clear();
    for (std::size_t k = 0; k < size(); ++k)
      if (intact_[k]) keys_.insert(pair_key(first_[k], second_[k]));
    keys_valid_ = true;
  }
  if (keys_.count(pair_key(i, j))) throw std::invalid_argument(where + ": the pair is already bonded");
  const Vec3 d = s.position[i] - s.position[j];
  const double distance = d.norm();
  if (!(distance > 0.0)) throw std::invalid_argument(where + ": the sphere centres coincide");

  std::size_t p = 0;
  while (p < parameter_sets_.size() &&
         std::memcmp(&parameter_sets_[p], &parameters, sizeof(BondParameters)) != 0)
    ++p;
  if (p == parameter_sets_.size()) parameter_sets_.push_back(parameters);
  first_.push_back(i);
  second_.push_back(j);
  parameter_index_.push_back(static_cast<std::uint32_t>(p));
  radius_.push_back(parameters.radius_multiplier * std::min(s.radius[i], s.radius[j]));
  rest_length_.push_back(distance);
  length_.push_back(distance);
  axis_.push_back(d / distance);
  normal_force_.push_back(0.0);
  shear_force_.push_back(Vec3::Zero());
  twisting_moment_.push_back(0.0);
  bending_moment_.push_back(Vec3::Zero());
  intact_.push_back(1);
  keys_.insert(pair_key(i, j));
  excluded_valid_ = false;
  return size() - 1;
}

BondState BondStore::state(std::size_t k) const {
  const BondSection section = bond_section(radius_[k]);
  const double bending = bending_moment_[k].norm(), shear = shear_force_[k].norm();
  return {first_[k],
          second_[k],
          intact_[k] != 0,
          normal_force_[k],
          shear_force_[k],
          twisting_moment_[k],
          bending_moment_[k],
          max_tensile_stress(normal_force_[k], bending, section),
          max_shear_stress(shear, twisting_moment_[k], section),
          length_[k],
          rest_length_[k]};
}

std::size_t BondStore::add_forces(const particles::SphereStore& s, Vec3* force_out, Vec3* torque_out, double dt) {
  std::size_t broken_now = 0;
  for (std::size_t k = 0; k < size(); ++k) {
    if (!intact_[k]) continue;
    const std::uint32_t i = first_[k], j = second_[k];
    const BondParameters& p = parameter_sets_[parameter_index_[k]];
    const BondSection section = bond_section(radius_[k]);
    const Vec3 d = s.position[i] - s.position[j];
    const double distance = d.norm();
    const Vec3 n = d / distance;
    const double ri = s.radius[i], rj = s.radius[j];
    const double arm_i = arm_of_first(distance, ri, rj), arm_j = distance - arm_i;
    const Vec3 wi = s.angular_velocity[i], wj = s.angular_velocity[j];
    // Velocities are the half-step ones of velocity Verlet, so v dt is this step's displacement.
    const Vec3 relative_velocity = s.velocity[i] - s.velocity[j] - (arm_i * wi + arm_j * wj).cross(n);
    const double vn = relative_velocity.dot(n);
    const Vec3 vs = relative_velocity - vn * n;
    const Vec3 relative_spin = wi - wj;
    const double wn = relative_spin.dot(n);
    const Vec3 ws = relative_spin - wn * n;

    // The shear force and bending moment live in the bond's cross-section: turn them with the
    // axis (from last step's to this one) and about it by the pair's mean spin, then drop the
    // rounding that leaves the plane [PotyondyCundall2004, sec. 2.2; PFC's contact rotation].
    const Quaternion turn = Quaternion(Eigen::AngleAxisd(0.5 * (wi + wj).dot(n) * dt, n)) *
                            Quaternion::FromTwoVectors(axis_[k], n);
    Vec3 shear = turn * shear_force_[k];
    Vec3 bending = turn * bending_moment_[k];
    shear -= shear.dot(n) * n;
    bending -= bending.dot(n) * n;

    const double kn_area = p.normal_stiffness * section.area, ks_area = p.shear_stiffness * section.area;
    // The normal force in total form: it is the incremental sum of -k_n A dU_n with the exact
    // increments dU_n = change of centre distance, and cannot drift.
    const double normal = -kn_area * (distance - rest_length_[k]);
    shear -= (ks_area * dt) * vs;
    const double twisting = twisting_moment_[k] - p.shear_stiffness * section.polar_inertia * wn * dt;
    bending -= (p.normal_stiffness * section.bending_inertia * dt) * ws;

    const double sigma = max_tensile_stress(normal, bending.norm(), section);
    const double tau = max_shear_stress(shear.norm(), twisting, section);
    if (sigma > p.critical_normal_stress || tau > p.critical_shear_stress) {
      intact_[k] = 0;
      ++broken_;
      ++broken_now;
      normal_force_[k] = twisting_moment_[k] = 0.0;
      shear_force_[k] = bending_moment_[k] = Vec3::Zero();
      continue;
    }
    normal_force_[k] = normal;
    shear_force_[k] = shear;
    twisting_moment_[k] = twisting;
    bending_moment_[k] = bending;
    axis_[k] = n;
    length_[k] = distance;

    Vec3 force = normal * n + shear;
    Vec3 moment = twisting * n + bending;
    if (p.damping_ratio > 0.0) {
      const double mi = s.mass[i], mj = s.mass[j], ii = s.inertia[i], ij = s.inertia[j];
      const double mass = mi * mj / (mi + mj), inertia = ii * ij / (ii + ij);
      const double z = p.damping_ratio;
      force -= bond_damping_coefficient(z, kn_area, mass) * vn * n + bond_damping_coefficient(z, ks_area, mass) * vs;
      moment -= bond_damping_coefficient(z, p.shear_stiffness * section.polar_inertia, inertia) * wn * n +
                bond_damping_coefficient(z, p.normal_stiffness * section.bending_inertia, inertia) * ws;
    }
    const Vec3 n_cross_force = n.cross(force);
    force_out[i] += force;
    force_out[j] -= force;
    torque_out[i] += moment - arm_i * n_cross_force;
    torque_out[j] -= moment + arm_j * n_cross_force;
  }
  if (broken_now > 0) excluded_valid_ = keys_valid_ = false;
  return broken_now;
}

const neighbour::ExcludedPairs& BondStore::excluded_pairs(std::size_t sphere_count) {
  if (excluded_valid_ && excluded_.offsets.size() == sphere_count + 1) return excluded_;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
  for (std::size_t k = 0; k < size(); ++k)
    if (intact_[k]) pairs.emplace_back(std::min(first_[k], second_[k]), std::max(first_[k], second_[k]));
  std::sort(pairs.begin(), pairs.end());
  excluded_.offsets.assign(sphere_count + 1, 0);
  excluded_.partners.resize(pairs.size());
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    ++excluded_.offsets[pairs[k].first + 1];
    excluded_.partners[k] = pairs[k].second;
  }
  std::partial_sum(excluded_.offsets.begin(), excluded_.offsets.end(), excluded_.offsets.begin());
  excluded_valid_ = true;
  return excluded_;
}

double BondStore::row_sum_bound(const particles::SphereStore& s, bool damping) const {
  // Row sums of |M^-1/2 K M^-1/2| (or of the dampers' C) per sphere and kind of motion. Each bond
  // couples the translation and rotation of both spheres: its axial and shear springs act at the
  // bond point, whose arms turn the spheres, and its twisting and bending springs turn them.
  const std::size_t n = s.size();
  std::vector<double> translation(n, 0.0), rotation(n, 0.0);
  for (std::size_t k = 0; k < size(); ++k) {
    if (!intact_[k]) continue;
    const std::uint32_t i = first_[k], j = second_[k];
    const BondParameters& p = parameter_sets_[parameter_index_[k]];
    if (damping && p.damping_ratio == 0.0) continue;
    const BondSection section = bond_section(radius_[k]);
    const double arm_i = arm_of_first(length_[k], s.radius[i], s.radius[j]), arm_j = length_[k] - arm_i;
    double axial = p.normal_stiffness * section.area, shear = p.shear_stiffness * section.area;
    double turn = std::max(p.normal_stiffness * section.bending_inertia, p.shear_stiffness * section.polar_inertia);
    if (damping) {
      const double mass = s.mass[i] * s.mass[j] / (s.mass[i] + s.mass[j]);
      const double inertia = s.inertia[i] * s.inertia[j] / (s.inertia[i] + s.inertia[j]);
      axial = bond_damping_coefficient(p.damping_ratio, axial, mass);
      shear = bond_damping_coefficient(p.damping_ratio, shear, mass);
      turn = bond_damping_coefficient(p.damping_ratio, turn, inertia);
    }
    const double spring = std::max(axial, shear);
    const double arm[2] = {arm_i, arm_j};
    const std::uint32_t sphere[2] = {i, j};
    for (int a = 0; a < 2; ++a) {
      const std::uint32_t me = sphere[a], other = sphere[1 - a];
      const double m = s.mass[me], mo = s.mass[other], in = s.inertia[me], io = s.inertia[other];
      translation[me] += spring * (1.0 / m + 1.0 / std::sqrt(m * mo)) +
                         shear * (arm[a] / std::sqrt(m * in) + arm[1 - a] / std::sqrt(m * io));
      rotation[me] += (turn + shear * arm[a] * arm[a]) / in + (turn + shear * arm[a] * arm[1 - a]) / std::sqrt(in * io) +
                      shear * arm[a] * (1.0 / std::sqrt(in * m) + 1.0 / std::sqrt(in * mo));
    }
  }
  double highest = 0.0;
  for (std::size_t i = 0; i < n; ++i) highest = std::max({highest, translation[i], rotation[i]});
  return highest;
}

double BondStore::highest_frequency_estimate(const particles::SphereStore& s) const {
  return std::sqrt(row_sum_bound(s, false));
}

double BondStore::highest_damping_rate_estimate(const particles::SphereStore& s) const {
  return row_sum_bound(s, true);
}

double BondStore::stable_time_step(const particles::SphereStore& s) const {
  const double rate = highest_frequency_estimate(s) + highest_damping_rate_estimate(s);
  return rate > 0.0 ? 2.0 / rate : INFINITY;
}

void BondStore::permute(const std::vector<std::uint32_t>& old_to_new) {
  for (auto& i : first_) i = old_to_new[i];
  for (auto& j : second_) j = old_to_new[j];
  excluded_valid_ = keys_valid_ = false;
}

void BondStore::remap(const std::vector<long>& old_to_new) {
  std::size_t kept = 0;
  for (std::size_t k = 0; k < size(); ++k) {
    const long i = old_to_new[first_[k]], j = old_to_new[second_[k]];
    if (i < 0 || j < 0) {
      broken_ -= !intact_[k];
      continue;
    }
    first_[kept] = static_cast<std::uint32_t>(i);
    second_[kept] = static_cast<std::uint32_t>(j);
    parameter_index_[kept] = parameter_index_[k];
    radius_[kept] = radius_[k];
    rest_length_[kept] = rest_length_[k];
    length_[kept] = length_[k];
    axis_[kept] = axis_[k];
    normal_force_[kept] = normal_force_[k];
    shear_force_[kept] = shear_force_[k];
    twisting_moment_[kept] = twisting_moment_[k];
    bending_moment_[kept] = bending_moment_[k];
    intact_[kept] = intact_[k];
    ++kept;
  }
  first_.resize(kept), second_.resize(kept), parameter_index_.resize(kept), radius_.resize(kept);
  rest_length_.resize(kept), length_.resize(kept), axis_.resize(kept), normal_force_.resize(kept);
  shear_force_.resize(kept), twisting_moment_.resize(kept), bending_moment_.resize(kept), intact_.resize(kept);
  excluded_valid_ = keys_valid_ = false;
}

void BondStore::save(ByteWriter& out) const {
  out.put_vector(first_);
  out.put_vector(second_);
  out.put_vector(parameter_index_);
  out.put_vector(parameter_sets_);
  out.put_vector(radius_);
  out.put_vector(rest_length_);
  out.put_vector(length_);
  out.put_vector(axis_);
  out.put_vector(normal_force_);
  out.put_vector(shear_force_);
  out.put_vector(twisting_moment_);
  out.put_vector(bending_moment_);
  out.put_vector(intact_);
  out.put(broken_);
}

void BondStore::load(ByteReader& in) {
  first_ = in.get_vector<std::uint32_t>();
  second_ = in.get_vector<std::uint32_t>();
  parameter_index_ = in.get_vector<std::uint32_t>();
  parameter_sets_ = in.get_vector<BondParameters>();
  radius_ = in.get_vector<double>();
  rest_length_ = in.get_vector<double>();
  length_ = in.get_vector<double>();
  axis_ = in.get_vector<Vec3>();
  normal_force_ = in.get_vector<double>();
  shear_force_ = in.get_vector<Vec3>();
  twisting_moment_ = in.get_vector<double>();
  bending_moment_ = in.get_vector<Vec3>();
  intact_ = in.get_vector<std::uint8_t>();
  broken_ = in.get<std::size_t>();
  excluded_valid_ = keys_valid_ = false;
}

}  // namespace calbench::dem::bond
