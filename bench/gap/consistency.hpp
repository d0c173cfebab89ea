#pragma once
// The third part of *where*: are the parameters the calibrated model uses consistent with
// the ones measured independently? For each physical parameter of the repose model (the test the
// paper calibrates; Liu et al., cotton stalk DEM calibration, open access, Tables 1-2 and section
// 3.2) its role and value, read from the repose baseline's result.json (`inputs`):
//
//   calibrated  a factor of the campaign (--campaign): its optimum. Checked against an independent
//               measurement of the same parameter where the measurement file has one:
//               z = (value - measured) / se_measured, |z| > 3 inconsistent; without a measured sd
//               only the relative difference.
//   set         a value of the config: for the stalk-steel pair and the stalk's density and
//               Poisson's ratio, the paper's measurement itself (Table 1). Its check is the round
//               trip through the model: the virtual twin of the test that measured it, run with that
//               value as input, should give the measurement back; that residual is the where-part's
//               (its z, counted or an upper bound).
//   reduced     a value changed on purpose from the measurement (the stalk's Young's modulus,
//               a time-scale knob): reported, not judged.
//
// Which lab test measures which parameter directly: restitution (eq. 7) the stalk-steel
// restitution, incline (eq. 8) the stalk-steel static friction, rolling (eq. 9) the stalk-steel
// rolling friction, density (2.3.1) the particle density, compression (eq. 6) Young's modulus and
// Poisson's ratio. The paper measures no stalk-stalk parameter: X1-X3 are calibrated only, so
// for them the check can only say so.
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench/gap/measurements.hpp"
#include "bench/gap/where.hpp"

namespace calbench::gap {

struct ParameterCheck {
  std::string parameter;        ///< config key of the repose test, e.g. "contact.stalk_steel.static_friction"
  std::string role;             ///< "calibrated", "set" or "reduced"
  double value = 0.0;           ///< what the model uses
  std::string test, observable; ///< the lab test that measures it directly; empty if none
  std::optional<double> measured, measured_sd;
  std::optional<int> measured_n;
  std::optional<double> returned;  ///< the virtual twin's value of that observable at the baseline (role "set")
  std::optional<double> z;         ///< calibrated: (value - measured) / se; set: the where-part's z of the round trip
  bool z_is_bound = false;         ///< the measurement has no sd: |z| only bounds
  std::string verdict;             ///< "consistent", "inconsistent", "undetermined (...)", "not measured independently", "not judged (...)"
};

/// The checks, in a fixed parameter order; empty when `repose_result` is null (no repose baseline).
/// `calibrated` holds the campaign's factor keys (empty without --campaign).
std::vector<ParameterCheck> check_parameters(const nlohmann::json& repose_result, const std::set<std::string>& calibrated,
                                             const MeasurementSet& measured, const WhereReport& where);

nlohmann::json consistency_json(const std::vector<ParameterCheck>& checks);
/// A fixed-width table for the terminal.
std::string consistency_table(const std::vector<ParameterCheck>& checks);

}  // namespace calbench::gap
