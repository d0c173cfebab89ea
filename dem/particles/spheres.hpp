#pragma once
// Spheres in structure-of-arrays form: each field is one contiguous array, so the contact loop
// streams only the fields it reads. A sphere is either free (body = -1) or a constituent of a
// rigid clump (body = clump index), in which case its kinematics follow the clump.
#include <cstdint>
#include <vector>

#include "dem/vector.hpp"

namespace calbench::dem::particles {

struct SphereStore {
  std::vector<Vec3> position;          ///< [m]
  std::vector<Vec3> velocity;          ///< [m/s]
  std::vector<Vec3> angular_velocity;  ///< [rad/s]
  std::vector<Vec3> force;             ///< [N] total of the last evaluation
  std::vector<Vec3> torque;            ///< [N m] about the sphere centre
  std::vector<double> radius;          ///< [m]
  std::vector<double> mass;            ///< [kg] mass of the body (the clump's for a constituent)
  std::vector<double> inertia;         ///< [kg m^2] 2/5 m r^2 for a free sphere
  std::vector<int> material;           ///< index into the pair table
  std::vector<int> body;               ///< -1 free, else clump index
  std::vector<std::uint64_t> id;       ///< stable identity across deletions and reordering
  std::vector<char> fixed;             ///< 1: frozen in place (a fixed sphere or a fixed clump's constituent)

  std::size_t size() const { return radius.size(); }

  std::size_t add(const Vec3& x, const Vec3& v, const Vec3& omega, double r, double m, double inertia_value,
                  int material_index, int body_index, std::uint64_t identity) {
    position.push_back(x);
    velocity.push_back(v);
    angular_velocity.push_back(omega);
    force.push_back(Vec3::Zero());
    torque.push_back(Vec3::Zero());
    radius.push_back(r);
    mass.push_back(m);
    inertia.push_back(inertia_value);
    material.push_back(material_index);
    body.push_back(body_index);
    id.push_back(identity);
    fixed.push_back(0);
    return size() - 1;
  }

  /// Reorders the spheres: sphere i moves to old_to_new[i] (a permutation).
  void permute(const std::vector<std::uint32_t>& old_to_new) {
    auto apply = [&](auto& field) {
      auto copy = field;
      for (std::size_t i = 0; i < copy.size(); ++i) field[old_to_new[i]] = copy[i];
    };
    apply(position), apply(velocity), apply(angular_velocity), apply(force), apply(torque);
    apply(radius), apply(mass), apply(inertia), apply(material), apply(body), apply(id), apply(fixed);
  }

  /// Keeps the spheres whose `keep[i]` is true, in order; returns old-to-new index (-1 removed).
  std::vector<long> compact(const std::vector<char>& keep) {
    std::vector<long> map(size(), -1);
    std::size_t out = 0;
    for (std::size_t i = 0; i < size(); ++i) {
      if (!keep[i]) continue;
      map[i] = static_cast<long>(out);
      position[out] = position[i];
      velocity[out] = velocity[i];
      angular_velocity[out] = angular_velocity[i];
      force[out] = force[i];
      torque[out] = torque[i];
      radius[out] = radius[i];
      mass[out] = mass[i];
      inertia[out] = inertia[i];
      material[out] = material[i];
      body[out] = body[i];
      id[out] = id[i];
      fixed[out] = fixed[i];
      ++out;
    }
    for (auto* v : {&position, &velocity, &angular_velocity, &force, &torque}) v->resize(out);
    for (auto* v : {&radius, &mass, &inertia}) v->resize(out);
    material.resize(out);
    body.resize(out);
    id.resize(out);
    fixed.resize(out);
    return map;
  }
};

}  // namespace calbench::dem::particles
