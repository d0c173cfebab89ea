#pragma once
// The catalogue of effects the baseline model leaves out: each acts at one stage
// (contact | particle | procedure | observation) and is applied as config overrides (`--set`
// values) of the lab tests it touches, so neither the DEM core nor the lab tests know about it.
// Every effect has a neutral value that reproduces the baseline exactly: its overrides then set
// the keys to the values the baseline config already has (tests/bench/test_gap_effects.cpp runs
// each at --quick and compares result.json).
//
// How to add an effect: one file in bench/gap/effects/ with
//
//   namespace { std::vector<std::string> overrides(const std::string& test, const EffectValue& v,
//                                                  const config::Table& baseline) { ... } }
//   const EffectRegistration registration{{"name", "stage", "summary", {parameter spec}, {"tests"}, overrides}};
//
// `baseline` is the test's resolved default config (with its [quick] section when --quick), for
// effects stated relative to it (a factor on the lift speed, a shift of the shape level).
#include <functional>
#include <map>
#include <string>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench/config/strict_toml.hpp"

namespace calbench::gap {

/// A parameter value: a number, or one of a list of choices (e.g. a rolling model's name).
using EffectValue = std::variant<double, std::string>;

/// The effect's one parameter, described once for validation, `gap effects` and reports.
struct EffectParameter {
  std::string name;   ///< e.g. "surface_energy"
  std::string unit;   ///< "1" for dimensionless; "" for a choice
  std::string doc;    ///< one line
  EffectValue neutral;
  double low = 0.0, high = 0.0;      ///< sensible range of a number
  std::vector<std::string> choices;  ///< for a choice: every allowed value, the neutral one first
  bool is_choice() const { return !choices.empty(); }
};

using OverrideFunction =
    std::function<std::vector<std::string>(const std::string& test, const EffectValue& value, const config::Table& baseline)>;

struct Effect {
  std::string name;    ///< e.g. "moisture_cohesion"
  std::string stage;   ///< "contact", "particle", "procedure" or "observation"
  std::string summary; ///< one line: what it models and why it may matter (citing the paper where it does)
  EffectParameter parameter;
  std::vector<std::string> tests;  ///< the lab tests it touches, cheapest first
  OverrideFunction overrides;      ///< `key=value` assignments for one of `tests`
};

struct EffectRegistration {
  explicit EffectRegistration(Effect effect);
};

/// The registered effects, in name order.
std::vector<Effect> effects();
/// Throws std::invalid_argument naming the known effects (and the closest) if there is none called `name`.
const Effect& find_effect(const std::string& name);

/// Parses and checks a value of `effect`'s parameter (a number in its range, or one of its choices);
/// errors name the effect, the value and what was expected.
EffectValue parse_effect_value(const Effect& effect, const std::string& text);
/// "NAME=VALUE" (from --effect) into the effect and its checked value.
std::pair<const Effect*, EffectValue> parse_effect_assignment(const std::string& assignment);

/// The value as JSON (number or string) and as text for a `--set` (shortest exact decimal).
nlohmann::json to_json(const EffectValue& value);
std::string to_config_text(const EffectValue& value);
/// The number of a numeric value; throws if it is a choice.
double number_of(const EffectValue& value);

/// One `--set` assignment: `key=value` with a number as its shortest exact decimal, a string quoted.
std::string assign(const std::string& key, double value);
std::string assign(const std::string& key, const std::string& value);

/// The resolved default config of a lab test (its [quick] section applied when `quick`), as the
/// effects see it.
config::Document baseline_config(const std::string& test, bool quick);

/// All `--set` overrides for `test` of the effects switched on (those that touch it), in order.
std::vector<std::string> effect_overrides(const std::string& test, bool quick,
                                          const std::vector<std::pair<const Effect*, EffectValue>>& switched_on);

/// The catalogue as `gap effects --json` prints it: [{name, stage, summary, parameter, unit, neutral, range, tests}].
nlohmann::json effects_json();

}  // namespace calbench::gap
