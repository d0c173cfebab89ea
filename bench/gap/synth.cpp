#include "bench/gap/synth.hpp"

#include <cmath>
#include <random>
#include <sstream>
#include <stdexcept>

#include "bench/gap/observables.hpp"
#include "bench/gap/signature.hpp"
#include "bench/lab/lab_test.hpp"

namespace calbench::gap {

SynthResult synthesise(const SynthOptions& o) {
  if (o.repeats < 1) throw std::invalid_argument("gap synth: expected at least 1 repeat per measurement");
  if (!(o.relative_sd >= 0.0)) throw std::invalid_argument("gap synth: expected a relative sd >= 0");
  std::vector<std::string> tests = o.tests;
  if (tests.empty())
    for (const auto& t : lab::lab_tests()) tests.push_back(t.name);
  for (const auto& t : tests) lab::find_lab_test(t);  // unknown names fail before any simulation

  SynthResult out;
  out.measurements.description = "synthetic measurements (calbench gap synth); the effects behind them are withheld";
  // Its own stream, so the noise does not shift with how many numbers the simulations drew.
  std::mt19937_64 noise(lab::splitmix64(lab::splitmix64(o.seed) ^ 0x6761702d6e6f6973ULL));
  for (const auto& test : tests) {
    lab::LabRunOptions run;
    run.sets = effect_overrides(test, o.quick, o.effects);
    if (const auto given = o.sets.find(test); given != o.sets.end())
      run.sets.insert(run.sets.begin(), given->second.begin(), given->second.end());
    run.out = o.runs / test;
    run.seed = o.seed;
    run.quick = o.quick;
    run.threads = o.threads;
    run.show_progress = o.show_progress;
    const auto result = run_or_reuse(test, run);  // the run cache the diagnosis shares
    out.results[test] = result;
    for (const auto& s : simulated_observables(result)) {
      if (s.spec->curve || !s.value) {
        out.missing.push_back(test + "." + s.spec->name + ": " + s.missing);
        continue;
      }
      const auto& v = *s.value;
      Measurement m;
      m.test = test;
      m.observable = s.spec->name;
      m.unit = s.spec->unit;
      m.source = "synthetic";
      if (v.sd && v.n >= 2) {
        // (a) The case's own repeats are the physical repeats: their mean already carries the
        // sampling noise of n of them.
        m.mean = v.value;
        m.sd = *v.sd;
        m.n = v.n;
      } else if (v.standard_error) {
        // (b) A fitted quantity: the fit's value with its own standard error and dof.
        m.mean = v.value;
        m.se = *v.standard_error;
        m.se_dof = v.dof;
      } else if (o.relative_sd == 0.0) {
        // (c) No spread to take over and none claimed: the mean alone, reported but not counted.
        m.mean = v.value;
      } else {
        // (c) With a claimed relative sd: drawn noise of it over `repeats`.
        const double sigma = o.relative_sd * std::abs(v.value);
        m.mean = v.value + std::normal_distribution<double>(0.0, 1.0)(noise) * sigma / std::sqrt(double(o.repeats));
        m.sd = sigma;
        m.n = o.repeats;
      }
      out.measurements.measurements.push_back(std::move(m));
    }
  }
  return out;
}

std::string synth_header(const SynthOptions& o, const SynthResult& r) {
  std::ostringstream h;
  h << "Synthetic measurements written by `calbench gap synth` (bench/gap/synth.hpp); format:\n"
    << "bench/gap/measurements.hpp. The effects switched on are withheld from this file.\n"
    << "Simulations: seed " << o.seed << (o.quick ? ", --quick fidelity" : ", default fidelity") << ", tests:";
  for (const auto& [test, result] : r.results) h << ' ' << test;
  h << ".\nNoise: an observable with simulated repeats is their mean, sd and n (each simulated repeat one\n"
    << "physical repeat); a fitted one is the fit's value and standard error; one without spread is ";
  if (o.relative_sd == 0.0)
    h << "the\nsimulated value without an sd (so not counted).\n";
  else
    h << "the\nsimulated value plus N(0, sd^2 / n), sd = " << o.relative_sd << " x |value|, n = " << o.repeats << ".\n";
  if (!r.missing.empty()) {
    h << "Observables the virtual tests do not give (so not here):\n";
    for (const auto& m : r.missing) h << "  " << m << '\n';
  }
  return h.str();
}

}  // namespace calbench::gap
