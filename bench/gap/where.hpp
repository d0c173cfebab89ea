#pragma once
// Where the sim-to-real gap lies (issue 8, first part of the diagnosis): per observable the
// standardised residual of the measurement against its simulated twin, and per test an
// implausibility in the sense of history matching.
//
//   z = (y_measured - y_simulated) / sqrt(se_measured^2 + se_simulated^2)
//
// with se_measured = sd / sqrt(n) of the measurement file and se_simulated the standard error of the
// simulated value over its repeats (bench/gap/observables.hpp). A side without an uncertainty
// contributes none (the residual says so); with neither, z is undefined. No model-discrepancy term
// is added: the point is to find the discrepancy.
//
// A measurement without an sd (most of the paper's Table 1: single values) has an unknown, not a
// zero, uncertainty: its z then only bounds |z| from above and is not counted in the implausibility
// (otherwise a simulation's tiny replicate spread would make any 1 % bias "implausible").
//
// Per test, the implausibility is I = max |z| over its counted observables (the maximum form of Vernon,
// Goldstein & Bower 2010, "Galaxy formation: a Bayesian uncertainty analysis"), and the test is
// implausible when I > 3 (Pukelsheim's three-sigma rule, which holds for any unimodal distribution
// at 95 %). The Mahalanobis form would need the covariance between a test's observables (its
// views and sides share the same pile), which a handful of repeats does not give; so max |z| only.
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench/gap/measurements.hpp"

namespace calbench::gap {

constexpr double implausibility_cutoff = 3.0;

struct Residual {
  std::string test, observable, unit;
  double measured = 0.0, simulated = 0.0;
  std::optional<double> measured_standard_error, simulated_standard_error;
  std::optional<double> z;
  bool counted = false;  ///< z enters the implausibility (the measurement has an sd)
  std::string note;  ///< what limits the comparison, e.g. "no sd in the measurement"
};

struct TestGap {
  std::string test;
  std::vector<Residual> residuals;
  std::optional<double> implausibility;  ///< max |z| over counted residuals; none if none is counted
  std::string worst;                     ///< observable with the largest |z|
  bool implausible() const { return implausibility && *implausibility > implausibility_cutoff; }
};

struct WhereReport {
  std::vector<TestGap> tests;        ///< in the catalogue's test order
  std::vector<std::string> missing;  ///< measured observables with no simulated twin, and why
};

/// Compares `measured` with the lab-test results (result.json by test name); a measured test with
/// no result is listed as missing.
WhereReport locate_gap(const MeasurementSet& measured, const std::map<std::string, nlohmann::json>& results);

/// {"where": [{test, implausibility, implausible, worst, residuals: [...]}], "missing": [...], "cutoff": 3}
nlohmann::json where_json(const WhereReport& report);
/// A fixed-width table for the terminal.
std::string where_table(const WhereReport& report);

}  // namespace calbench::gap
