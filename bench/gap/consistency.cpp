#include "bench/gap/consistency.hpp"
#include "common/number_text.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

namespace calbench::gap {
namespace {

struct ParameterSpec {
  const char* parameter;
  std::vector<const char*> input;  ///< path in the repose result's `inputs`
  const char* test;                ///< the lab test that measures it directly ("" if none)
  const char* observable;
};

const std::vector<ParameterSpec>& specs() {
  static const std::vector<ParameterSpec> s{
      {"contact.stalk_stalk.restitution", {"stalk_stalk", "restitution"}, "", ""},
      {"contact.stalk_stalk.static_friction", {"stalk_stalk", "static_friction"}, "", ""},
      {"contact.stalk_stalk.rolling_friction", {"stalk_stalk", "rolling_friction"}, "", ""},
      {"contact.stalk_steel.restitution", {"stalk_steel", "restitution"}, "restitution", "restitution"},
      {"contact.stalk_steel.static_friction", {"stalk_steel", "static_friction"}, "incline", "static_friction"},
      {"contact.stalk_steel.rolling_friction", {"stalk_steel", "rolling_friction"}, "rolling", "rolling_friction"},
      {"stalk density (Table 1)", {"stalk_density"}, "density", "particle_density"},
      {"stalk Poisson's ratio (Table 1)", {"stalk_poisson_ratio"}, "compression", "poisson_ratio"},
      {"particles.youngs_modulus", {"stalk_youngs_modulus"}, "compression", "youngs_modulus"},
  };
  return s;
}

std::string format(const char* f, double v) { return common::printf_text(f, v); }

const Residual* residual_of(const WhereReport& where, const std::string& test, const std::string& observable) {
  for (const auto& t : where.tests)
    for (const auto& r : t.residuals)
      if (r.test == test && r.observable == observable) return &r;
  return nullptr;
}

std::optional<double> number_at(const nlohmann::json& j, const std::vector<const char*>& path) {
  const nlohmann::json* p = &j;
  for (const char* k : path) {
    if (!p->is_object() || !p->contains(k)) return std::nullopt;
    p = &(*p)[k];
  }
  if (!p->is_number()) return std::nullopt;
  return p->get<double>();
}

std::string judged(double z, bool bound) {
  if (bound) return "undetermined (no measured sd; |z| <= " + format("%.2g", std::abs(z)) + ")";
  return std::abs(z) > implausibility_cutoff ? "inconsistent (|z| " + format("%.2f", std::abs(z)) + " > 3)"
                                             : "consistent (|z| " + format("%.2f", std::abs(z)) + ")";
}

}  // namespace

std::vector<ParameterCheck> check_parameters(const nlohmann::json& repose, const std::set<std::string>& calibrated,
                                             const MeasurementSet& measured, const WhereReport& where) {
  std::vector<ParameterCheck> out;
  if (!repose.is_object() || !repose.contains("inputs")) return out;
  const auto& inputs = repose["inputs"];
  for (const auto& s : specs()) {
    const auto value = number_at(inputs, s.input);
    if (!value) continue;
    ParameterCheck c;
    c.parameter = s.parameter;
    c.value = *value;
    c.test = s.test;
    c.observable = s.observable;
    c.role = calibrated.count(s.parameter) ? "calibrated" : c.parameter == "particles.youngs_modulus" ? "reduced" : "set";
    const Measurement* m = c.test.empty() ? nullptr : measured.find(c.test, c.observable);
    if (m) {
      c.measured = m->mean;
      c.measured_sd = m->sd;
      c.measured_n = m->n;
    }
    const double relative = m && m->mean != 0.0 ? (c.value - m->mean) / m->mean : 0.0;
    if (!m) {
      c.verdict = c.role == "calibrated" ? "not measured independently (calibrated only)"
                                         : "not measured independently";
    } else if (c.role == "reduced") {
      c.verdict = "not judged (reduced on purpose: " + format("%.3g", c.value / m->mean) + " x the measurement)";
    } else if (c.role == "calibrated") {
      const auto se = m->standard_error();
      if (se && *se > 0.0) {
        c.z = (c.value - m->mean) / *se;
        c.verdict = judged(*c.z, false);
      } else {
        c.verdict = "undetermined (no measured sd; the optimum is " + format("%+.1f", 100.0 * relative) +
                    " % from the measurement)";
      }
    } else {
      // Set from the measurement: the round trip through the measuring test's virtual twin.
      const std::string prefix =
          std::abs(relative) > 1e-9 ? "set " + format("%+.1f", 100.0 * relative) + " % from the measurement; " : "";
      const Residual* r = residual_of(where, c.test, c.observable);
      if (!r) {
        c.verdict = prefix + "undetermined (the " + c.test + " test was not run)";
      } else {
        c.returned = r->simulated;
        c.z = r->z;
        c.z_is_bound = !r->counted;
        const std::string back = "the virtual " + c.test + " test returns " + format("%.4g", r->simulated) + " (" +
                                 format("%+.1f", 100.0 * (r->simulated - m->mean) / m->mean) + " %)";
        c.verdict = prefix + (r->z ? judged(*r->z, !r->counted) : std::string("undetermined (no uncertainty on either side)")) +
                    ": " + back;
      }
    }
    out.push_back(std::move(c));
  }
  return out;
}

nlohmann::json consistency_json(const std::vector<ParameterCheck>& checks) {
  nlohmann::json a = nlohmann::json::array();
  auto opt = [](const auto& v) { return v ? nlohmann::json(*v) : nlohmann::json(); };
  for (const auto& c : checks)
    a.push_back({{"parameter", c.parameter},
                 {"role", c.role},
                 {"value", c.value},
                 {"test", c.test},
                 {"observable", c.observable},
                 {"measured", opt(c.measured)},
                 {"measured_sd", opt(c.measured_sd)},
                 {"measured_n", opt(c.measured_n)},
                 {"returned", opt(c.returned)},
                 {"z", opt(c.z)},
                 {"z_is_bound", c.z_is_bound},
                 {"verdict", c.verdict}});
  return a;
}

std::string consistency_table(const std::vector<ParameterCheck>& checks) {
  std::ostringstream out;
  char line[768];
  std::snprintf(line, sizeof line, "%-38s %-10s %11s %-28s %11s %11s  %s\n", "parameter", "role", "value",
                "measured by", "measured", "returned", "verdict");
  out << line;
  for (const auto& c : checks) {
    const std::string by = c.test.empty() ? "-" : c.test + "." + c.observable;
    std::snprintf(line, sizeof line, "%-38s %-10s %11.4g %-28s %11s %11s  %s\n", c.parameter.c_str(), c.role.c_str(),
                  c.value, by.c_str(), c.measured ? format("%.4g", *c.measured).c_str() : "-",
                  c.returned ? format("%.4g", *c.returned).c_str() : "-", c.verdict.c_str());
    out << line;
  }
  return out.str();
}

}  // namespace calbench::gap
