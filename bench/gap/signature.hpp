#pragma once
// Signatures of the unmodelled effects (the "which" of the diagnosis): how each observable of the lab tests an
// effect touches moves with the effect's parameter, from a few simulations around the baseline with
// the baseline's seed (common random numbers, so the differences between probes are the effect's,
// not the replicate noise's).
//
// Probe rule, for a number parameter with neutral value t0 and sensible range [low, high]: on each
// side of t0 that has room, the values t0 + f (end - t0) for f in `fractions` (default 1/3 and 1: a
// near probe and the end of the range). A factor (unit "1", neutral 1, low > 0: lift_speed,
// tilt_rate, drop_height) is probed in log t instead, t = t0 (end / t0)^f, so x4 and x1/4 are one
// step each. A choice parameter: every choice. A value the effect's overrides reject for one of its
// tests (a shape level past the finest, a half level step) is not probed: it is rounded to a whole
// number if that one is accepted (so shape_level is probed at whole steps only), else dropped; such
// a parameter is "discrete" and is re-calibrated over its probes only, like a choice.
//
// Between probes each observable is interpolated PIECEWISE LINEARLY in the probe coordinate (t, or
// log t for a factor) through the neutral value and the probes; outside them it is held at the end
// value (the range ends are probes, so this only happens for a probe that was dropped). Piecewise
// linear rather than a quadratic through three points: it passes through every simulated value,
// cannot overshoot between them, and stays monotone where the simulations are, which a parabola
// through a noisy middle point does not.
//
// Runs are cached in a folder: the one function run_or_reuse() below is used by the baseline, the
// signatures, the confirming runs and `gap synth`.
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench/gap/effect.hpp"
#include "bench/gap/observables.hpp"
#include "bench/lab/lab_test.hpp"

namespace calbench::gap {

/// Runs lab test `test` into `options.out`, or returns the result.json already there if it was
/// written by the same test with the same --set overrides (in order), seed, fidelity, thread count
/// (a pile depends on it, so same-seed runs pair only at one) and config file; a result.json that
/// differs in any of these is run again (and replaced). So a re-run of a
/// diagnosis, or many diagnoses against one baseline, pays for each simulation once. A run that
/// failed (the lab test threw: a pile the images cannot measure, a stalk that never slides) leaves
/// `failed.json` with the same inputs and its message, and the same call throws that message again
/// without simulating: a validation suite otherwise re-ran every failing probe in every case.
nlohmann::json run_or_reuse(const std::string& test, const lab::LabRunOptions& options);

/// True when `effect`'s probes of `test` re-measure the neutral probe's simulated state instead of
/// simulating again: an observation effect on the repose test, whose photographs are taken again of
/// the neutral run's piles (measurement.piles_from, bench/lab/repose.hpp). Exactly what common random
/// numbers gave before (same seed, same piles), at the cost of the images alone: at default
/// fidelity a 5-pile probe is ~15 min of CPU, its re-measurement seconds.
bool remeasures(const Effect& effect, const std::string& test);

/// The key of an observable in a signature: "test.observable".
std::string observable_key(const std::string& test, const std::string& observable);

/// One simulation point of a signature: the parameter's value and the scalar observables of every
/// lab test the effect touches, keyed by observable_key(). An observable a run could not give (a fit
/// that needed more points) is absent from that probe.
struct SignatureProbe {
  EffectValue value;
  std::map<std::string, SimulatedValue> observables;
  std::vector<std::string> rejected;  ///< "test: why" for tests whose run failed at this value
};

struct Signature {
  std::string effect, stage;
  EffectParameter parameter;
  std::vector<std::string> tests;    ///< the measured lab tests it touches (the others are unchanged)
  bool log_scale = false;            ///< a factor: probed and interpolated in log of the value
  bool discrete = false;             ///< a choice, or a number probed at accepted values only
  std::vector<SignatureProbe> probes;  ///< the neutral value first; numbers then in ascending order
  std::vector<std::string> notes;    ///< probes not taken and why
  const SignatureProbe& neutral() const { return probes.front(); }
};

/// The probe values of a number parameter by the rule above, neutral excluded, in ascending order
/// (before any rounding or rejection by the effect's overrides).
std::vector<double> probe_values(const EffectParameter& parameter, const std::vector<double>& fractions);
/// True for a factor probed in log scale (unit "1", neutral 1, low > 0).
bool is_factor(const EffectParameter& parameter);

/// The interpolated value (and its standard error, interpolated alike where every probe has one) of
/// `key` at `theta` along a numeric signature; nullopt if no probe has the observable. For a
/// discrete signature `theta` must be one of its probes' values.
std::optional<SimulatedValue> interpolate(const Signature& signature, const std::string& key, const EffectValue& theta);

/// The standard error of the signature's change from its neutral probe, interpolate(theta) -
/// interpolate(neutral): the change is a combination sum_j c_j g_j of probe values (the two probes
/// around theta with the interpolation's weights, minus the neutral probe). Its replicate noise is
/// what predict() adds to a baseline besides the change itself. Where every probe in the
/// combination has per-repeat samples of one length n >= 2 (same seed, so repeat k shares its random
/// numbers across probes): the se of the paired combination, sd_k(sum_j c_j x_jk) / sqrt(n), which
/// is as small as common random numbers make it (0 for an effect that only re-measures the same
/// piles the same way). Otherwise the probes are taken as independent, sqrt(sum_j c_j^2 se_j^2);
/// nullopt if a probe in it has no se. 0 at theta = neutral.
std::optional<double> shift_standard_error(const Signature& signature, const std::string& key, const EffectValue& theta);

/// What signature runs need to know about the baseline.
struct SignatureRunOptions {
  std::filesystem::path runs;  ///< cache root: RUNS/signature/EFFECT/VALUE/TEST
  std::uint64_t seed = 1;      ///< the baseline's
  bool quick = false;
  int threads = 1;
  std::vector<double> fractions{1.0 / 3.0, 1.0};
  /// Per test, a config file and --set overrides of the baseline itself (a campaign's calibrated
  /// point), applied before the effect's.
  std::map<std::string, std::string> config_files;
  std::map<std::string, std::vector<std::string>> sets;
  /// The baseline's result.json per test: the neutral probe, not run again (the neutral value
  /// reproduces the baseline exactly; tests/bench/test_gap_effects.cpp). A test the effect touches
  /// that is missing here is run at the neutral value too.
  std::map<std::string, nlohmann::json> neutral_results;
  bool show_progress = false;
};

/// The --set overrides of `test` with `effect` at `value` on top of the baseline's own sets.
std::vector<std::string> probe_sets(const Effect& effect, const EffectValue& value, const std::string& test,
                                    const SignatureRunOptions& options);
/// The folder name of a value: its config text without quotes ("1.5874010519681994", "epsd").
std::string value_folder(const EffectValue& value);

/// Measures the signature of `effect` on the lab tests among `tests` it touches (normally those with
/// counted measurements); an effect touching none of them gets a signature with the neutral probe only.
Signature measure_signature(const Effect& effect, const std::vector<std::string>& tests,
                            const SignatureRunOptions& options);

/// {effect, stage, parameter, unit, tests, log_scale, discrete, notes, probes: [{value, observables:
/// {KEY: {value, standard_error}}}]}
nlohmann::json signature_json(const Signature& signature);

}  // namespace calbench::gap
