#pragma once
// Which unmodelled effect explains the sim-to-real gap, and how far adding it closes the gap
// (the second half of the diagnosis; the first, *where*, is bench/gap/where.hpp).
//
// 1. Baseline: the measured lab tests run at the baseline (or a campaign's calibrated point), and
//    the *where* comparison. The observables that count are those whose measurement has an sd (as
//    in where.hpp); with z_i the normal score of t_i = (y_i - s_i) / sqrt(se_meas,i^2 + se_sim,i^2)
//    at its Welch degrees of freedom (where.hpp),
//      chi2 = sum z_i^2,   rms_z = sqrt(chi2 / n).
//    The baseline runs at its own seed (baseline_seed, default seed + 2000), not the signatures'.
// 2. Signatures (bench/gap/signature.hpp): each candidate effect's tests run at a few values of its
//    parameter with `seed`, their changes taken from a neutral run at that same seed (common random
//    numbers: an effect that only re-measures, like image_threshold, then changes nothing but the
//    measurement). That neutral twin is not the baseline: if one run were both, the residuals
//    (measured - baseline) and every signature (probe - baseline) would carry the baseline's own
//    scatter with one sign, and the effect whose probes scatter most would "explain" it.
// 3. Re-calibration with the effect's parameter free: the predicted simulated value of each
//    observable at theta is the baseline's plus the signature's change from its neutral value,
//      s_i(theta) = s_i + [g_i(theta) - g_i(neutral)],   g_i piecewise linear (signature.hpp),
//    with se_sim,i (and its dof) the baseline's: the effect moves the means only (a probe's se from
//    3-5 repeats is itself off by a third or more, and a fit allowed to move the se would favour the
//    probe with the widest error bars; a real change of spread shows in the confirming run).
//    chi2(theta) = sum z_i(theta)^2 is minimised over the range by a scan of 401 points in the probe
//    coordinate (t or log t) followed by GSL's Brent minimiser on the scan's best cell: a
//    piecewise-linear chi2 of several observables can have several minima, which a bracketing
//    minimiser alone would miss; Brent then finds the kink or the smooth minimum inside the cell. A
//    discrete parameter (a choice, or shape_level's whole steps): chi2 at each probe, the smallest wins.
// 4. Confirming run: for the `confirm` best effects (by the predicted score), the tests run again at
//    theta* with a different seed (confirm_seed); its chi2 is gap_after, the interpolated one is kept
//    as gap_after_predicted. Unconfirmed effects report the predicted one as gap_after. The
//    confirmed score is paired like the signatures: a neutral twin runs at the confirming seed too
//    (RUNS/confirm/neutral/TEST, shared by every confirmed effect; an observation effect's repose
//    run re-measures its piles), and
//      score_confirmed = chi2(neutral twin at confirm_seed) - chi2(theta* at confirm_seed) - 2.
//    (Against the baseline the confirming run would be compared with an independent sample: when the
//    baseline's piles drew a high chi2 by chance, which is when the where-part sees a gap, almost
//    any new sample would score lower.)
// 5. Score: the drop in Akaike's information criterion for one extra parameter (Akaike 1974, "A new
//    look at the statistical model identification"; with Gaussian z, -2 log L = chi2 + const):
//      score = Delta AIC = chi2_before - chi2_after - 2 k,   k = 1 (also for a choice: one parameter).
//    The effect *explains* the gap when score > 0, and *significantly* when score > 10, Burnham &
//    Anderson (2002, "Model selection and multimodel inference", section 2.6): a model 10 AIC units
//    worse has essentially no support. Under no effect, chi2_before - chi2_after of one fitted
//    parameter is about chi2 with 1 degree of freedom, so P(score > 10) = P(chi2_1 > 12) = 5e-4 per
//    effect, about 0.6 % for the 11 of the catalogue together: a control almost never has one.
//    Effects are ranked by score (confirmed, i.e. paired at the confirming seed, or predicted),
//    highest first.
// 6. How far: z before and after per observable, and the totals before and after with the
//    replicate standard error of chi2 by the delta method on the simulated values' standard errors
//    (the measurement is held fixed: this is the uncertainty from the simulations),
//      se(chi2) = sqrt(sum_i (2 z_i z'_i / sigma_i)^2 (se_sim,i^2 + se_shift,i^2)),
//      sigma_i = sqrt(se_meas,i^2 + se_sim,i^2),
//    z'_i = dz/dt at t_i (1 for normal t), and se(rms_z) = se(chi2) / (2 n rms_z). se_shift,i is the
//    replicate se of a predicted (unconfirmed) value's signature change (signature.hpp
//    shift_standard_error: paired over same-seed repeats where the probes have them), 0 for a value
//    a run gave: a predicted gap_after is as uncertain as the probes it is read from. It is kept out
//    of sigma_i, so it cannot lower chi2_after: an effect with noisy probes would otherwise "explain"
//    a gap by widening its own error bars (with a large gap, dividing z^2 by (1 + se_shift^2 /
//    sigma^2) is worth more than any fitted shift), and the score would reward noise. The
//    confirming run is what takes the probes' noise out of the score.
// 7. Selection beyond the best: when the gap is large, an effect that moves the same observables
//    only a little can still score far above 10 on its own (it takes a bite out of a chi2 of
//    thousands), though it adds nothing once the best one is in. So effects are selected forward
//    (stepwise by AIC): the best, if significant; then, with the chosen ones' changes applied
//    (the first's confirmed comparands, later ones' predicted, signatures added as independent
//    shifts), each remaining effect is re-calibrated again and the one with the highest score
//    given the selected ones joins if that score is > 10; until none does. `selected` marks them,
//    `score_given_selected` is the score given those selected before (for an unselected effect:
//    given all selected ones).
// 8. Verdict: "no significant gap" if no test is implausible in the where-part; otherwise the
//    selected effects by name, or "no effect in the catalogue explains the gap".
//
// Runs go under DiagnoseOptions::runs: baseline/TEST, signature/EFFECT/VALUE/TEST,
// confirm/EFFECT/VALUE/TEST, each reused when its result.json was made with the same inputs.
// How well the method does blind, on synthetic data with a withheld effect: bench/gap/validation.hpp
// and docs/validation.md.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench/gap/consistency.hpp"
#include "bench/gap/effect.hpp"
#include "bench/gap/measurements.hpp"
#include "bench/gap/signature.hpp"
#include "bench/gap/where.hpp"

namespace calbench::gap {

constexpr double significant_score = 10.0;

/// One counted observable: the measurement and a simulated value with their standard errors.
struct Comparand {
  std::string test, observable;
  double measured = 0.0, measured_se = 0.0;
  double simulated = 0.0;
  std::optional<double> simulated_se;
  std::optional<double> measured_dof, simulated_dof;  ///< of each se (where.hpp); nullopt: exact
  /// The replicate se of the signature changes predict() added to `simulated` (signature.hpp
  /// shift_standard_error; several in quadrature); 0 for a simulated value. Counted in the se of the
  /// total (method 6), not in sigma: see there.
  double shift_se = 0.0;
  double sigma() const;  ///< sqrt(se_meas^2 + se_sim^2)
  double t() const;      ///< (measured - simulated) / sigma
  std::optional<double> dof() const;  ///< Welch's, of t
  double z() const;      ///< t's normal score (where.hpp)
};

/// The counted residuals of a where-report as comparands (in its order).
std::vector<Comparand> comparands(const WhereReport& where);

/// chi2, rms z, n and the delta-method se of chi2 (and of rms z) of a set of comparands.
struct GapTotal {
  double chi2 = 0.0, rms_z = 0.0;
  int n = 0;
  double se = 0.0;        ///< of chi2
  double rms_z_se = 0.0;  ///< of rms_z
};
GapTotal total_gap(const std::vector<Comparand>& comparands);

/// `baseline` with the simulated values moved along `signature` to `theta` (method 3 above);
/// observables of tests the effect does not touch are unchanged.
std::vector<Comparand> predict(const Signature& signature, const std::vector<Comparand>& baseline,
                               const EffectValue& theta);

/// The re-calibration of one effect: the value that minimises chi2 and the predicted comparands there.
struct Recalibration {
  EffectValue value;
  double chi2 = 0.0;
  std::vector<Comparand> predicted;
};
Recalibration recalibrate(const Signature& signature, const std::vector<Comparand>& baseline);

/// chi2_before - chi2_after - 2 (method 5).
double aic_score(double chi2_before, double chi2_after);

struct ObservableShift {
  std::string test, observable;
  double z_before = 0.0, z_after = 0.0;          ///< z_after: confirmed where confirmed, else predicted
  std::optional<double> z_after_predicted;
};

struct RankedEffect {
  std::string effect, stage, parameter, unit;
  EffectValue value;            ///< theta*
  double score = 0.0;
  bool explains = false;        ///< score > 0
  bool significant = false;     ///< score > significant_score
  bool confirmed = false;       ///< gap_after is from a confirming run
  GapTotal gap_before, gap_after, gap_after_predicted;
  /// The neutral twin at the confirming seed: the confirmed score's "before" (method 4).
  std::optional<GapTotal> confirm_reference;
  std::vector<ObservableShift> observables;  ///< every counted observable
  std::vector<std::string> moved;  ///< observables the effect moves, with z before -> after
  std::string note;                ///< e.g. "touches no measured test", or why the confirmation failed
  std::vector<Comparand> after;    ///< the comparands behind gap_after
  bool selected = false;           ///< chosen by the forward selection (method 7)
  std::optional<double> score_given_selected;
};

/// The ranking entry of one effect from its signature (and, if given, the comparands of its
/// confirming run at the re-calibrated value), before ranking.
/// `reference`: the comparands of the neutral twin at the confirming seed (method 4); with it the
/// confirmed score is chi2(reference) - chi2(confirmed) - 2.
RankedEffect assess(const Signature& signature, const std::vector<Comparand>& baseline,
                    const std::optional<std::vector<Comparand>>& confirmed = std::nullopt,
                    const std::optional<std::vector<Comparand>>& reference = std::nullopt);
/// Sorts by score, highest first (ties: by name).
void rank(std::vector<RankedEffect>& ranking);
/// Method 7 on a ranked list: marks `selected` and fills `score_given_selected`.
void select_forward(std::vector<RankedEffect>& ranking, const std::vector<Signature>& signatures);
/// Item 8 above.
std::string verdict(const WhereReport& where, const std::vector<RankedEffect>& ranking);

struct DiagnoseOptions {
  /// Candidate effects by name; empty: the whole catalogue; {"none"}: no candidate (the where-part only).
  std::vector<std::string> effects;
  std::vector<std::string> tests;    ///< only these measured tests (empty: every measured one)
  int confirm = 2;                   ///< confirming runs for the top K effects (0: none)
  std::uint64_t seed = 1;            ///< signatures and their neutral twin
  std::optional<std::uint64_t> confirm_seed;  ///< default: seed + 1000
  std::optional<std::uint64_t> baseline_seed; ///< the baseline run's (residuals); default: seed + 2000
  bool quick = false;
  int threads = 1;
  std::vector<double> fractions{1.0 / 3.0, 1.0};  ///< probe rule of signature.hpp
  std::filesystem::path runs;        ///< the run cache (required)
  /// Baseline results given instead of run (`--results`, a campaign's verification runs); tests
  /// missing here are run. The signature's neutral probe of such a test is still run at `seed`
  /// unless the given result came from exactly that run.
  std::map<std::string, nlohmann::json> baseline;
  /// false: a measured test missing from `baseline` is not run but listed as missing (`--results`).
  bool run_missing_baseline = true;
  /// Per test, a config file and --set overrides that define the baseline (a campaign's point).
  std::map<std::string, std::string> config_files;
  std::map<std::string, std::vector<std::string>> sets;
  /// The config keys a campaign calibrated (its factors): their roles in the parameter check
  /// (consistency.hpp).
  std::set<std::string> calibrated;
  bool show_progress = false;
  std::function<void(const std::string&)> log;  ///< progress lines ("signature tilt_rate=4 incline"), if set
};

struct Diagnosis {
  std::string source;  ///< the measurement set's
  WhereReport where;
  std::vector<ParameterCheck> consistency;         ///< the model's parameters against their measurements
  std::map<std::string, nlohmann::json> baseline;  ///< result.json per test
  std::vector<Comparand> counted;                  ///< the baseline comparands
  GapTotal gap_before;
  std::vector<Signature> signatures;
  std::vector<RankedEffect> ranking;  ///< ranked
  std::string verdict;
  std::uint64_t seed = 1, confirm_seed = 1001, baseline_seed = 2001;
};

/// `--set TEST:KEY=VALUE` arguments into per-test overrides (DiagnoseOptions::sets); throws
/// std::invalid_argument naming the argument for a bad form or an unknown lab test (the key itself
/// is checked by the lab test's run). `option` names the command's option in messages.
std::map<std::string, std::vector<std::string>> parse_test_sets(const std::vector<std::string>& arguments,
                                                                const std::string& option);

/// The whole diagnosis, without the command line; throws std::invalid_argument for an unknown
/// effect or test, or options.runs empty.
Diagnosis diagnose(const MeasurementSet& measured, const DiagnoseOptions& options);

/// Makes (or finds cached) one group of the runs that every diagnosis with these options shares,
/// exactly as diagnose() makes them (same folders, inputs and seeds), so that separate processes
/// can make them at once and a diagnosis afterwards finds them all cached: "baseline:TEST" (at the
/// baseline seed), "neutral:TEST" (the signatures' twin) or "signature:EFFECT" (its probes of
/// those of `tests` it touches, after their neutral twins). `gap validate --jobs` runs these in
/// parallel before its first case. Throws std::invalid_argument naming a malformed part.
void prepare_shared_run(const std::string& part, const std::vector<std::string>& tests, const DiagnoseOptions& options);

/// The baseline a campaign folder (bench/campaign/) gives its test: its config file and sets, its
/// optimum's factor values as --set overrides, and, if the database holds done verification runs at
/// that optimum, their results merged into one result.json (samples and repeats of all runs).
/// Throws std::invalid_argument naming the folder if it has no analysis or no optimum.
struct CampaignBaseline {
  std::string test;
  std::string config_file;
  std::vector<std::string> sets;
  std::vector<std::string> calibrated;  ///< the factors' config keys
  std::optional<nlohmann::json> verification;
  int verification_runs = 0;
  std::string summary;  ///< one line for the terminal
};
CampaignBaseline campaign_baseline(const std::filesystem::path& folder);

/// where_json() plus {"consistency": [...] (consistency_json), "ranking": [...], "signatures": {EFFECT: ...}, "verdict", "gap_before":
/// {chi2, rms_z, n, se}, "seed", "confirm_seed", "significant_score"}.
nlohmann::json diagnosis_json(const Diagnosis& diagnosis);
/// The ranking table with the evidence, for the terminal (after where_table()).
std::string ranking_table(const Diagnosis& diagnosis);

}  // namespace calbench::gap
