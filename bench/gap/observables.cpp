#include "bench/gap/observables.hpp"

#include <cmath>
#include <initializer_list>
#include <numeric>

namespace calbench::gap {
namespace {

using nlohmann::json;

const json* at(const json& j, std::initializer_list<const char*> path) {
  const json* p = &j;
  for (const char* k : path) {
    if (!p->is_object() || !p->contains(k)) return nullptr;
    p = &(*p)[k];
  }
  return p;
}

std::optional<SimulatedValue> summary_at(const json& result, std::initializer_list<const char*> path,
                                         const std::string& source) {
  const json* s = at(result, path);
  return s ? from_summary(*s, source) : std::nullopt;
}

std::optional<SimulatedValue> of_samples(const std::vector<double>& v, const std::string& source) {
  if (v.empty()) return std::nullopt;
  SimulatedValue out;
  out.n = static_cast<int>(v.size());
  out.value = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
  out.samples = v;
  out.source = source;
  if (v.size() > 1) {
    double ss = 0.0;
    for (double x : v) ss += (x - out.value) * (x - out.value);
    out.sd = std::sqrt(ss / static_cast<double>(v.size() - 1));
    out.standard_error = *out.sd / std::sqrt(static_cast<double>(v.size()));
    out.dof = static_cast<double>(v.size() - 1);
  }
  return out;
}

std::optional<SimulatedValue> headline(const json& r) {
  // The top level of result.json is the summary of the test's samples (lab_test.cpp).
  return from_summary(r, "mean, sd, n of samples");
}

// A fit's coefficient and its own standard error (the pooled rolling fit of eq. 9).
std::optional<SimulatedValue> fit_value(const json& r, const char* key, const char* se_key) {
  const json* fit = at(r, {"details", "fit"});
  if (!fit || !fit->contains(key) || !(*fit)[key].is_number()) return std::nullopt;
  SimulatedValue out;
  out.value = (*fit)[key].get<double>();
  if (se_key && fit->contains(se_key) && (*fit)[se_key].is_number()) out.standard_error = (*fit)[se_key].get<double>();
  out.n = fit->contains("n") ? (*fit)["n"].get<int>() : 0;
  if (out.standard_error && out.n > 2) out.dof = out.n - 2;
  out.source = std::string("details.fit.") + key;
  return out;
}

// The rolling test's mu_r: the pooled fit's slope with its regression standard error (n - 2
// degrees of freedom over all rolls, each a new particle), rather than the spread of the
// per-repeat slopes, which at 2 repeats has one degree of freedom. The headline mean is the same
// number when every roll reached the bottom; if the fit is absent, the headline summary.
std::optional<SimulatedValue> rolling_slope(const json& r) {
  if (auto v = fit_value(r, "slope", "slope_standard_error"); v && v->dof) return v;
  return headline(r);
}

// One view's angle (or one side of it) over the repeats of a repose run: details.repeats[k].views[i]
// with direction `direction`; side "" for the view's angle, "left"/"right" for one side.
std::optional<SimulatedValue> repose_view(const json& r, const std::string& direction, const std::string& side) {
  const json* repeats = at(r, {"details", "repeats"});
  if (!repeats || !repeats->is_array()) return std::nullopt;
  std::vector<double> v;
  for (const auto& rep : *repeats) {
    if (!rep.contains("views")) continue;
    for (const auto& view : rep["views"]) {
      if (view.value("direction", "") != direction) continue;
      const json& j = side.empty() ? view : view.value(side, json::object());
      if (j.contains("angle_deg") && j["angle_deg"].is_number()) v.push_back(j["angle_deg"].get<double>());
    }
  }
  return of_samples(v, "details.repeats[].views[" + direction + "]" + (side.empty() ? "" : "." + side) + ".angle_deg");
}

// A curve observable's "value" is not a quantity to compare (where.cpp compares scalars only; a
// measured curve is reported as not compared yet): it is the number of CSV files the run wrote,
// and `source` names them, relative to the run's folder, for whoever compares the curves.
std::optional<SimulatedValue> repose_profiles(const json& r) {
  const json* repeats = at(r, {"details", "repeats"});
  if (!repeats || !repeats->is_array()) return std::nullopt;
  std::string files;
  int n = 0;
  for (const auto& rep : *repeats)
    if (rep.contains("profile_csv") && rep["profile_csv"].is_string()) {
      files += (files.empty() ? "" : ", ") + rep["profile_csv"].get<std::string>();
      ++n;
    }
  if (n == 0) return std::nullopt;
  SimulatedValue out;
  out.value = n;
  out.n = n;
  out.source = "details.repeats[].profile_csv (radius_m,height_m,sd_m): " + files;
  return out;
}

std::vector<ObservableSpec> make_catalogue() {
  std::vector<ObservableSpec> c;
  auto add = [&](ObservableSpec s) { c.push_back(std::move(s)); };
  // 2.3.1 density
  add({"density", "particle_density", "kg/m^3", "particle density by immersion, rho = m / V (2.3.1)", true, false,
       headline, ""});
  add({"density", "bulk_density", "kg/m^3", "bulk density of stalks poured into a container (ours, not in the paper)",
       false, false, [](const json& r) { return summary_at(r, {"details", "bulk_density"}, "details.bulk_density"); },
       ""});
  // 2.3.2 compression
  add({"compression", "youngs_modulus", "Pa", "Young's modulus by plate compression, eq. (6) (2.3.2)", true, false,
       headline, ""});
  add({"compression", "poisson_ratio", "1", "Poisson's ratio by plate compression, eq. (6) (2.3.2)", false, false,
       [](const json& r) { return summary_at(r, {"details", "poisson_ratio"}, "details.poisson_ratio"); }, ""});
  // The curve itself is compression_curves.csv; its shape as two numbers a testing machine's record gives too.
  add({"compression", "force_displacement_exponent", "1",
       "shape of the force-displacement curve (2.3.2): n of F = k dl^n over the upper half of the loading (1 linear, "
       "1.5 Hertzian)",
       false, false,
       [](const json& r) {
         return summary_at(r, {"details", "force_displacement_exponent"}, "details.force_displacement_exponent");
       },
       ""});
  add({"compression", "secant_to_tangent_modulus", "1",
       "shape of the force-displacement curve (2.3.2): secant E at the end of the loading over the fitted E of eq. (6)",
       false, false,
       [](const json& r) {
         return summary_at(r, {"details", "secant_to_tangent_modulus"}, "details.secant_to_tangent_modulus");
       },
       ""});
  // 2.3.3 restitution
  add({"restitution", "restitution", "1", "stalk-steel restitution from the filmed drop, eq. (7) (2.3.3)", true, false,
       headline, ""});
  add({"restitution", "velocity_ratio", "1", "rebound over impact speed V_i / V_0 seen by the camera (2.3.3)", false,
       false,
       [](const json& r) { return summary_at(r, {"details", "camera_velocity_ratio"}, "details.camera_velocity_ratio"); },
       ""});
  add({"restitution", "rebound_angular_velocity", "rad/s",
       "angular velocity of the stalk after the rebound, about the camera axis, from the filmed blob's major axis",
       false, false,
       [](const json& r) {
         return summary_at(r, {"details", "camera_rebound_angular_velocity"},
                           "details.camera_rebound_angular_velocity");
       },
       ""});
  // 2.3.4 incline
  add({"incline", "static_friction", "1", "stalk-steel static friction mu_s = tan(gamma), eq. (8) (2.3.4)", true,
       false, headline, ""});
  add({"incline", "slip_angle", "deg", "plate angle gamma at which the stalk began to slide (2.3.4)", false, false,
       [](const json& r) { return summary_at(r, {"details", "slip_angle_deg"}, "details.slip_angle_deg"); }, ""});
  // 2.3.5 rolling
  add({"rolling", "rolling_friction", "1",
       "stalk-steel rolling friction mu_r: the slope of C_f against cot(theta), eq. (9) (2.3.5)", true, false,
       rolling_slope, ""});
  add({"rolling", "intercept", "1", "intercept of the C_f - cot(theta) line of eq. (9) (0 for the paper's model)",
       false, false, [](const json& r) { return fit_value(r, "intercept", "intercept_standard_error"); }, ""});
  add({"rolling", "linearity", "1", "R^2 of the C_f - cot(theta) line of eq. (9)", false, false,
       [](const json& r) { return fit_value(r, "r2", nullptr); }, ""});
  // 2.4 repose
  add({"repose", "angle", "deg", "angle of repose, mean of the +X and +Y views (2.4.1)", true, false, headline, ""});
  add({"repose", "angle_x", "deg", "angle of repose of the +X view", false, false,
       [](const json& r) { return repose_view(r, "+X", ""); }, ""});
  add({"repose", "angle_y", "deg", "angle of repose of the +Y view", false, false,
       [](const json& r) { return repose_view(r, "+Y", ""); }, ""});
  add({"repose", "left_angle_x", "deg", "one-sided angle, left flank of the +X view (Figure 6f)", false, false,
       [](const json& r) { return repose_view(r, "+X", "left"); }, ""});
  add({"repose", "right_angle_x", "deg", "one-sided angle, right flank of the +X view", false, false,
       [](const json& r) { return repose_view(r, "+X", "right"); }, ""});
  add({"repose", "left_angle_y", "deg", "one-sided angle, left flank of the +Y view", false, false,
       [](const json& r) { return repose_view(r, "+Y", "left"); }, ""});
  add({"repose", "right_angle_y", "deg", "one-sided angle, right flank of the +Y view", false, false,
       [](const json& r) { return repose_view(r, "+Y", "right"); }, ""});
  add({"repose", "pile_height", "m", "height of the pile above the chassis' base line, from the images", false, false,
       [](const json& r) { return summary_at(r, {"details", "pile_height"}, "details.pile_height"); }, ""});
  add({"repose", "base_radius", "m",
       "radius of the pile's base, from the images: half the distance between the fitted lines' toes", false, false,
       [](const json& r) { return summary_at(r, {"details", "base_radius"}, "details.base_radius"); }, ""});
  add({"repose", "profile", "m",
       "pile profile from the images: height against radius (CSV radius_m,height_m,sd_m per repeat; the value read "
       "is the number of CSVs, their names in its source)",
       false, true, repose_profiles, ""});
  return c;
}

}  // namespace

std::optional<SimulatedValue> from_summary(const json& s, const std::string& source) {
  if (!s.is_object() || !s.contains("mean") || !s["mean"].is_number()) return std::nullopt;
  SimulatedValue out;
  out.value = s["mean"].get<double>();
  out.n = s.contains("n") && s["n"].is_number() ? s["n"].get<int>() : 0;
  if (s.contains("sd") && s["sd"].is_number()) out.sd = s["sd"].get<double>();
  if (s.contains("standard_error") && s["standard_error"].is_number())
    out.standard_error = s["standard_error"].get<double>();
  else if (out.sd && out.n > 0)
    out.standard_error = *out.sd / std::sqrt(static_cast<double>(out.n));
  if (out.standard_error && out.sd && out.n > 1) out.dof = out.n - 1;
  if (const auto it = s.find("samples"); it != s.end() && it->is_array() && static_cast<int>(it->size()) == out.n) {
    for (const auto& x : *it)
      if (x.is_number()) out.samples.push_back(x.get<double>());
    if (static_cast<int>(out.samples.size()) != out.n) out.samples.clear();
  }
  out.source = source;
  return out;
}

const std::vector<ObservableSpec>& observable_catalogue() {
  static const std::vector<ObservableSpec> catalogue = make_catalogue();
  return catalogue;
}

std::vector<std::string> observable_tests() {
  std::vector<std::string> out;
  for (const auto& s : observable_catalogue())
    if (out.empty() || out.back() != s.test) out.push_back(s.test);
  return out;
}

const ObservableSpec* find_observable(const std::string& test, const std::string& name) {
  for (const auto& s : observable_catalogue())
    if (s.test == test && s.name == name) return &s;
  return nullptr;
}

std::vector<SimulatedObservable> simulated_observables(const json& result) {
  const std::string test = result.value("test", "");
  std::vector<SimulatedObservable> out;
  for (const auto& s : observable_catalogue()) {
    if (s.test != test) continue;
    SimulatedObservable o;
    o.spec = &s;
    if (!s.read) {
      o.missing = s.missing;
    } else {
      o.value = s.read(result);
      if (!o.value) o.missing = "not in this result.json";
    }
    out.push_back(std::move(o));
  }
  return out;
}

}  // namespace calbench::gap
