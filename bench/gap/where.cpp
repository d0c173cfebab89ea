#include "bench/gap/where.hpp"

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

}  // namespace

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
      const double variance = std::pow(res.measured_standard_error.value_or(0.0), 2) +
                              std::pow(res.simulated_standard_error.value_or(0.0), 2);
      if (!res.measured_standard_error && !res.simulated_standard_error)
        res.note = "no uncertainty on either side";
      else if (!res.measured_standard_error)
        res.note = "measurement has no sd: |z| is an upper bound, not counted";
      else if (!res.simulated_standard_error)
        res.note = "simulation has no spread (one repeat): measurement's only";
      if (variance > 0.0) {
        res.z = (res.measured - res.simulated) / std::sqrt(variance);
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
  std::snprintf(line, sizeof line, "%-12s %-18s %12s %12s %10s %10s %8s  %s\n", "test", "observable", "measured",
                "simulated", "se_meas", "se_sim", "z", "note");
  out << line;
  for (const auto& t : report.tests) {
    for (const auto& r : t.residuals) {
      std::snprintf(line, sizeof line, "%-12s %-18s %12.5g %12.5g %10s %10s %8s  %s\n", t.test.c_str(),
                    r.observable.c_str(), r.measured, r.simulated, cell(r.measured_standard_error, "%.3g").c_str(),
                    cell(r.simulated_standard_error, "%.3g").c_str(),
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
