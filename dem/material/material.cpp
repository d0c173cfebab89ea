#include "dem/material/material.hpp"

#include <stdexcept>

namespace calbench::dem::material {

void Material::validate() const {
  const std::string where = "material '" + name + "'";
  if (name.empty()) throw std::invalid_argument("material: the name must not be empty");
  parameters[0].check(density, where);
  parameters[1].check(youngs_modulus, where);
  parameters[2].check(poisson_ratio, where);
}

void PairParameters::validate(const std::string& where) const {
  parameters[0].check(restitution, where);
  parameters[1].check(sliding_friction, where);
  parameters[2].check(rolling_friction, where);
  parameters[3].check(cohesion_energy_density, where);
  parameters[4].check(surface_energy, where);
}

int PairTable::add_material(const Material& material) {
  material.validate();
  if (find(material.name)) throw std::invalid_argument("material '" + material.name + "' is defined twice");
  const std::size_t old_n = materials_.size();
  std::vector<std::optional<PairParameters>> grown((old_n + 1) * (old_n + 1));
  for (std::size_t a = 0; a < old_n; ++a)
    for (std::size_t b = 0; b < old_n; ++b) grown[a * (old_n + 1) + b] = measured_[a * old_n + b];
  measured_ = std::move(grown);
  materials_.push_back(material);
  mixed_.clear();
  return static_cast<int>(old_n);
}

std::optional<int> PairTable::find(const std::string& name) const {
  for (std::size_t i = 0; i < materials_.size(); ++i)
    if (materials_[i].name == name) return static_cast<int>(i);
  return std::nullopt;
}

int PairTable::index_of(const std::string& name) const {
  if (auto i = find(name)) return *i;
  std::string known;
  for (const auto& m : materials_) known += (known.empty() ? "" : ", ") + m.name;
  throw std::invalid_argument("unknown material '" + name + "' (defined: " + known + ")");
}

void PairTable::set_pair(const std::string& a, const std::string& b, const PairParameters& parameters) {
  const int ia = index_of(a), ib = index_of(b);
  parameters.validate("pair '" + a + "'-'" + b + "'");
  const std::size_t n = materials_.size();
  measured_[ia * n + ib] = parameters;
  measured_[ib * n + ia] = parameters;
  mixed_.clear();
}

void PairTable::scale_moduli(double factor) {
  if (!(factor > 0.0 && factor <= 1.0))
    throw std::invalid_argument("modulus scale " + std::to_string(factor) + ": expected 0 < factor <= 1 (a reduction)");
  for (auto& m : materials_) m.youngs_modulus *= factor;
  if (!mixed_.empty()) finalise();
}

void PairTable::finalise() {
  const std::size_t n = materials_.size();
  if (n == 0) throw std::invalid_argument("pair table: no material is defined");
  mixed_.clear();
  mixed_.reserve(n * n);
  for (std::size_t a = 0; a < n; ++a) {
    for (std::size_t b = 0; b < n; ++b) {
      const auto& measured = measured_[a * n + b];
      if (!measured)
        throw std::invalid_argument("pair table: no contact parameters for the pair '" + materials_[a].name +
                                    "'-'" + materials_[b].name +
                                    "' (expected restitution, sliding_friction, rolling_friction)");
      const Material& i = materials_[a];
      const Material& j = materials_[b];
      MixedPair mixed;
      mixed.measured = *measured;
      mixed.effective_youngs_modulus =
          1.0 / ((1.0 - i.poisson_ratio * i.poisson_ratio) / i.youngs_modulus +
                 (1.0 - j.poisson_ratio * j.poisson_ratio) / j.youngs_modulus);
      mixed.effective_shear_modulus =
          1.0 / ((2.0 - i.poisson_ratio) / i.shear_modulus() + (2.0 - j.poisson_ratio) / j.shear_modulus());
      mixed.damping_ratio = damping_ratio_from_restitution(measured->restitution);
      mixed_.push_back(mixed);
    }
  }
}

}  // namespace calbench::dem::material
