#pragma once
// JSON form of a response-surface analysis (the only place nlohmann-json meets calibration/rsm).
// The key names are a public interface used by scripts and `calbench rsm optimize`:
//   anova         [{source, ss, df, ms, f, p}]  (null where Design-Expert prints nothing)
//   fit           {std_dev, mean, cv_percent, r2, r2_adj, r2_pred, press, adeq_precision, runs, parameters}
//   coefficients  {coded: {term: value}, actual: {term: value},
//                  detail: [{term, estimate, std_error, t, p, ci_low, ci_high, vif, df}]}
//   equations     {coded, actual}
//   diagnostics   {runs: [{line, actual, predicted, residual, leverage, studentized_internal,
//                  studentized_external, cooks_distance}], normal_plot: [{run, line, residual,
//                  probability_percent, z}]}
//   canonical     {available, reason, nature, stationary_coded: {factor: value},
//                  stationary_actual: {factor: value}, stationary_response, eigenvalues, eigenvectors}
//   plus file, response, factors [{name, low, high}], input ("coded" | "actual"), snapped_values,
//   terms, eliminated. Non-finite numbers are written as null.
#include <nlohmann/json.hpp>

#include "calibration/optimize/optimizer.hpp"
#include "calibration/rsm/analysis.hpp"
#include "calibration/rsm/response_curves.hpp"

namespace calbench::io {

nlohmann::ordered_json analysis_to_json(const calibration::Analysis& analysis, const std::string& file);

/// {FACTOR: v_i} in the factors' order.
nlohmann::ordered_json named_values(const std::vector<calibration::Factor>& factors, const Eigen::VectorXd& v);
/// The first `shown` ranked solutions of an optimisation, as `rsm optimize --json` and a campaign's
/// analysis print them: [{rank, factors: {NAME: actual}, coded: {NAME: coded}, predicted (of the
/// first response), desirability, starts}].
nlohmann::ordered_json solutions_to_json(const std::vector<calibration::Factor>& factors,
                                         const std::vector<calibration::Solution>& solutions, std::size_t shown);

nlohmann::ordered_json curve_to_json(const calibration::ResponseCurve& curve);
nlohmann::ordered_json grid_to_json(const calibration::ResponseGrid& grid);

}  // namespace calbench::io
