#pragma once
// Where the sim-to-real gap lies (the first part of the diagnosis): per observable the
// standardised residual of the measurement against its simulated twin, and per test an
// implausibility in the sense of history matching.
//
//   t = (y_measured - y_simulated) / sqrt(se_measured^2 + se_simulated^2)
//
// with se_measured = sd / sqrt(n) of the measurement file and se_simulated the standard error of the
// simulated value over its repeats (bench/gap/observables.hpp). A side without an uncertainty
// contributes none (the residual says so); with neither, t is undefined. No model-discrepancy term
// is added: the point is to find the discrepancy.
//
// Both standard errors are estimated, often from few repeats (3 drops, 2 rolls per angle at
// --quick), so t follows Student's t with Welch-Satterthwaite's degrees of freedom (Welch 1947,
// "The generalization of 'Student's' problem when several different population variances are
// involved"),
//   nu = (a + b)^2 / (a^2 / nu_a + b^2 / nu_b),   a = se_measured^2, b = se_simulated^2,
// nu_a, nu_b the degrees of freedom of each se (n - 1 over n repeats; a side whose dof is unknown
// counts as exact, a term 0). The residual reported and used everywhere, z, is t's normal score:
//   z = Phi^-1(T_nu(t)),
// the standard normal quantile of the same tail probability, so that z ~ N(0, 1) under "no gap"
// whatever the repeats, and sums of z^2 are chi2 (diagnose.hpp). With 2 degrees of freedom a t of
// 4.3 becomes z = 2.0; with nu unknown or large, z = t. Where T_nu's tail underflows (|t| beyond
// ~1e15 at nu = 20), z = sqrt(nu log(1 + t^2/nu)), the tail's asymptotic normal score.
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

/// Welch-Satterthwaite degrees of freedom of sqrt(a^2 + b^2) from two standard errors a, b with
/// their dofs (nullopt: exact); nullopt when both are exact (or both se are 0).
std::optional<double> welch_dof(double se_a, std::optional<double> dof_a, double se_b, std::optional<double> dof_b);
/// z = Phi^-1(T_nu(t)) (t itself when nu is nullopt).
double normal_score(double t, std::optional<double> nu);
/// dz/dt of normal_score, for the delta method (1 when nu is nullopt).
double normal_score_slope(double t, std::optional<double> nu);

struct Residual {
  std::string test, observable, unit;
  double measured = 0.0, simulated = 0.0;
  std::optional<double> measured_standard_error, simulated_standard_error;
  std::optional<double> measured_dof, simulated_dof;  ///< of each se; nullopt: exact or unknown
  std::optional<double> t;    ///< the ratio above
  std::optional<double> dof;  ///< Welch's nu of t; nullopt: t is normal
  std::optional<double> z;    ///< t's normal score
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
