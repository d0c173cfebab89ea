#include "dem/bond/bonded_body.hpp"

#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

namespace calbench::dem::bond {

std::vector<std::pair<std::uint32_t, std::uint32_t>> touching_pairs(const clump::ClumpShape& shape,
                                                                    double relative_tolerance) {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
  const std::size_t n = shape.radii.size();
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      const double reach = (shape.radii[i] + shape.radii[j]) * (1.0 + relative_tolerance);
      if ((shape.centres[i] - shape.centres[j]).squaredNorm() <= reach * reach)
        pairs.emplace_back(static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j));
    }
  return pairs;
}

BondedBody add_bonded_body(Simulation& sim, const clump::ClumpShape& shape, const clump::MassProperties& properties,
                           int material, const BondParameters& parameters, const Vec3& position,
                           const Quaternion& orientation, const Vec3& velocity) {
  const std::size_t n = shape.radii.size();
  if (n == 0) throw std::invalid_argument("bonded body: the shape has no spheres");
  const auto pairs = touching_pairs(shape);
  // One body only: union-find over the bonds.
  std::vector<std::size_t> root(n);
  std::iota(root.begin(), root.end(), 0);
  auto find = [&](std::size_t a) {
    while (root[a] != a) a = root[a] = root[root[a]];
    return a;
  };
  for (const auto& [i, j] : pairs) root[find(i)] = find(j);
  std::size_t pieces = 0;
  for (std::size_t i = 0; i < n; ++i) pieces += find(i) == i;
  if (pieces != 1)
    throw std::invalid_argument("bonded body: its " + std::to_string(n) + " spheres fall into " +
                                std::to_string(pieces) + " pieces that touch nowhere; they cannot be bonded into one");
  parameters.validate("bonded body");

  BondedBody body;
  body.first_sphere = sim.spheres().size();
  body.sphere_count = n;
  const Quaternion q = orientation.normalized();
  double spheres_mass = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t i = sim.add_sphere(position + q * (shape.centres[k] - properties.centre), shape.radii[k],
                                         material, velocity);
    spheres_mass += sim.spheres().mass[i];
  }
  body.mass_scale = properties.mass / spheres_mass;
  auto& s = sim.spheres();
  for (std::size_t k = 0; k < n; ++k) {
    s.mass[body.first_sphere + k] *= body.mass_scale;
    s.inertia[body.first_sphere + k] *= body.mass_scale;
  }
  body.mass = properties.mass;
  body.first_bond = sim.bonds().size();
  for (const auto& [i, j] : pairs) sim.add_bond(body.first_sphere + i, body.first_sphere + j, parameters);
  body.bond_count = pairs.size();
  return body;
}

}  // namespace calbench::dem::bond
