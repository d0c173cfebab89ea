#pragma once
// Synthetic "real" measurements with a withheld effect: the virtual lab tests run with the
// effects switched on (bench/gap/effect.hpp), their observables (bench/gap/observables.hpp) get
// measurement noise, and the result is a measurement file that does not name the effects, so a
// diagnosis can be checked blind.
//
// Noise model, per observable with a simulated value v of the case (the tests run with the effect
// on, at their own seed):
//   (a) v is a mean over n >= 2 simulated repeats with sd s: the file holds mean v, sd s, n. Each
//       simulated repeat stands for one physical repeat, so the mean already carries the sampling
//       noise of n repeats and its standard error s / sqrt(n) (n - 1 degrees of freedom) is the
//       truth about it. Drawn noise added on top while claiming sd / sqrt(20) would make no-effect
//       controls read rms z 2 (restitution -3.9 at 3 drops).
//   (b) v is a fitted quantity with a standard error (the rolling slope of eq. 9): mean v,
//       standard_error and dof of the fit.
//   (c) v has no spread (one repeat: a single bulk-density pour, R^2 of a fit): by default the file
//       holds the mean v without an sd, so the diagnosis reports it and does not count it (where.hpp):
//       the run gives no measure of its own seed-to-seed noise, and a claimed one is a guess. A
//       default of 3 % over n = 20 (0.67 %) would be far too tight: one bulk pour moves 5-10 % from
//       seed to seed (143-166 kg/m^3 around 157 in the validation suite), and most cases would show
//       a "density gap" that no effect made. With relative_sd > 0 (`--relative-sd`): mean
//       v + N(0, sigma^2 / n), sigma = relative_sd |v|, n = `repeats`, written as sd sigma and n.
// The noise stream of (c) is seeded from the seed and independent of the simulations' streams.
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench/gap/effect.hpp"
#include "bench/gap/measurements.hpp"

namespace calbench::gap {

struct SynthOptions {
  std::vector<std::pair<const Effect*, EffectValue>> effects;  ///< switched on (may be empty: a control)
  std::vector<std::string> tests;  ///< lab tests to run; empty: every registered lab test
  std::uint64_t seed = 1;          ///< simulations and noise
  bool quick = false;
  int threads = 1;
  int repeats = 20;                ///< n of a synthetic measurement without simulated spread, (c)
  double relative_sd = 0.0;        ///< sigma / |v| where the simulation gives no spread, (c); 0: no sd
  std::filesystem::path runs;      ///< where the lab tests write (they name the effect's keys)
  /// Per lab test, `--set` overrides applied before the effects' (the setup both sides share).
  std::map<std::string, std::vector<std::string>> sets;
  bool show_progress = false;
};

struct SynthResult {
  MeasurementSet measurements;
  std::map<std::string, nlohmann::json> results;  ///< result.json per lab test run
  std::vector<std::string> missing;               ///< "test.observable: why", observables without a value
};

/// Runs the tests and draws the noise; throws std::invalid_argument for an unknown test.
SynthResult synthesise(const SynthOptions& options);

/// The header comment of a synthetic file: how it was made, without the effects.
std::string synth_header(const SynthOptions& options, const SynthResult& result);

}  // namespace calbench::gap
