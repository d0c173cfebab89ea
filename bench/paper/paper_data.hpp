#pragma once
// The paper's numbers as typed objects, read from the embedded data/cotton_stalk files (or from a
// folder of edited copies). Source: "Calibration and Test of Contact Parameters between Chopped
// Cotton Stalks Using Response Surface Methodology" (open access); sections named per field.
#include <string>
#include <vector>

#include "calibration/design/factor.hpp"
#include "calibration/rsm/polynomial.hpp"

namespace calbench::paper {

struct Table1 {  ///< Table 1: fixed inputs, SI
  double stalk_density, stalk_youngs_modulus, stalk_poisson_ratio;
  double steel_density, steel_youngs_modulus, steel_poisson_ratio;
  double stalk_steel_restitution, stalk_steel_static_friction, stalk_steel_rolling_friction;
};

struct FitStatistics {  ///< printed under Table 4
  double r2, r2_adj, r2_pred, cv_percent, adeq_precision;
};

struct Measurement {  ///< a physical measurement (section 2.3); sd and n are 0 where not printed
  std::string unit;
  double mean = 0, sd = 0;
  int n = 0;
  std::string section;
};

struct PaperData {
  Table1 table1;
  std::vector<calibration::Factor> factors;        ///< Table 2: X1..X3, actual value at coded ±1
  std::vector<std::string> factor_parameters;      ///< Table 2: what each factor is
  std::vector<std::vector<double>> factor_levels;  ///< Table 2: the five printed levels
  double alpha_exact = 0;                          ///< rotatable alpha, 8^(1/4)
  int center_points = 0;
  FitStatistics table4_fit;
  calibration::PolynomialModel eq10;               ///< eq. (10), actual units
  double target_deg = 0;                           ///< eq. (11)
  std::vector<calibration::Factor> bounds;         ///< eq. (11)
  std::vector<double> optimum;                     ///< section 3.2: (0.45, 0.47, 0.16)
  std::vector<double> verification_deg;            ///< section 3.2: five EDEM runs
  double verification_mean_deg = 0;
  Measurement repose_angle;                        ///< section 2.4.1: 26.45 ± 0.57, n = 20
  std::vector<std::string> notes;                  ///< the paper's own inconsistencies
};

/// Reads the paper's data. `folder` empty: the embedded default; otherwise a folder with the same
/// files as data/cotton_stalk (e.g. written by `calbench data export`).
PaperData load_paper_data(const std::string& folder = {});

/// The text of one of the paper's files (e.g. "table3_ccd.csv"), embedded or from `folder`, and
/// the name to use for it in messages.
struct SourceText {
  std::string name, text;
};
SourceText paper_file(const std::string& file, const std::string& folder = {});

}  // namespace calbench::paper
