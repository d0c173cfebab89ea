#include "bench/gap/effect.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <stdexcept>

#include "bench/lab/lab_test.hpp"
#include "common/number_text.hpp"

namespace calbench::gap {
namespace {

std::map<std::string, Effect>& registry() {
  static std::map<std::string, Effect> r;
  return r;
}

// A function, not a namespace-scope vector: registrations in other files run during static
// initialisation, possibly before this file's.
const std::vector<std::string>& stages() {
  static const std::vector<std::string> s{"contact", "particle", "procedure", "observation"};
  return s;
}

std::string shortest(double v) { return common::shortest_text(v); }

}  // namespace

EffectRegistration::EffectRegistration(Effect effect) {
  // A malformed row is a programming error: fail at start-up, where every test run sees it.
  if (std::find(stages().begin(), stages().end(), effect.stage) == stages().end())
    throw std::logic_error("effect '" + effect.name + "': stage '" + effect.stage + "' is not one of the four");
  if (effect.tests.empty() || !effect.overrides)
    throw std::logic_error("effect '" + effect.name + "': needs at least one test and an override function");
  const auto& p = effect.parameter;
  if (p.is_choice()) {
    if (!std::holds_alternative<std::string>(p.neutral) || std::get<std::string>(p.neutral) != p.choices.front())
      throw std::logic_error("effect '" + effect.name + "': the neutral choice must be listed first");
  } else if (!std::holds_alternative<double>(p.neutral) || !(p.low <= std::get<double>(p.neutral)) ||
             !(std::get<double>(p.neutral) <= p.high)) {
    throw std::logic_error("effect '" + effect.name + "': the neutral value must lie in its range");
  }
  const std::string name = effect.name;
  registry().emplace(name, std::move(effect));
}

std::vector<Effect> effects() {
  std::vector<Effect> out;
  for (const auto& [name, e] : registry()) out.push_back(e);
  return out;
}

const Effect& find_effect(const std::string& name) {
  const auto it = registry().find(name);
  if (it != registry().end()) return it->second;
  std::vector<std::string> names;
  std::string list;
  for (const auto& [n, e] : registry()) {
    names.push_back(n);
    list += (list.empty() ? "" : ", ") + n;
  }
  std::string hint;
  if (auto h = config::did_you_mean(name, names)) hint = "; did you mean '" + *h + "'?";
  throw std::invalid_argument("no effect called '" + name + "'" + hint + " (the effects are: " + list + ")");
}

EffectValue parse_effect_value(const Effect& effect, const std::string& text) {
  const auto& p = effect.parameter;
  if (p.is_choice()) {
    if (std::find(p.choices.begin(), p.choices.end(), text) == p.choices.end()) {
      std::string list;
      for (const auto& c : p.choices) list += (list.empty() ? "" : ", ") + c;
      throw std::invalid_argument("effect '" + effect.name + "': expected " + p.name + " one of " + list + ", got '" +
                                  text + "'");
    }
    return text;
  }
  double v = 0.0;
  const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
  if (r.ec != std::errc() || r.ptr != text.data() + text.size() || !std::isfinite(v))
    throw std::invalid_argument("effect '" + effect.name + "': expected a number for " + p.name + ", got '" + text + "'");
  if (v < p.low || v > p.high)
    throw std::invalid_argument("effect '" + effect.name + "': expected " + p.name + " in [" + shortest(p.low) + ", " +
                                shortest(p.high) + "] " + p.unit + ", got " + text);
  return v;
}

std::pair<const Effect*, EffectValue> parse_effect_assignment(const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == assignment.size())
    throw std::invalid_argument("--effect '" + assignment + "': expected NAME=VALUE, e.g. moisture_cohesion=0.05");
  const Effect& e = find_effect(assignment.substr(0, eq));
  return {&e, parse_effect_value(e, assignment.substr(eq + 1))};
}

nlohmann::json to_json(const EffectValue& value) {
  if (std::holds_alternative<double>(value)) return std::get<double>(value);
  return std::get<std::string>(value);
}

std::string to_config_text(const EffectValue& value) {
  if (std::holds_alternative<double>(value)) return shortest(std::get<double>(value));
  return "\"" + std::get<std::string>(value) + "\"";
}

double number_of(const EffectValue& value) {
  if (!std::holds_alternative<double>(value))
    throw std::logic_error("effect value '" + std::get<std::string>(value) + "' is not a number");
  return std::get<double>(value);
}

std::string assign(const std::string& key, double value) { return key + "=" + to_config_text(value); }
std::string assign(const std::string& key, const std::string& value) {
  return key + "=" + to_config_text(EffectValue(value));
}

config::Document baseline_config(const std::string& test, bool quick) {
  const auto& t = lab::find_lab_test(test);
  auto document = config::Document::parse(lab::default_config_text(test), "embedded:" + t.default_config);
  document.take_section("quick", quick);
  return document;
}

std::vector<std::string> effect_overrides(const std::string& test, bool quick,
                                          const std::vector<std::pair<const Effect*, EffectValue>>& switched_on) {
  std::vector<std::string> out;
  const auto document = baseline_config(test, quick);
  for (const auto& [effect, value] : switched_on) {
    if (std::find(effect->tests.begin(), effect->tests.end(), test) == effect->tests.end()) continue;
    for (auto& s : effect->overrides(test, value, document.root())) out.push_back(std::move(s));
  }
  return out;
}

nlohmann::json effects_json() {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& e : effects()) {
    const auto& p = e.parameter;
    nlohmann::json range = p.is_choice() ? nlohmann::json(p.choices) : nlohmann::json::array({p.low, p.high});
    out.push_back({{"name", e.name},
                   {"stage", e.stage},
                   {"summary", e.summary},
                   {"parameter", p.name},
                   {"unit", p.unit},
                   {"doc", p.doc},
                   {"neutral", to_json(p.neutral)},
                   {"range", range},
                   {"tests", e.tests}});
  }
  return out;
}

}  // namespace calbench::gap
