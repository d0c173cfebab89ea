#pragma once
// The observables of the sim-to-real gap diagnosis: the named quantities a physical lab test and
// its virtual twin both give, so each can be compared with the other. The catalogue is one list
// (observables.cpp) of (test, name, unit, meaning, how to read it from a lab test's result.json);
// an observable the virtual test does not output yet carries the reason instead of a reader, so it
// is listed as missing rather than silently dropped.
//
// The tests and their procedures are the paper's (Liu et al., cotton stalk DEM calibration, open
// access, sections 2.3-2.4); the richer observables beyond each headline are calbench's.
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace calbench::gap {

/// A value from simulation with its replicate uncertainty. `standard_error` is the uncertainty of
/// `value` itself (sd / sqrt(n) over repeats, or a fit's own standard error); absent when the run
/// had a single repeat and no other measure of spread.
struct SimulatedValue {
  double value = 0.0;
  std::optional<double> sd;              ///< spread of one repeat, where repeats exist
  std::optional<double> standard_error;  ///< of `value`
  int n = 0;                             ///< repeats (or fitted points) behind `value`
  /// Degrees of freedom of `standard_error`: n - 1 over repeats, n - 2 for a straight-line fit's
  /// coefficient; absent when unknown (where.hpp then treats the se as exact).
  std::optional<double> dof;
  /// The per-repeat values `value` is the mean of, in repeat order, where the run gives them (a fit's
  /// coefficient has none). Repeat k of two runs at one seed shares its random numbers, so the
  /// difference of two such runs has the standard error of the paired differences (signature.hpp).
  std::vector<double> samples;
  std::string source;                    ///< where in result.json, e.g. "details.fit.intercept"
};

struct ObservableSpec {
  std::string test;         ///< lab test name (bench/lab/), or a physical test with no virtual twin yet
  std::string name;         ///< e.g. "angle", "left_angle_x"
  std::string unit;         ///< SI, or "deg"; "1" for dimensionless
  std::string meaning;      ///< one line
  bool headline = false;    ///< the quantity of the paper's equation for this test
  bool curve = false;       ///< a curve (CSV) rather than one number, e.g. the pile profile
  /// Reads the value from a result.json of `test`; nullopt if this result lacks it (e.g. a fit that
  /// needed more points). Empty when the virtual test does not output the observable.
  std::optional<SimulatedValue> (*read)(const nlohmann::json& result) = nullptr;
  std::string missing;      ///< why there is no reader: what the virtual test would need to output
};

/// Every observable, grouped by test in a fixed order.
const std::vector<ObservableSpec>& observable_catalogue();
/// The test names of the catalogue, in its order.
std::vector<std::string> observable_tests();
/// The spec, or nullptr.
const ObservableSpec* find_observable(const std::string& test, const std::string& name);

/// An observable of one result.json: its value, or why there is none.
struct SimulatedObservable {
  const ObservableSpec* spec = nullptr;
  std::optional<SimulatedValue> value;
  std::string missing;  ///< when !value: the spec's reason, or "not in this result.json"
};

/// All the catalogue's observables of the test that wrote `result` (its "test" key).
std::vector<SimulatedObservable> simulated_observables(const nlohmann::json& result);

/// A SimulatedValue from a lab-test summary {mean, sd, n, standard_error} (bench/lab/lab_test.hpp
/// summarise()); nullopt without a mean.
std::optional<SimulatedValue> from_summary(const nlohmann::json& summary, const std::string& source);

}  // namespace calbench::gap
