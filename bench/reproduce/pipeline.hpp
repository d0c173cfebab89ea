#pragma once
// The simulation stages of `calbench reproduce`, after the statistics of the paper's own tables
// (paper_statistics.hpp): the paper's chain of Liu et al., "Calibration and Test of Contact
// Parameters between Chopped Cotton Stalks Using Response Surface Methodology" (open access), run
// by calbench on the embedded default data:
//
//   lab           every registered single-particle lab test but the campaign's own (section 2.3),
//                 each into OUT/lab/NAME (`calbench run NAME`'s folder); a folder whose result.json
//                 is there at the same fidelity is kept, so a second reproduce continues
//   campaign      the repose CCD (data/campaigns/cotton_stalk_repose.toml, or its _quick variant)
//                 into OUT/campaign (section 2.5; resumes as `campaign run` does)
//   verification  the analysis and optimum of the done runs (sections 3.1-3.2, eq. (11)), stored as
//                 `campaign analyze` stores it (the database and OUT/campaign/analysis.json, so
//                 `campaign verify` and `campaign status` work on the folder), then the verification
//                 runs at the optimum; runs already in the database are reused
//   gap           the sim-to-real gap diagnosis (bench/gap/diagnose.hpp) of the paper's measurements
//                 (bench/gap/measurements.hpp, `paper`) against this reproduce's simulations: the lab
//                 results OUT/lab/TEST/result.json and the campaign's test at its calibrated point
//                 (its verification runs), i.e. `calbench gap diagnose paper --results OUT/lab
//                 --campaign OUT/campaign`; no baseline is run, only the candidate effects' signature
//                 and confirming runs, cached in OUT/campaign/gap/runs (a resume reuses them). The
//                 JSON goes to OUT/campaign/gap/diagnosis.json (bench/report/report.hpp
//                 gap_diagnosis_file), where the report reads it.
//   report        OUT/report.html and OUT/report.pdf (bench/report/report.hpp)
//
// Through the libraries only (bench/lab, bench/campaign, bench/report): no shell. Each stage
// returns its record as JSON for reproduce --json; a stage that fails records its error and the
// later stages run on what there is.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace calbench::reproduce {

/// The embedded campaigns reproduce runs by default.
inline constexpr const char* default_campaign = "campaigns/cotton_stalk_repose.toml";
inline constexpr const char* quick_campaign = "campaigns/cotton_stalk_repose_quick.toml";

struct PipelineOptions {
  std::filesystem::path out;
  bool quick = false;
  std::uint64_t seed = 1;        ///< base seed of the lab tests
  std::string campaign_file;     ///< empty: default_campaign (quick_campaign with quick)
  std::optional<std::vector<std::string>> lab_tests;  ///< none: every registered test but the campaign's
  int jobs = 0;                  ///< campaign runs at once; 0: cores / threads per run
  int threads = 1;               ///< OpenMP threads of each lab test
  bool pdf = true;
  std::string paper_data;        ///< folder of edited copies of data/cotton_stalk; empty: embedded
  /// Candidate effects of the gap stage: none given, the whole catalogue; an empty list, only where
  /// the gap lies (no simulation).
  std::optional<std::vector<std::string>> gap_effects;
  bool show_progress = true;     ///< the lab tests' and the runner's progress lines on stderr
  std::function<void(const std::string&)> log = [](const std::string&) {};  ///< one line per step
};

/// The lab tests reproduce runs: `requested`, or every registered one except `campaign_test`.
/// Throws std::invalid_argument naming an unknown test.
std::vector<std::string> lab_test_names(const std::optional<std::vector<std::string>>& requested,
                                        const std::string& campaign_test);

/// The campaign file the options name (the default one for their fidelity).
std::string campaign_file(const PipelineOptions& options);

/// Keys: tests [{name, status ("done" | "kept" | "failed"), dir, quantity, symbol, unit, mean, sd, n,
/// input, difference, wall_seconds, error}], done, kept, failed.
nlohmann::json run_lab_stage(const PipelineOptions& options, const std::vector<std::string>& tests);

/// Keys: folder, file, test, quick, launched, done, failed, reset_running, wall_seconds,
/// counts {pending, running, done, failed, total}, error.
nlohmann::json run_campaign_stage(const PipelineOptions& options);

/// Keys: analysed, r2, r2_adj, r2_pred, model (coded equation), optimum {factors, coded, predicted,
/// desirability}, target, runs [{run_id, seed, status, response, relative_error}], launched, done,
/// failed, mean, sd, relative_error_of_mean, mean_absolute_relative_error, error.
nlohmann::json run_verification_stage(const PipelineOptions& options);

/// Keys: file (the diagnosis JSON), measurements (their source), results (the lab folder), campaign
/// (the baseline it gave, or why none), tests [{test, implausibility (or null), implausible, worst}],
/// implausible (names), compared (residuals), missing (count), ranking (the best three {effect,
/// score, significant}; null when only the where part ran), verdict, error. The file holds the JSON
/// of `calbench gap diagnose --json` plus measurements, results and campaign.
nlohmann::json run_gap_stage(const PipelineOptions& options);

/// Keys: html, pdf (or null), pdf_skipped, images, bytes, sections, notes, error.
nlohmann::json run_report_stage(const PipelineOptions& options, const std::vector<std::filesystem::path>& lab_dirs);

}  // namespace calbench::reproduce
