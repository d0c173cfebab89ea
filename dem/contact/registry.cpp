// The registry of contact sub-models: one table per axis (LAMMPS gran_sub_mod_register.cpp).
// To add a model: one header in dem/contact/<axis>/, one alternative in the axis variant of
// contact_law.hpp, one row in the table below.
#include <array>
#include <functional>
#include <stdexcept>

#include "dem/contact/contact_law.hpp"

namespace calbench::dem::contact {
namespace {

using Values = std::map<std::string, double>;
using Setter = std::function<void(ContactLaw&, const Values&)>;

struct Row {
  const char* axis;
  ModelEntry entry;
  Setter set;
};

const std::vector<Row>& table() {
  static const std::vector<Row> rows{
      {"normal", {"hertz", "Hertz elastic force 4/3 E* sqrt(r*) delta^1.5 (paper eq. 1)", {}},
       [](ContactLaw& l, const Values&) { l.normal = normal::HertzNormal{}; }},
      {"normal", {"none", "no normal force", {}}, [](ContactLaw& l, const Values&) { l.normal = normal::NoneNormal{}; }},
      {"damping", {"hertz_mindlin", "EDEM damping -2 sqrt(5/6) beta sqrt(S m*) v (paper eq. 3-4)", {}},
       [](ContactLaw& l, const Values&) { l.damping = damping::HertzMindlinDamping{}; }},
      {"damping", {"none", "elastic contacts", {}}, [](ContactLaw& l, const Values&) { l.damping = damping::NoneDamping{}; }},
      {"tangential", {"mindlin", "Mindlin no-slip spring with history and Coulomb cap", {}},
       [](ContactLaw& l, const Values&) { l.tangential = tangential::MindlinTangential{}; }},
      {"tangential", {"none", "frictionless", {}},
       [](ContactLaw& l, const Values&) { l.tangential = tangential::NoneTangential{}; }},
      {"rolling",
       {"edem_standard",
        "EDEM's standard: -mu_r F_n R_i omega_hat_i, R_i = contact point to body centre, own spin (paper eq. 5)", {}},
       [](ContactLaw& l, const Values&) { l.rolling = rolling::EdemStandardRolling{}; }},
      {"rolling",
       {"edem_element",
        "EDEM's standard read per element: -mu_r F_n R_i omega_hat_i, R_i = contact point to sphere centre, own spin", {}},
       [](ContactLaw& l, const Values&) { l.rolling = rolling::EdemElementRolling{}; }},
      {"rolling", {"rvd", "EDEM's RVD / Ai et al. type A: -mu_r F_n r* omega_hat_relative", {}},
       [](ContactLaw& l, const Values&) { l.rolling = rolling::RvdRolling{}; }},
      {"rolling", {"liggghts_cdt", "LIGGGHTS 3.8 cdt: mu_r F_n,elastic r* omega_hat_relative, twist removed", {}},
       [](ContactLaw& l, const Values&) { l.rolling = rolling::LiggghtsCdtRolling{}; }},
      {"rolling", {"cdt", "constant torque -mu_r F_n r_sphere omega_hat_relative (each sphere's own radius)", {}},
       [](ContactLaw& l, const Values&) { l.rolling = rolling::ConstantDirectionalTorqueRolling{}; }},
      {"rolling",
       {"epsd", "elastic-plastic spring-dashpot (Ai et al. 2011 type C)",
        {{"viscous_damping_ratio", "1", 0.3, 0.0, 10.0, "rolling dashpot ratio eta_r"}}},
       [](ContactLaw& l, const Values& v) {
         rolling::EpsdRolling m;
         m.viscous_damping_ratio = v.at("viscous_damping_ratio");
         l.rolling = m;
       }},
      {"rolling", {"none", "no rolling resistance", {}},
       [](ContactLaw& l, const Values&) { l.rolling = rolling::NoneRolling{}; }},
      {"cohesion", {"none", "no cohesion", {}}, [](ContactLaw& l, const Values&) { l.cohesion = cohesion::NoneCohesion{}; }},
      {"cohesion", {"linear", "EDEM linear cohesion k A", {}},
       [](ContactLaw& l, const Values&) { l.cohesion = cohesion::LinearCohesion{}; }},
      {"cohesion", {"jkr", "simplified JKR: constant pull-off 3/2 pi gamma r*", {}},
       [](ContactLaw& l, const Values&) { l.cohesion = cohesion::JkrCohesion{}; }},
  };
  return rows;
}

const std::array<std::string, 5> axes{"normal", "damping", "tangential", "rolling", "cohesion"};

template <class Variant>
std::string name_of(const Variant& model) {
  return std::visit([](const auto& m) { return std::string(m.name); }, model);
}

}  // namespace

std::span<const std::string> axis_names() { return axes; }

std::vector<ModelEntry> models_of(const std::string& axis) {
  std::vector<ModelEntry> out;
  for (const auto& row : table())
    if (row.axis == axis) out.push_back(row.entry);
  if (out.empty()) {
    std::string known;
    for (const auto& a : axes) known += (known.empty() ? "" : ", ") + a;
    throw std::invalid_argument("unknown contact axis '" + axis + "' (expected one of: " + known + ")");
  }
  return out;
}

void select_model(ContactLaw& law, const std::string& axis, const std::string& name, const Values& values) {
  const auto candidates = models_of(axis);
  for (const auto& row : table()) {
    if (row.axis != axis || row.entry.name != name) continue;
    Values resolved;
    for (const auto& p : row.entry.parameters) resolved[std::string(p.name)] = p.default_value;
    for (const auto& [key, value] : values) {
      auto it = resolved.find(key);
      if (it == resolved.end())
        throw std::invalid_argument("contact " + axis + " model '" + name + "' has no parameter '" + key + "'");
      it->second = value;
    }
    for (const auto& p : row.entry.parameters) p.check(resolved.at(std::string(p.name)), "contact " + axis + " model '" + name + "'");
    row.set(law, resolved);
    return;
  }
  std::string known;
  for (const auto& c : candidates) known += (known.empty() ? "" : ", ") + c.name;
  throw std::invalid_argument("unknown " + axis + " model '" + name + "' (registered: " + known + ")");
}

std::string ContactLaw::describe() const {
  return "normal=" + name_of(normal) + " damping=" + name_of(damping) + " tangential=" + name_of(tangential) +
         " rolling=" + name_of(rolling) + " cohesion=" + name_of(cohesion);
}

}  // namespace calbench::dem::contact
