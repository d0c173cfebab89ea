#pragma once
// The response-surface analysis of one response of a table of runs, as Design-Expert does it:
// fit a polynomial in coded factors by least squares, ANOVA with partial sums of squares, Lack of
// Fit against Pure Error, fit statistics, optional backward elimination, the model in coded and in
// actual units, residual diagnostics, canonical analysis.
//
// Factor columns and their coding, decided in this order:
//  1. Columns: `factor_columns` if given; otherwise the names of the table's `# factor` comment
//     lines if it has any; otherwise every column except the response, the meta columns (run,
//     std_order, run_order, point_type, block; any case) and every column named after the
//     response with a '_' suffix (Y_sd, Y_n: statistics of the response, not factors). Any other
//     non-factor column (a second response, say) must be excluded by giving `factor_columns`.
//  2. Coding: if `ranges` is non-empty it gives the factors (low/high = actual values at coded
//     -1/+1, matched to the columns by name) and `coded_input` says whether the columns hold
//     coded values (ranges then only serve the actual-units model) or actual values (coded with
//     the ranges). If `ranges` is empty and the table has `# factor NAME low=L high=H` lines (the
//     design files of `calbench rsm design`), the columns are in ACTUAL units coded by those lines;
//     `# coding NAME low=L high=H` lines (`rsm design --coded`) say the columns are coded and give
//     the actual ranges; either way the file decides, whatever `coded_input` says. Otherwise the
//     columns must be coded (`coded_input` true) and the actual-units model equals the coded one
//     (factors with low = -1, high = +1). Ranges that contradict the file's lines (`coded_input`
//     true for a `# factor` file, false for a `# coding` file) are an error.
//  3. `snap_alpha`: after coding, every value whose magnitude rounds, to 2 decimals, to that of
//     `snap_alpha` is replaced by +-snap_alpha exactly (papers print 1.68179 as 1.68).
#include <optional>
#include <string>
#include <vector>

#include "calibration/design/factor.hpp"
#include "calibration/rsm/anova.hpp"
#include "calibration/rsm/canonical.hpp"
#include "calibration/rsm/diagnostics.hpp"
#include "calibration/rsm/polynomial.hpp"
#include "calibration/rsm/regression.hpp"
#include "calibration/table/data_table.hpp"

namespace calbench::calibration {

struct AnalysisOptions {
  std::string response;                     ///< column of the response; required
  std::vector<std::string> factor_columns;  ///< empty: see rule 1 above
  ModelOrder order = ModelOrder::quadratic;
  std::string terms;                        ///< e.g. "X1,X2,X1X2,X1^2"; empty: all terms of `order`
  bool reduce = false;                      ///< backward elimination by p-value
  double alpha_out = 0.10;                  ///< a term leaves when its p > alpha_out
  bool hierarchical = true;                 ///< never remove a term contained in a remaining one
  bool coded_input = true;                  ///< see rule 2 above
  std::vector<Factor> ranges;
  std::optional<double> snap_alpha;
};

/// Design-Expert's fit statistics (Stat-Ease, "Fit statistics"; Montgomery §10.3, §10.9):
///   std_dev = sqrt(MS_E), cv_percent = 100 std_dev / mean, R^2 = SS_M / SS_T,
///   R^2_adj = 1 - (SS_E / (n - p)) / (SS_T / (n - 1)), PRESS = sum (e_i / (1 - h_i))^2,
///   R^2_pred = 1 - PRESS / SS_T,
///   adeq_precision = (max yhat - min yhat) / sqrt(mean V(yhat)), mean V(yhat) = p sigma^2 / n,
///   the range of predictions at the design points over their average standard error
///   (Design-Expert calls a value above 4 adequate).
struct FitStatistics {
  double std_dev = 0;
  double mean = 0;
  double cv_percent = 0;
  double r2 = 0;
  double r2_adj = 0;
  double r2_pred = 0;
  double press = 0;
  double adeq_precision = 0;
  int runs = 0;
  int parameters = 0;  ///< p, including the intercept
};

struct Analysis {
  std::string response;
  std::vector<Factor> factors;            ///< the coding used (low/high in actual units)
  Eigen::MatrixXd coded_settings;         ///< runs x factors, after snapping
  Eigen::VectorXd y;
  PolynomialModel coded_model;
  PolynomialModel actual_model;
  std::vector<AnovaRow> anova;
  FitStatistics fit;
  std::vector<CoefficientRow> coefficients;  ///< coded units, the final model's terms
  Diagnostics diagnostics;
  CanonicalAnalysis canonical;
  std::vector<std::string> eliminated;    ///< terms removed by backward elimination, in order
  int snapped_values = 0;                 ///< cells changed by snap_alpha
  bool input_was_coded = true;            ///< how the columns were read (rule 2)
};

/// Runs the analysis. Throws std::invalid_argument naming the file and the column, key or value
/// for: a missing or non-numeric column, a factor without a range, ranges for unknown columns,
/// too few runs for the model, aliased terms, a non-positive alpha_out, or a response that is
/// constant.
Analysis analyze(const DataTable& table, const AnalysisOptions& options);

/// The factor coding a table carries in its comments: `# factor NAME low=L high=H` lines (columns
/// in actual units) or `# coding NAME low=L high=H` lines (columns coded). Other `key=value` words
/// on such a line are ignored. Throws std::invalid_argument naming the file and the line for a
/// malformed line, a factor given twice, or both kinds of line in one file.
struct FileCoding {
  std::vector<Factor> factors;  ///< empty if the file has no such lines
  bool columns_coded = false;   ///< true for `# coding` lines
};
FileCoding coding_from_comments(const DataTable& table);

}  // namespace calbench::calibration
