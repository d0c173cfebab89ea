#pragma once
// A contact law is one model per axis, called in a fixed order:
//   normal -> damping -> tangential -> rolling -> cohesion.
// The order matters: damping needs S_n from the normal axis, the Coulomb cap of the tangential
// axis and the rolling torque use the (elastic + damping) normal force, and cohesion is added
// last so it does not raise the friction limit (EDEM's convention).
//
// How to add a model: write dem/contact/<axis>/<model>.hpp with a struct that has `name` and
// `evaluate(in, history, out)`, add it to the axis variant below and add one row to the axis
// table in registry.cpp (name, doc, parameters, factory).
#include <map>
#include <span>
#include <string>
#include <variant>
#include <vector>

#include "dem/contact/cohesion/jkr.hpp"
#include "dem/contact/cohesion/linear.hpp"
#include "dem/contact/cohesion/none.hpp"
#include "dem/contact/damping/hertz_mindlin.hpp"
#include "dem/contact/damping/none.hpp"
#include "dem/contact/normal/hertz.hpp"
#include "dem/contact/normal/none.hpp"
#include "dem/contact/rolling/cdt.hpp"
#include "dem/contact/rolling/edem_element.hpp"
#include "dem/contact/rolling/edem_standard.hpp"
#include "dem/contact/rolling/epsd.hpp"
#include "dem/contact/rolling/liggghts_cdt.hpp"
#include "dem/contact/rolling/none.hpp"
#include "dem/contact/rolling/rvd.hpp"
#include "dem/contact/tangential/mindlin.hpp"
#include "dem/contact/tangential/none.hpp"
#include "dem/parameter.hpp"

namespace calbench::dem::contact {

using NormalModel = std::variant<normal::HertzNormal, normal::NoneNormal>;
using DampingModel = std::variant<damping::HertzMindlinDamping, damping::NoneDamping>;
using TangentialModel = std::variant<tangential::MindlinTangential, tangential::NoneTangential>;
using RollingModel = std::variant<rolling::ConstantDirectionalTorqueRolling, rolling::EpsdRolling,
                                  rolling::NoneRolling, rolling::EdemStandardRolling, rolling::RvdRolling,
                                  rolling::LiggghtsCdtRolling, rolling::EdemElementRolling>;
using CohesionModel = std::variant<cohesion::NoneCohesion, cohesion::LinearCohesion, cohesion::JkrCohesion>;

namespace detail {
// An if-chain on the index instead of std::visit, so each model's evaluate() inlines into the
// contact loop (the branch is perfectly predicted: one model per run).
template <std::size_t I = 0, class Variant, class F>
inline void dispatch(const Variant& model, F&& f) {
  if constexpr (I < std::variant_size_v<Variant>) {
    if (model.index() == I) f(*std::get_if<I>(&model));
    else dispatch<I + 1>(model, f);
  }
}
}  // namespace detail

/// The five axes of a contact model. The defaults are EDEM's Hertz–Mindlin (no slip) with a
/// constant torque rolling friction at each sphere's radius (`cdt`), which for free spheres is
/// EDEM's standard law to O(delta/r) and what the sphere benchmarks run; the lab tests name their
/// rolling model in their configs (EDEM's standard, `edem_standard`, the paper's, by default).
struct ContactLaw {
  NormalModel normal = normal::HertzNormal{};
  DampingModel damping = damping::HertzMindlinDamping{};
  TangentialModel tangential = tangential::MindlinTangential{};
  RollingModel rolling = rolling::ConstantDirectionalTorqueRolling{};
  CohesionModel cohesion = cohesion::NoneCohesion{};

  [[gnu::always_inline]] ContactOutput evaluate(const ContactInput& in, ContactHistory& history) const {
    ContactOutput out;
    detail::dispatch(normal, [&](const auto& m) { m.evaluate(in, history, out); });
    detail::dispatch(damping, [&](const auto& m) { m.evaluate(in, history, out); });
    detail::dispatch(tangential, [&](const auto& m) { m.evaluate(in, history, out); });
    detail::dispatch(rolling, [&](const auto& m) { m.evaluate(in, history, out); });
    detail::dispatch(cohesion, [&](const auto& m) { m.evaluate(in, history, out); });
    return out;
  }

  /// Whether the rolling axis reads ContactInput::body_arm_i/j (the contact point's distance from
  /// each body's centre of mass): the core computes them only then.
  bool needs_body_arms() const { return std::holds_alternative<rolling::EdemStandardRolling>(rolling); }

  /// "normal=hertz damping=hertz_mindlin ..." for manifests and reports.
  std::string describe() const;
};

/// One registered model of one axis.
struct ModelEntry {
  std::string name;
  std::string doc;
  std::vector<ParameterSpec> parameters;  ///< the model's own parameters (pair values live in the table)
};

/// The axes in evaluation order: "normal", "damping", "tangential", "rolling", "cohesion".
std::span<const std::string> axis_names();
/// The registered models of `axis`; throws std::invalid_argument for an unknown axis.
std::vector<ModelEntry> models_of(const std::string& axis);

/// Sets `axis` of `law` to the model `name` with its own parameters `values` (missing keys take
/// their defaults). Throws std::invalid_argument naming the axis, the model or the key, with the
/// registered alternatives, when one is unknown or out of range.
void select_model(ContactLaw& law, const std::string& axis, const std::string& name,
                  const std::map<std::string, double>& values = {});

}  // namespace calbench::dem::contact
