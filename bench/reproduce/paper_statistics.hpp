#pragma once
// The statistics stage of `calbench reproduce`: the paper's Table 3 (EDEM's repose angles) through
// calbench's response-surface engine, every number set beside the one the paper prints (Table 4,
// the fit statistics, eq. (10), Figure 9's minimum, eq. (11)'s optimum). Source: "Calibration and
// Test of Contact Parameters between Chopped Cotton Stalks Using Response Surface Methodology".
#include <optional>
#include <string>
#include <vector>

#include "bench/paper/paper_data.hpp"
#include "calibration/optimize/optimizer.hpp"
#include "calibration/rsm/analysis.hpp"

namespace calbench::reproduce {

/// One printed number and calbench's value for it. `agrees` means the computed value, rounded to
/// the digits the paper prints, equals the printed one (for "<0.0001", that it is below 0.0001).
struct Comparison {
  std::string table;     ///< "Table 4", "Table 4 fit", "eq. (10)", "Figure 9", "section 3.2"
  std::string item;      ///< e.g. "X1 ss"
  std::string printed;   ///< as the paper prints it
  double computed = 0;
  bool agrees = false;
};

struct PaperStatistics {
  calibration::Analysis analysis;               ///< full quadratic, alpha snapped to 8^(1/4)
  calibration::Analysis reduced;                ///< backward elimination (alpha out 0.10, hierarchical)
  calibration::OptimizationResult optimization; ///< target 26.45 within eq. (11)
  double paper_optimum_prediction = 0;          ///< eq. (10) as calbench fits it, at (0.45, 0.47, 0.16)
  double x1_minimum_coded = 0, x1_minimum_deg = 0;  ///< Figure 9: minimum of the X1 curve
  std::vector<Comparison> comparisons;
  int agreeing() const;
};

/// Runs the stage on the paper's data (`folder` empty: the embedded default).
PaperStatistics paper_statistics(const paper::PaperData& paper, const std::string& folder = {},
                                 std::uint64_t seed = 1);

/// True if `computed`, rounded to as many decimals as `printed` has, equals `printed`; "<X" means
/// computed < X. Decimals are counted in the printed text, so "4.70" asks for two.
bool agrees_to_printed_digits(const std::string& printed, double computed);

}  // namespace calbench::reproduce
