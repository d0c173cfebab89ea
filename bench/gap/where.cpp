#include "bench/gap/where.hpp"

#include <gsl/gsl_cdf.h>
#include <gsl/gsl_randist.h>

#include <cfloat>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "bench/gap/observables.hpp"

namespace calbench::gap {
namespace {

nlohmann::json optional_json(const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(); }

std::string cell(const std::optional<double>& v, const char* format) {
  if (!v) return "-";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, format, *v);
  return buffer;
}

// The asymptotic normal score of a t far in its tail, sqrt(nu log(1 + t^2/nu)) (the log taken
// as 2 log a - log nu where t^2 would overflow).
double tail_score(double a, double nu) {
  const double l = a < 1e150 ? std::log1p(a * a / nu) : 2.0 * std::log(a) - std::log(nu);
  return std::sqrt(nu * l);
}

}  // namespace

std::optional<double> welch_dof(double se_a, std::optional<double> dof_a, double se_b, std::optional<double> dof_b) {
  const double a = se_a * se_a, b = se_b * se_b;
  const double denominator = (dof_a ? a * a / *dof_a : 0.0) + (dof_b ? b * b / *dof_b : 0.0);
  if (!(denominator > 0.0)) return std::nullopt;
  return (a + b) * (a + b) / denominator;
}

double normal_score(double t, std::optional<double> nu) {
  if (!nu) return t;
  const double a = std::abs(t);
  const double q = gsl_cdf_tdist_Q(a, *nu);
  const double z = q > DBL_MIN ? gsl_cdf_ugaussian_Qinv(q) : tail_score(a, *nu);
  return t < 0.0 ? -z : z;
}

double normal_score_slope(double t, std::optional<double> nu) {
  if (!nu) return 1.0;
  const double a = std::abs(t);
  const double z = std::abs(normal_score(a, nu));
  const double phi = gsl_ran_ugaussian_pdf(z);
  if (phi > DBL_MIN) return gsl_ran_tdist_pdf(a, *nu) / phi;
  return a < 1e150 ? a / ((1.0 + a * a / *nu) * z) : *nu / (a * z);  // d/dt of tail_score
}

WhereReport locate_gap(const MeasurementSet& measured, const std::map<std::string, nlohmann::json>& results) {
  WhereReport report;
  for (const auto& test : observable_tests()) {
    std::vector<const Measurement*> ms;
    for (const auto& m : measured.measurements)
      if (m.test == test) ms.push_back(&m);
    for (const auto& c : measured.curves)
      if (c.test == test) {
        const auto* spec = find_observable(c.test, c.observable);
        report.missing.push_back(test + "." + c.observable + ": " + (spec && !spec->read ? spec->missing
                                                                                          : "curves are not compared yet"));
      }
    if (ms.empty()) continue;
    const auto r = results.find(test);
    if (r == results.end()) {
      for (const auto* m : ms) {
        const auto* spec = find_observable(test, m->observable);
        report.missing.push_back(test + "." + m->observable + ": " +
                                 (spec && !spec->read ? spec->missing : "no simulation of this test was given (or no such lab test is registered)"));
      }
      continue;
    }
    const auto simulated = simulated_observables(r->second);
    TestGap gap;
    gap.test = test;
    for (const auto* m : ms) {
      const SimulatedObservable* s = nullptr;
      for (const auto& o : simulated)
        if (o.spec->name == m->observable) s = &o;
      if (!s || !s->value) {
        report.missing.push_back(test + "." + m->observable + ": " + (s ? s->missing : "no such observable"));
        continue;
      }
      Residual res;
      res.test = test;
      res.observable = m->observable;
      res.unit = m->unit;
      res.measured = m->mean;
      res.simulated = s->value->value;
      res.measured_standard_error = m->standard_error();
      res.simulated_standard_error = s->value->standard_error;
      res.measured_dof = m->degrees_of_freedom();
      res.simulated_dof = s->value->dof;
      const double variance = std::pow(res.measured_standard_error.value_or(0.0), 2) +
                              std::pow(res.simulated_standard_error.value_or(0.0), 2);
      if (!res.measured_standard_error && !res.simulated_standard_error)
        res.note = "no uncertainty on either side";
      else if (!res.measured_standard_error)
        res.note = "measurement has no sd: |z| is an upper bound, not counted";
      else if (!res.simulated_standard_error)
        res.note = "simulation has no spread (one repeat): measurement's only";
      if (variance > 0.0) {
        res.t = (res.measured - res.simulated) / std::sqrt(variance);
        res.dof = welch_dof(res.measured_standard_error.value_or(0.0), res.measured_dof,
                            res.simulated_standard_error.value_or(0.0), res.simulated_dof);
        res.z = normal_score(*res.t, res.dof);
        res.counted = res.measured_standard_error.has_value();
        if (res.counted && (!gap.implausibility || std::abs(*res.z) > *gap.implausibility)) {
          gap.implausibility = std::abs(*res.z);
          gap.worst = res.observable;
        }
      } else if (res.note.empty()) {
        res.note = "zero uncertainty on both sides";
      }
      gap.residuals.push_back(std::move(res));
    }
    if (!gap.residuals.empty()) report.tests.push_back(std::move(gap));
  }
  return report;
}

nlohmann::json where_json(const WhereReport& report) {
  nlohmann::json where = nlohmann::json::array();
  for (const auto& t : report.tests) {
    nlohmann::json residuals = nlohmann::json::array();
    for (const auto& r : t.residuals)
      residuals.push_back({{"observable", r.observable},
                           {"unit", r.unit},
                           {"measured", r.measured},
                           {"simulated", r.simulated},
                           {"measured_standard_error", optional_json(r.measured_standard_error)},
                           {"simulated_standard_error", optional_json(r.simulated_standard_error)},
                           {"t", optional_json(r.t)},
                           {"dof", optional_json(r.dof)},
                           {"z", optional_json(r.z)},
                           {"counted", r.counted},
                           {"note", r.note}});
    where.push_back({{"test", t.test},
                     {"implausibility", optional_json(t.implausibility)},
                     {"implausible", t.implausible()},
                     {"worst", t.worst},
                     {"residuals", residuals}});
  }
  return {{"where", where},
          {"missing", report.missing},
          {"cutoff", implausibility_cutoff},
          {"implausibility", "max |z| over the test's observables; implausible above the cutoff"}};
}

std::string where_table(const WhereReport& report) {
  std::ostringstream out;
  char line[512];
  std::snprintf(line, sizeof line, "%-12s %-18s %12s %12s %10s %10s %6s %8s  %s\n", "test", "observable", "measured",
                "simulated", "se_meas", "se_sim", "dof", "z", "note");
  out << line;
  for (const auto& t : report.tests) {
    for (const auto& r : t.residuals) {
      std::snprintf(line, sizeof line, "%-12s %-18s %12.5g %12.5g %10s %10s %6s %8s  %s\n", t.test.c_str(),
                    r.observable.c_str(), r.measured, r.simulated, cell(r.measured_standard_error, "%.3g").c_str(),
                    cell(r.simulated_standard_error, "%.3g").c_str(), (r.dof ? cell(r.dof, "%.0f") : std::string("inf")).c_str(),
                    (cell(r.z, "%+.2f") + (r.z && !r.counted ? "*" : "")).c_str(), r.note.c_str());
      out << line;
    }
  }
  bool uncounted = false;
  for (const auto& t : report.tests)
    for (const auto& r : t.residuals) uncounted = uncounted || (r.z && !r.counted);
  if (uncounted) out << "(* not counted: the measurement has no sd)\n";
  out << "\nimplausibility per test (max |z|; implausible above " << implausibility_cutoff << "):\n";
  for (const auto& t : report.tests) {
    std::snprintf(line, sizeof line, "  %-12s %8s  %s\n", t.test.c_str(), cell(t.implausibility, "%.2f").c_str(),
                  !t.implausibility ? "undetermined (no measured sd)"
                  : t.implausible() ? ("IMPLAUSIBLE (worst: " + t.worst + ")").c_str()
                                    : "consistent");
    out << line;
  }
  if (!report.missing.empty()) {
    out << "\nmeasured but not simulated:\n";
    for (const auto& m : report.missing) out << "  " << m << '\n';
  }
  return out.str();
}

}  // namespace calbench::gap
