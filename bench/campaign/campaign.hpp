#pragma once
// A calibration campaign as a file says it: which virtual lab test, which of its config keys are
// the factors (with their coding), which design, which response of the test's result, how many
// replicates and which seeds, the target and the verification runs. The procedure is that of
// Liu et al., "Calibration and Test of Contact Parameters between Chopped Cotton Stalks Using
// Response Surface Methodology" (open access), sections 2.5-3.2: a rotatable CCD (alpha = 1.68179,
// 8 factorial + 6 axial + 6 centre runs) over X1-X3 of Table 2, a quadratic response surface,
// optimisation to the measured repose angle 26.45 deg, and 5 verification runs at the optimum.
//
// The campaign file (TOML, read strictly: unknown keys are errors):
//
//   [campaign]   name; test (a lab test of bench/lab/); response (a dotted key of the test's
//                result JSON, e.g. "mean"); response_name (the column name, e.g. "repose_angle_deg");
//                config (a TOML file layered over the test's default, relative to the campaign
//                file; optional); sets (["key=value", ...], layered last); quick (the test's
//                [quick] fidelity); threads (OpenMP threads per run); replicates; seed (base seed:
//                run i of the design gets seed + i - 1).
//   [design]     kind = "ccd" | "bbd" | "factorial" | "pb"; center_points; ccd: alpha (a rule of
//                calibration/design/central_composite.hpp or a number); factorial: levels;
//                pb: runs (0 = the smallest); randomize_seed (0: standard order).
//   [[factor]]   symbol (a column name: letters, digits, '_'), name, key (the dotted config key),
//                low, high (actual values at coded -1 and +1, Table 2's convention).
//   [analysis]   model = "linear" | "2fi" | "quadratic" | "cubic"; reduce; alpha_out.
//   [target]     value; bounds (optional: [low1, high1, low2, high2, ...] in [[factor]] order, actual
//                units, eq. (11) of the paper; default: the factorial box); starts, seed of the optimiser.
//   [verification] runs; seed (base seed of the verification runs).
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "calibration/design/design.hpp"
#include "calibration/rsm/polynomial.hpp"

namespace calbench::campaign {

struct CampaignFactor {
  std::string symbol;  ///< the column name in the database and the model, e.g. "X1"
  std::string name;    ///< e.g. "stalk_stalk_restitution"
  std::string key;     ///< the lab test's config key it sets, e.g. "contact.stalk_stalk.restitution"
  double low = 0;      ///< actual value at coded -1
  double high = 0;     ///< actual value at coded +1
};

struct Campaign {
  std::string source;  ///< where it was read from (in errors)
  std::string name;
  std::string test;
  std::string response = "mean";
  std::string response_name = "Y";
  std::string config_file;  ///< absolute, or empty
  std::vector<std::string> sets;
  bool quick = false;
  int threads = 1;
  int replicates = 1;
  std::uint64_t seed = 1;

  std::string design_kind = "ccd";
  std::string alpha = "rotatable";
  int center_points = 6;
  int levels = 3;
  int pb_runs = 0;
  std::uint64_t randomize_seed = 0;

  std::vector<CampaignFactor> factors;

  calibration::ModelOrder model = calibration::ModelOrder::quadratic;
  std::string model_name = "quadratic";
  bool reduce = false;
  double alpha_out = 0.10;

  std::optional<double> target;
  std::vector<std::pair<double, double>> bounds;  ///< empty: the factorial box
  int optimizer_starts = 64;
  std::uint64_t optimizer_seed = 1;

  int verification_runs = 5;
  std::uint64_t verification_seed = 100001;

  std::vector<calibration::Factor> coding() const;
};

/// Reads a campaign file's text; `source` names it in errors, `base` is the folder relative
/// config paths start from. Throws std::invalid_argument naming the file, key and what was expected.
Campaign parse_campaign(const std::string& text, const std::string& source, const std::filesystem::path& base);
Campaign read_campaign(const std::filesystem::path& file);

/// The design of the campaign, in its run order (one row per design point, replicates not expanded).
calibration::Design make_design(const Campaign& campaign);

/// The embedded default: data/campaigns/cotton_stalk_repose.toml, the paper's CCD.
inline constexpr const char* default_campaign_path = "campaigns/cotton_stalk_repose.toml";

}  // namespace calbench::campaign
