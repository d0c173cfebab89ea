#pragma once
// The blind check of the sim-to-real gap diagnosis, on data with a withheld effect:
// synthetic "real" data are made with one effect of the catalogue switched on (bench/gap/synth.hpp),
// the diagnosis (bench/gap/diagnose.hpp) is given only the measurement file, and its answer is
// scored against the effect that was withheld.
//
// Cases. Every effect of the catalogue that touches a measured test, at two strengths, plus
// `controls` cases with no effect:
//   - a number parameter with neutral t0 and sensible range [low, high] is moved towards the end of
//     the range farther from t0 (the upper one on a tie), to t0 + f (end - t0) for f = 1/2 ("half")
//     and f = 1 ("full"); a factor (signature.hpp is_factor(): lift_speed, tilt_rate, drop_height)
//     in log t, t0 (end / t0)^f, as the signatures probe it. Half is deliberately not one of the
//     signatures' probes (1/3 and 1), so the interpolation between probes is checked too; full is
//     the range's end, which is one. A value the effect's overrides reject for a measured test (a
//     half level step) is rounded to a whole number if that one is accepted, else the case is
//     dropped with a note (shape_level +2 from the quick density test's medium level: there is no
//     level finer than paper).
//   - a choice: each non-neutral choice ("choice").
// The measured tests are the same for every case (`tests`, else every lab test an effect of the
// catalogue touches), and so are the diagnosis' candidates (`candidates`, else the whole
// catalogue): neither may depend on the hidden effect, or the diagnosis would not be blind.
//
// Seeds. The baseline and the signatures use `seed` (shared by all cases: signatures are paid for
// once); case c's simulations and noise use splitmix64(splitmix64(seed) ^ fnv1a(c.id)), so a case
// keeps its seed whatever else is in the suite, and a physical repeat never shares the baseline's
// random stream. Controls are "control-1" ... "control-N", each its own seed.
//
// The diagnosis' answer is its top-ranked effect if that one is significant (Delta AIC > 10,
// diagnose.hpp), else "none" ("no effect explains it"). Scores over the effect cases:
//   top-1 = share of cases whose answer is the hidden effect,
//   top-2 = share whose hidden effect is among the first two ranked effects that are significant,
// and the same two over the *detectable* cases only, those where the where-part finds some test
// implausible: a hidden effect that moves no observable past the noise (rolling_model = epsd in
// the plate tests: steady rolling saturates the EPSD spring at the CDT torque) cannot be named from
// these data by max |z|, and "none" is then a right answer, not a miss; yet the ranking pools all
// observables and may still name the hidden effect (moisture at 0.015 J/m^2 in the small suite:
// no single test past |z| = 3 with 3 stalks, yet named), which counts as named, and naming a wrong
// one as a misattribution; all are reported.
// A confusion matrix (rows: hidden effect, and "control"; columns: the answer, with "none"), false
// alarms (controls whose answer is not "none"), and per case the gap removed by the answer,
//   removed = (chi2_before - chi2_after) / chi2_before   (0 when the answer is "none"),
// with chi2_after the confirming run's where there is one (diagnose.hpp step 4), and then, to
// compare like with like, chi2_before the neutral twin's at the confirming seed (the paired
// reference of the confirmed score) rather than the baseline's, which is another sample.
//
// Files under DIR: cases/ID/measurements.toml (what the diagnosis saw), cases/ID/outcome.json
// (written last: a case with one is done and not run again), runs/ (the diagnosis' run cache:
// baseline, signatures, confirming runs, shared by all cases), synth/ID/ (the synthetic runs, which
// name the effect; removed when the case is done unless kept), and the suite's validation.json,
// cases.csv, confusion.csv, confusion.png, summary.txt.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench/gap/diagnose.hpp"
#include "bench/gap/effect.hpp"

namespace calbench::gap {

/// One case: an effect at one strength, or a control.
struct ValidationCase {
  std::string id;        ///< "tilt_rate=4", "control-1": also its folder under DIR/cases/
  std::string effect;    ///< empty for a control
  EffectValue value;     ///< the hidden value (a control: unused)
  std::string strength;  ///< "half", "full", "choice" or "control"
  std::uint64_t seed = 0;
  bool control() const { return effect.empty(); }
};

struct ValidationPlan {
  std::vector<std::string> effects;     ///< hidden effects; empty: every effect touching `tests`
  std::vector<std::string> strengths{"half", "full"};  ///< of numbers; choices always take every one
  std::vector<std::string> tests;       ///< measured lab tests; empty: every test an effect touches
  std::vector<std::string> candidates;  ///< the diagnosis' candidates; empty: the whole catalogue
  int controls = 1;
  std::uint64_t seed = 1;               ///< baseline and signatures; cases' seeds derive from it
  bool quick = false;
  int confirm = 2;                      ///< confirming runs of the diagnosis (DiagnoseOptions::confirm)
  /// Per lab test, `--set` overrides of every run of it, synthetic and diagnostic alike (e.g.
  /// repose: repeats=3, so that a --quick pile has a spread to compare with).
  std::map<std::string, std::vector<std::string>> sets;
};

/// The cases of a plan, in catalogue order then strength, controls last; the measured tests;
/// notes on cases dropped. Throws std::invalid_argument for an unknown effect, test or strength.
struct PlannedSuite {
  std::vector<ValidationCase> cases;
  std::vector<std::string> tests;
  std::vector<std::string> candidates;  ///< resolved (never empty)
  std::vector<std::string> notes;
};
PlannedSuite plan_validation(const ValidationPlan& plan);

/// The case seed rule above.
std::uint64_t case_seed(std::uint64_t seed, const std::string& id);

/// One entry of a diagnosis' ranking, as much as the scores and the tables need.
struct RankedAnswer {
  std::string effect;
  nlohmann::json value;  ///< the re-calibrated theta*
  double score = 0.0;
  bool significant = false;
  bool confirmed = false;
  double chi2_after = 0.0;
  std::optional<double> chi2_reference;  ///< the neutral twin's at the confirming seed, when confirmed
};

/// What the diagnosis answered on one case (read back from outcome.json on a resume).
struct CaseOutcome {
  ValidationCase validation_case;
  std::vector<RankedAnswer> ranking;  ///< best first
  std::vector<std::string> implausible_tests;  ///< the where-part's
  std::string verdict;
  double chi2_before = 0.0;
  int n_observables = 0;
  double seconds = 0.0;       ///< wall time of the case (synthesis and diagnosis)
  std::string answer() const;            ///< top-ranked significant effect, or "none"
  std::vector<std::string> significant() const;  ///< significant effects, best first
  double chi2_after() const;             ///< the answer's chi2_after; chi2_before for "none"
  /// What the answer's chi2_after is compared with: its paired reference where confirmed, else chi2_before.
  double chi2_before_answer() const;
  double gap_removed() const;            ///< (before - after) / before, paired where confirmed; 0 for "none" or no gap
  std::optional<int> hidden_rank() const;  ///< 1-based rank of the hidden effect, if ranked
};

nlohmann::json outcome_json(const CaseOutcome& outcome);
/// Throws std::invalid_argument naming `source` if `j` is not an outcome.
CaseOutcome outcome_from_json(const nlohmann::json& j, const std::string& source);

struct ValidationScores {
  int effect_cases = 0, controls = 0;
  int top1_hits = 0, top2_hits = 0, false_alarms = 0;
  double top1 = 0.0, top2 = 0.0;  ///< shares of effect cases (0 when there are none)
  int detectable_cases = 0, detectable_top1_hits = 0, detectable_top2_hits = 0;
  double detectable_top1 = 0.0, detectable_top2 = 0.0;  ///< shares of the detectable effect cases
  /// Undetectable effect cases (no test implausible) that the ranking still named correctly, and
  /// those it named a wrong effect for (a misattribution: "none" was the answer to give).
  int undetectable_named = 0, undetectable_misattributed = 0;
  std::vector<std::string> rows;     ///< hidden effects in case order, then "control"
  std::vector<std::string> columns;  ///< candidates in catalogue order, then "none"
  std::map<std::string, std::map<std::string, int>> confusion;  ///< rows x columns, every cell present
  double gap_removed_median = 0.0, gap_removed_mean = 0.0;      ///< over effect cases
  int gap_removed_n = 0;
};

/// The scores of a set of outcomes; `candidates` are the confusion matrix's columns (an answer
/// outside them gets a column too).
ValidationScores score_validation(const std::vector<CaseOutcome>& outcomes, const std::vector<std::string>& candidates);

/// {"cases": [...], "top1", "top2", "confusion": {"rows", "columns", "counts": {ROW: {COL: n}}},
///  "false_alarms", "gap_removed": {"median", "mean", "n"}, "counts": {...}, "failed": [{id, error}]}
/// `failed`: cases that could not be run, with why (they are in no score).
using FailedCases = std::vector<std::pair<std::string, std::string>>;
nlohmann::json validation_json(const std::vector<CaseOutcome>& outcomes, const ValidationScores& scores,
                               const FailedCases& failed = {});
/// One row per case: id, effect, value, strength, seed, answer, hit, hidden rank, score, chi2s, removed.
std::string cases_csv(const std::vector<CaseOutcome>& outcomes);
/// The confusion matrix: header "hidden,COL...", one line per row.
std::string confusion_csv(const ValidationScores& scores);
/// A text summary: the scores, the confusion matrix as a table, the cases.
std::string validation_summary(const std::vector<CaseOutcome>& outcomes, const ValidationScores& scores,
                               const FailedCases& failed = {});
/// The gnuplot script of the confusion heat map (counts as labels), plotting `data_name`, a file
/// holding confusion_plot_data().
std::string confusion_plot_script(const ValidationScores& scores, const std::string& data_name);
/// The matrix as gnuplot "matrix" data: one line per row, counts separated by spaces.
std::string confusion_plot_data(const ValidationScores& scores);

struct ValidationRunOptions {
  ValidationPlan plan;
  std::filesystem::path out;   ///< DIR
  int threads = 1;
  bool keep_runs = false;      ///< keep DIR/synth/ID
  std::function<void(const std::string&)> log;  ///< progress lines, if set
};

/// The options of every case's diagnosis (DIR/runs, the plan's seed, fidelity, sets, candidates).
DiagnoseOptions case_diagnose_options(const PlannedSuite& suite, const ValidationRunOptions& options);
/// The runs every case shares, as prepare_shared_run() parts, in two phases: the baselines and the
/// signatures' neutral twins of the suite's tests, then each candidate's signature (which needs the
/// twins). Each phase's parts are independent, so `--jobs` makes them at once.
std::vector<std::vector<std::string>> shared_run_phases(const PlannedSuite& suite);
void prepare_validation_run(const std::string& part, const PlannedSuite& suite, const ValidationRunOptions& options);

/// Runs one case (synthesis, then the blind diagnosis against DIR/runs) unless DIR/cases/ID/outcome.json
/// exists, and returns its outcome.
CaseOutcome run_validation_case(const ValidationCase& c, const PlannedSuite& suite, const ValidationRunOptions& options);

/// The outcome of a done case, if DIR/cases/ID/outcome.json exists.
std::optional<CaseOutcome> finished_case(const std::filesystem::path& out, const ValidationCase& c);

/// Writes validation.json, cases.csv, confusion.csv, confusion.png (if gnuplot can), summary.txt
/// into `out`; returns the JSON.
nlohmann::json write_validation(const std::filesystem::path& out, const std::vector<CaseOutcome>& outcomes,
                                const ValidationScores& scores, const FailedCases& failed = {});

/// The plan as JSON (DIR/plan.json), so a resume with different settings is refused rather than
/// mixed with the old cases.
nlohmann::json plan_json(const ValidationPlan& plan, const PlannedSuite& suite);

}  // namespace calbench::gap
