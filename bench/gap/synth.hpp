#pragma once
// Synthetic "real" measurements with a withheld effect (issue 8): the virtual lab tests run with the
// effects switched on (bench/gap/effect.hpp), their observables (bench/gap/observables.hpp) get
// measurement noise, and the result is a measurement file that does not name the effects, so a
// diagnosis can be checked blind.
//
// Noise model, per observable with a simulated value v (sd s over the simulation's repeats where it
// has two or more, else none):
//   sd of one synthetic physical repeat   sigma = s                      if the run gives s,
//                                         sigma = relative_sd |v|        otherwise;
//   written mean                          v + N(0, sigma^2 / n),  n = `repeats` physical repeats;
//   written sd, n                         sigma, n.
// So the physical scatter is the model's own, and each mean carries the standard error a campaign of
// n repeats would have. relative_sd defaults to 0.03: the paper's repose sd over its mean, 0.57 /
// 26.45 = 2.2 % (Liu et al., cotton stalk DEM calibration, open access, section 2.4.1), rounded up;
// n defaults to its 20 repeats. The noise stream is seeded from the seed and independent of the
// simulations' streams.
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
  int repeats = 20;                ///< n of each synthetic measurement
  double relative_sd = 0.03;       ///< sigma / |v| where the simulation gives no spread
  std::filesystem::path runs;      ///< where the lab tests write (they name the effect's keys)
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
