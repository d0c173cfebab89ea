#pragma once
// Small builders shared by the dem tests: one material (or a particle and a wall material) with
// one pair row, and a contact law picked axis by axis.
#include <string>

#include "dem/contact/contact_law.hpp"
#include "dem/material/material.hpp"
#include "dem/simulation.hpp"

namespace calbench::dem::test {

inline material::Material stalk(double youngs_modulus = 1e7, double density = 326.0, double poisson_ratio = 0.35) {
  return {"stalk", density, youngs_modulus, poisson_ratio};
}

/// Table with "stalk" (index 0) and "steel" (index 1); every pair gets `pair`.
inline material::PairTable table(const material::PairParameters& pair, const material::Material& particle = stalk()) {
  material::PairTable t;
  t.add_material(particle);
  t.add_material({"steel", 7850.0, 2e11, 0.3});
  t.set_pair("stalk", "stalk", pair);
  t.set_pair("stalk", "steel", pair);
  t.set_pair("steel", "steel", pair);
  return t;
}

inline contact::ContactLaw law(const std::string& normal, const std::string& damping, const std::string& tangential,
                               const std::string& rolling, const std::string& cohesion = "none") {
  contact::ContactLaw l;
  contact::select_model(l, "normal", normal);
  contact::select_model(l, "damping", damping);
  contact::select_model(l, "tangential", tangential);
  contact::select_model(l, "rolling", rolling);
  contact::select_model(l, "cohesion", cohesion);
  return l;
}

inline walls::Wall floor_plane(int material = 1, double height = 0.0) {
  walls::Wall w;
  walls::Plane p;
  p.point = Vec3(0, 0, height);
  p.normal = Vec3::UnitZ();
  w.shape = p;
  w.material = material;
  return w;
}

}  // namespace calbench::dem::test
