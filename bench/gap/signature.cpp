#include "bench/gap/signature.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "bench/io/files.hpp"

namespace calbench::gap {
namespace fs = std::filesystem;

namespace {

bool same_inputs(const nlohmann::json& r, const std::string& test, const lab::LabRunOptions& o) {
  if (!r.is_object() || r.value("test", "") != test) return false;
  if (!r.contains("sets") || r["sets"] != nlohmann::json(o.sets)) return false;
  if (!r.contains("seed") || !r["seed"].is_number_unsigned() || r["seed"].get<std::uint64_t>() != o.seed) return false;
  if (r.value("quick", !o.quick) != o.quick) return false;
  // A pile's trajectory depends on the thread count (the order of the force sums), so a run made
  // with another one is another sample: reusing it would break the pairing of same-seed runs.
  if (r.value("threads", 0) != o.threads) return false;
  nlohmann::json sources = r.value("config_sources", nlohmann::json::array());
  const std::size_t expected = o.config_file.empty() ? 1 : 2;
  if (!sources.is_array() || sources.size() != expected) return false;
  return o.config_file.empty() || sources.back() == o.config_file;
}

double coordinate(const Signature& s, double value) { return s.log_scale ? std::log(value) : value; }

bool equal_values(const EffectValue& a, const EffectValue& b) { return a == b; }

// Would every test in `tests` accept `value`? The effects throw std::invalid_argument for a value
// they cannot express from this baseline (shape_level past the finest level, or a half step).
bool accepted(const Effect& effect, const std::vector<std::string>& tests, const EffectValue& value, bool quick,
              std::string* why) {
  for (const auto& t : tests) {
    try {
      effect.overrides(t, value, baseline_config(t, quick).root());
    } catch (const std::invalid_argument& e) {
      if (why) *why = t + ": " + e.what();
      return false;
    }
  }
  return true;
}

std::map<std::string, SimulatedValue> scalar_observables(const nlohmann::json& result) {
  std::map<std::string, SimulatedValue> out;
  for (const auto& s : simulated_observables(result))
    if (!s.spec->curve && s.value) out[observable_key(s.spec->test, s.spec->name)] = *s.value;
  return out;
}

}  // namespace

nlohmann::json run_or_reuse(const std::string& test, const lab::LabRunOptions& options) {
  const fs::path file = options.out / "result.json";
  if (!options.out.empty() && fs::exists(file)) {
    try {
      auto cached = nlohmann::json::parse(io::read_file(file));
      if (same_inputs(cached, test, options)) return cached;
    } catch (const nlohmann::json::exception&) {
      // An unreadable result is not a cache hit; the run below replaces it.
    }
  }
  // The inputs of this call as a failed run records them, compared as a whole.
  const nlohmann::json inputs = {{"test", test},
                                 {"sets", options.sets},
                                 {"seed", options.seed},
                                 {"quick", options.quick},
                                 {"threads", options.threads},
                                 {"config_file", options.config_file}};
  const fs::path failed = options.out / "failed.json";
  if (!options.out.empty() && fs::exists(failed)) {
    try {
      const auto f = nlohmann::json::parse(io::read_file(failed));
      if (f.value("inputs", nlohmann::json()) == inputs)
        throw std::runtime_error(f.value("error", std::string("failed")) + " (cached: " + failed.string() +
                                 "; remove it to run again)");
    } catch (const nlohmann::json::exception&) {
      // Unreadable: run again below.
    }
  }
  try {
    return lab::run_lab_test(test, options);
  } catch (const std::exception& e) {
    if (!options.out.empty()) {
      fs::create_directories(options.out);
      io::write_file_atomically(failed, nlohmann::json({{"inputs", inputs}, {"error", e.what()}}).dump(2) + "\n");
    }
    throw;
  }
}

std::string observable_key(const std::string& test, const std::string& observable) { return test + "." + observable; }

bool remeasures(const Effect& effect, const std::string& test) { return effect.stage == "observation" && test == "repose"; }

bool is_factor(const EffectParameter& p) {
  return !p.is_choice() && p.unit == "1" && std::get<double>(p.neutral) == 1.0 && p.low > 0.0;
}

std::vector<double> probe_values(const EffectParameter& p, const std::vector<double>& fractions) {
  if (p.is_choice()) throw std::logic_error("probe_values: '" + p.name + "' is a choice");
  const double t0 = std::get<double>(p.neutral);
  const bool factor = is_factor(p);
  std::vector<double> out;
  for (const double end : {p.low, p.high}) {
    if (end == t0) continue;
    for (const double f : fractions) {
      if (!(f > 0.0 && f <= 1.0)) throw std::invalid_argument("probe fractions must lie in (0, 1]");
      out.push_back(f == 1.0 ? end : factor ? t0 * std::pow(end / t0, f) : t0 + f * (end - t0));
    }
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

namespace {

// The probe values interpolate() combines at theta, with their weights (empty: no probe has `key`).
std::vector<std::pair<const SimulatedValue*, double>> interpolation_weights(const Signature& s, const std::string& key,
                                                                           const EffectValue& theta) {
  if (s.discrete) {
    for (const auto& p : s.probes)
      if (equal_values(p.value, theta)) {
        const auto it = p.observables.find(key);
        if (it == p.observables.end()) return {};
        return {{&it->second, 1.0}};
      }
    throw std::invalid_argument("signature of '" + s.effect + "': " + to_config_text(theta) + " is not one of its probes");
  }
  std::vector<std::pair<double, const SimulatedValue*>> points;
  for (const auto& p : s.probes) {
    const auto it = p.observables.find(key);
    if (it != p.observables.end()) points.emplace_back(coordinate(s, std::get<double>(p.value)), &it->second);
  }
  if (points.empty()) return {};
  std::sort(points.begin(), points.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  const double x = coordinate(s, number_of(theta));
  if (x <= points.front().first) return {{points.front().second, 1.0}};
  if (x >= points.back().first) return {{points.back().second, 1.0}};
  std::size_t i = 1;
  while (points[i].first < x) ++i;
  const double w = (x - points[i - 1].first) / (points[i].first - points[i - 1].first);
  return {{points[i - 1].second, 1.0 - w}, {points[i].second, w}};
}

}  // namespace

std::optional<double> shift_standard_error(const Signature& s, const std::string& key, const EffectValue& theta) {
  std::vector<std::pair<const SimulatedValue*, double>> terms;
  auto add = [&](const SimulatedValue* v, double c) {
    for (auto& t : terms)
      if (t.first == v) {
        t.second += c;
        return;
      }
    terms.emplace_back(v, c);
  };
  for (const auto& [v, c] : interpolation_weights(s, key, theta)) add(v, c);
  for (const auto& [v, c] : interpolation_weights(s, key, s.parameter.neutral)) add(v, -c);
  terms.erase(std::remove_if(terms.begin(), terms.end(), [](const auto& t) { return std::abs(t.second) < 1e-12; }),
              terms.end());
  if (terms.empty()) return 0.0;
  const std::size_t n = terms.front().first->samples.size();
  const bool paired = n >= 2 && std::all_of(terms.begin(), terms.end(),
                                            [&](const auto& t) { return t.first->samples.size() == n; });
  if (paired) {
    std::vector<double> d(n, 0.0);
    for (const auto& [v, c] : terms)
      for (std::size_t k = 0; k < n; ++k) d[k] += c * v->samples[k];
    double mean = 0.0;
    for (const double x : d) mean += x / static_cast<double>(n);
    double ss = 0.0;
    for (const double x : d) ss += (x - mean) * (x - mean);
    return std::sqrt(ss / static_cast<double>(n - 1) / static_cast<double>(n));
  }
  double variance = 0.0;
  for (const auto& [v, c] : terms) {
    if (!v->standard_error) return std::nullopt;
    variance += c * c * *v->standard_error * *v->standard_error;
  }
  return std::sqrt(variance);
}

std::optional<SimulatedValue> interpolate(const Signature& s, const std::string& key, const EffectValue& theta) {
  const auto terms = interpolation_weights(s, key, theta);
  if (terms.empty()) return std::nullopt;
  if (terms.size() == 1) return *terms.front().first;
  const auto& [a, wa] = terms[0];
  const auto& [b, w] = terms[1];
  SimulatedValue out;
  out.value = wa * a->value + w * b->value;
  if (a->standard_error && b->standard_error) out.standard_error = wa * *a->standard_error + w * *b->standard_error;
  out.n = std::min(a->n, b->n);
  out.source = "interpolated";
  return out;
}

std::string value_folder(const EffectValue& value) {
  std::string text = to_config_text(value);
  text.erase(std::remove(text.begin(), text.end(), '"'), text.end());
  return text;
}

std::vector<std::string> probe_sets(const Effect& effect, const EffectValue& value, const std::string& test,
                                    const SignatureRunOptions& o) {
  std::vector<std::string> sets;
  if (const auto it = o.sets.find(test); it != o.sets.end()) sets = it->second;
  for (auto& s : effect_overrides(test, o.quick, {{&effect, value}})) sets.push_back(std::move(s));
  return sets;
}

Signature measure_signature(const Effect& effect, const std::vector<std::string>& tests, const SignatureRunOptions& o) {
  Signature s;
  s.effect = effect.name;
  s.stage = effect.stage;
  s.parameter = effect.parameter;
  for (const auto& t : effect.tests)
    if (std::find(tests.begin(), tests.end(), t) != tests.end()) s.tests.push_back(t);
  const auto& p = effect.parameter;
  s.discrete = p.is_choice();
  s.log_scale = is_factor(p);

  std::vector<EffectValue> values{p.neutral};
  if (p.is_choice()) {
    for (std::size_t i = 1; i < p.choices.size(); ++i) values.emplace_back(p.choices[i]);
  } else {
    std::vector<double> numbers;
    for (const double v : probe_values(p, o.fractions)) {
      std::string why;
      if (accepted(effect, s.tests, v, o.quick, &why)) {
        numbers.push_back(v);
        continue;
      }
      const double whole = std::round(v);
      std::string why_whole;
      if (whole != v && whole != std::get<double>(p.neutral) && accepted(effect, s.tests, whole, o.quick, &why_whole)) {
        numbers.push_back(whole);
        s.discrete = true;
        continue;
      }
      s.discrete = true;
      s.notes.push_back("not probed at " + value_folder(v) + " (" + why + ")");
    }
    std::sort(numbers.begin(), numbers.end());
    numbers.erase(std::unique(numbers.begin(), numbers.end()), numbers.end());
    for (const double v : numbers) values.emplace_back(v);
  }

  std::map<std::string, fs::path> neutral_folders;  // of the neutral probe's runs, by test
  for (std::size_t k = 0; k < values.size(); ++k) {
    SignatureProbe probe;
    probe.value = values[k];
    for (const auto& test : s.tests) {
      nlohmann::json result;
      const auto given = o.neutral_results.find(test);
      if (k == 0 && given != o.neutral_results.end()) {
        result = given->second;
      } else {
        lab::LabRunOptions run;
        run.sets = probe_sets(effect, values[k], test, o);
        if (k > 0 && remeasures(effect, test) && neutral_folders.count(test))
          run.sets.push_back(assign("measurement.piles_from", neutral_folders[test].string()));
        if (const auto c = o.config_files.find(test); c != o.config_files.end()) run.config_file = c->second;
        run.out = o.runs / "signature" / effect.name / value_folder(values[k]) / test;
        run.seed = o.seed;
        run.quick = o.quick;
        run.threads = o.threads;
        run.show_progress = o.show_progress;
        try {
          result = run_or_reuse(test, run);
        } catch (const std::exception& e) {
          // A lab test may refuse a measurement at an extreme value (a stalk that never slides);
          // the probe then has no observables of that test, which the interpolation skips.
          probe.rejected.push_back(test + ": " + e.what());
          continue;
        }
      }
      if (k == 0 && result.contains("out") && result["out"].is_string())
        neutral_folders[test] = fs::absolute(result["out"].get<std::string>());
      for (auto& [key, v] : scalar_observables(result)) probe.observables[key] = std::move(v);
    }
    s.probes.push_back(std::move(probe));
  }
  return s;
}

nlohmann::json signature_json(const Signature& s) {
  nlohmann::json probes = nlohmann::json::array();
  for (const auto& p : s.probes) {
    nlohmann::json obs = nlohmann::json::object();
    for (const auto& [key, v] : p.observables)
      obs[key] = {{"value", v.value},
                  {"standard_error", v.standard_error ? nlohmann::json(*v.standard_error) : nlohmann::json()}};
    probes.push_back({{"value", to_json(p.value)}, {"observables", obs}, {"rejected", p.rejected}});
  }
  return {{"effect", s.effect},
          {"stage", s.stage},
          {"parameter", s.parameter.name},
          {"unit", s.parameter.unit},
          {"neutral", to_json(s.parameter.neutral)},
          {"tests", s.tests},
          {"log_scale", s.log_scale},
          {"discrete", s.discrete},
          {"interpolation", s.discrete ? "none: the probes only" : s.log_scale ? "piecewise linear in log(value)"
                                                                                 : "piecewise linear"},
          {"notes", s.notes},
          {"probes", probes}};
}

}  // namespace calbench::gap
