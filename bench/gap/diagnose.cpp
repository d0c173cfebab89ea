#include "bench/gap/diagnose.hpp"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_min.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <set>
#include <sstream>
#include <stdexcept>

#include "bench/campaign/analysis.hpp"
#include "bench/campaign/runner.hpp"
#include "bench/lab/lab_test.hpp"
#include "common/number_text.hpp"

namespace calbench::gap {
namespace fs = std::filesystem;

namespace {

constexpr int scan_points = 401;

double coordinate(const Signature& s, double v) { return s.log_scale ? std::log(v) : v; }
double from_coordinate(const Signature& s, double x) { return s.log_scale ? std::exp(x) : x; }

double chi2_of(const std::vector<Comparand>& cs) {
  double sum = 0.0;
  for (const auto& c : cs) sum += c.z() * c.z();
  return sum;
}

struct ScanContext {
  const Signature* signature;
  const std::vector<Comparand>* baseline;
};

double chi2_at_coordinate(double x, void* params) {
  const auto* c = static_cast<const ScanContext*>(params);
  return chi2_of(predict(*c->signature, *c->baseline, from_coordinate(*c->signature, x)));
}

// Brent's method on [a, b] from m, where the scan found f(m) below both ends; the scan's value if
// the minimiser cannot improve on it.
double brent_refine(ScanContext& context, double a, double m, double b) {
  gsl_function f{&chi2_at_coordinate, &context};
  const double fa = chi2_at_coordinate(a, f.params), fm = chi2_at_coordinate(m, f.params),
               fb = chi2_at_coordinate(b, f.params);
  if (!(fm < fa && fm < fb)) return m;
  const auto old_handler = gsl_set_error_handler_off();
  std::unique_ptr<gsl_min_fminimizer, decltype(&gsl_min_fminimizer_free)> s(
      gsl_min_fminimizer_alloc(gsl_min_fminimizer_brent), &gsl_min_fminimizer_free);
  double best = m;
  if (gsl_min_fminimizer_set_with_values(s.get(), &f, m, fm, a, fa, b, fb) == GSL_SUCCESS) {
    for (int i = 0; i < 100; ++i) {
      if (gsl_min_fminimizer_iterate(s.get()) != GSL_SUCCESS) break;
      const double lo = gsl_min_fminimizer_x_lower(s.get()), hi = gsl_min_fminimizer_x_upper(s.get());
      if (gsl_min_test_interval(lo, hi, 1e-10, 1e-10) == GSL_SUCCESS) break;
    }
    if (gsl_min_fminimizer_f_minimum(s.get()) < fm) best = gsl_min_fminimizer_x_minimum(s.get());
  }
  gsl_set_error_handler(old_handler);
  return best;
}

std::string format(const char* f, double v) { return common::printf_text(f, v); }

std::string value_text(const EffectValue& v) {
  if (std::holds_alternative<std::string>(v)) return std::get<std::string>(v);
  return format("%.4g", std::get<double>(v));
}

nlohmann::json total_json(const GapTotal& t) {
  return {{"chi2", t.chi2}, {"rms_z", t.rms_z}, {"n", t.n}, {"se", t.se}, {"rms_z_se", t.rms_z_se}};
}

// The comparands with the simulated values of `test` replaced by those of `result` (a confirming
// run); an observable that run did not give keeps its predicted value and is named in `missing`.
void replace_with_result(std::vector<Comparand>& cs, const std::string& test, const nlohmann::json& result,
                         std::vector<std::string>& missing) {
  const auto observed = simulated_observables(result);
  for (auto& c : cs) {
    if (c.test != test) continue;
    bool found = false;
    for (const auto& o : observed)
      if (o.spec->name == c.observable && o.value) {
        c.simulated = o.value->value;
        c.simulated_se = o.value->standard_error;
        c.simulated_dof = o.value->dof;
        c.shift_se = 0.0;
        found = true;
      }
    if (!found) missing.push_back(observable_key(c.test, c.observable));
  }
}

bool from_run(const nlohmann::json& r, std::uint64_t seed, bool quick, int threads, const std::vector<std::string>& sets,
              const std::string& config_file) {
  if (!r.is_object() || !r.contains("seed") || !r["seed"].is_number_unsigned()) return false;
  // As run_or_reuse's cache: a run at another thread count is another sample, no same-seed twin.
  if (r.value("threads", 0) != threads) return false;
  const auto sources = r.value("config_sources", nlohmann::json::array());
  const bool same_config = config_file.empty() ? sources.size() == 1 : sources.size() == 2 && sources.back() == config_file;
  return r["seed"].get<std::uint64_t>() == seed && r.value("quick", !quick) == quick &&
         r.value("sets", nlohmann::json::array()) == nlohmann::json(sets) && same_config;
}

std::vector<std::string> sets_of(const DiagnoseOptions& o, const std::string& test) {
  const auto it = o.sets.find(test);
  return it == o.sets.end() ? std::vector<std::string>{} : it->second;
}

std::string config_of(const DiagnoseOptions& o, const std::string& test) {
  const auto it = o.config_files.find(test);
  return it == o.config_files.end() ? std::string{} : it->second;
}

std::uint64_t baseline_seed_of(const DiagnoseOptions& o) { return o.baseline_seed.value_or(o.seed + 2000); }

// Every run of a diagnosis is made from these, so prepare_shared_run() makes the same ones.
lab::LabRunOptions lab_run_options(const DiagnoseOptions& o, const std::string& test, std::vector<std::string> sets,
                                   const fs::path& out, std::uint64_t seed) {
  lab::LabRunOptions run;
  run.sets = std::move(sets);
  run.config_file = config_of(o, test);
  run.out = out;
  run.seed = seed;
  run.quick = o.quick;
  run.threads = o.threads;
  run.show_progress = o.show_progress;
  return run;
}

SignatureRunOptions signature_run_options(const DiagnoseOptions& o, const std::map<std::string, nlohmann::json>& neutral) {
  SignatureRunOptions sro;
  sro.runs = o.runs;
  sro.seed = o.seed;
  sro.quick = o.quick;
  sro.threads = o.threads;
  sro.fractions = o.fractions;
  sro.config_files = o.config_files;
  sro.sets = o.sets;
  sro.neutral_results = neutral;
  sro.show_progress = o.show_progress;
  return sro;
}

}  // namespace

void prepare_shared_run(const std::string& part, const std::vector<std::string>& tests, const DiagnoseOptions& o) {
  if (o.runs.empty()) throw std::invalid_argument("gap diagnose: a folder for the runs is required");
  const auto colon = part.find(':');
  const std::string kind = part.substr(0, colon), name = colon == std::string::npos ? "" : part.substr(colon + 1);
  auto neutral_of = [&](const std::string& t) {
    return run_or_reuse(t, lab_run_options(o, t, sets_of(o, t), o.runs / "neutral" / t, o.seed));
  };
  if (kind == "baseline" && !name.empty()) {
    lab::find_lab_test(name);
    run_or_reuse(name, lab_run_options(o, name, sets_of(o, name), o.runs / "baseline" / name, baseline_seed_of(o)));
  } else if (kind == "neutral" && !name.empty()) {
    lab::find_lab_test(name);
    neutral_of(name);
  } else if (kind == "signature" && !name.empty()) {
    const Effect& effect = find_effect(name);
    std::map<std::string, nlohmann::json> neutral;
    for (const auto& t : effect.tests)
      if (std::find(tests.begin(), tests.end(), t) != tests.end()) neutral[t] = neutral_of(t);
    measure_signature(effect, tests, signature_run_options(o, neutral));
  } else {
    throw std::invalid_argument("gap: expected a shared run as baseline:TEST, neutral:TEST or signature:EFFECT, got '" +
                                part + "'");
  }
}

double Comparand::sigma() const {
  const double s = simulated_se.value_or(0.0);
  return std::sqrt(measured_se * measured_se + s * s);
}

double Comparand::t() const { return (measured - simulated) / sigma(); }

std::optional<double> Comparand::dof() const {
  return welch_dof(measured_se, measured_dof, simulated_se.value_or(0.0), simulated_dof);
}

double Comparand::z() const { return normal_score(t(), dof()); }

std::vector<Comparand> comparands(const WhereReport& where) {
  std::vector<Comparand> out;
  for (const auto& t : where.tests)
    for (const auto& r : t.residuals) {
      if (!r.counted || !r.z || !r.measured_standard_error) continue;
      out.push_back({r.test, r.observable, r.measured, *r.measured_standard_error, r.simulated, r.simulated_standard_error,
                     r.measured_dof, r.simulated_dof});
    }
  return out;
}

GapTotal total_gap(const std::vector<Comparand>& cs) {
  GapTotal t;
  double variance = 0.0;
  for (const auto& c : cs) {
    const double z = c.z();
    t.chi2 += z * z;
    const double d = 2.0 * z * normal_score_slope(c.t(), c.dof()) / c.sigma();
    const double se = c.simulated_se.value_or(0.0);
    variance += d * d * (se * se + c.shift_se * c.shift_se);
  }
  t.n = static_cast<int>(cs.size());
  t.se = std::sqrt(variance);
  if (t.n > 0) t.rms_z = std::sqrt(t.chi2 / t.n);
  if (t.rms_z > 0.0) t.rms_z_se = t.se / (2.0 * t.n * t.rms_z);
  return t;
}

std::vector<Comparand> predict(const Signature& s, const std::vector<Comparand>& baseline, const EffectValue& theta) {
  std::vector<Comparand> out = baseline;
  for (auto& c : out) {
    if (std::find(s.tests.begin(), s.tests.end(), c.test) == s.tests.end()) continue;
    const std::string key = observable_key(c.test, c.observable);
    const auto at = interpolate(s, key, theta);
    const auto neutral = interpolate(s, key, s.parameter.neutral);
    if (!at || !neutral) continue;
    c.simulated += at->value - neutral->value;
    if (const auto shift = shift_standard_error(s, key, theta)) c.shift_se = std::hypot(c.shift_se, *shift);
    // The se stays the baseline's (method 3): moving it with the probes' se let a fit win by widening
    // its own error bars.
  }
  return out;
}

Recalibration recalibrate(const Signature& s, const std::vector<Comparand>& baseline) {
  Recalibration best{s.parameter.neutral, chi2_of(baseline), baseline};
  auto consider = [&](const EffectValue& v) {
    auto predicted = predict(s, baseline, v);
    const double chi2 = chi2_of(predicted);
    if (chi2 < best.chi2) best = {v, chi2, std::move(predicted)};
  };
  if (s.discrete) {
    for (const auto& p : s.probes) consider(p.value);
    return best;
  }
  const double a = coordinate(s, s.parameter.low), b = coordinate(s, s.parameter.high);
  std::vector<double> f(scan_points);
  ScanContext context{&s, &baseline};  // non-const: GSL's callback takes a void*
  for (int i = 0; i < scan_points; ++i)
    f[static_cast<std::size_t>(i)] = chi2_at_coordinate(a + (b - a) * i / (scan_points - 1), &context);
  const auto i = static_cast<int>(std::min_element(f.begin(), f.end()) - f.begin());
  const double x = a + (b - a) * i / (scan_points - 1);
  double refined = x;
  if (i > 0 && i < scan_points - 1)
    refined = brent_refine(context, a + (b - a) * (i - 1) / (scan_points - 1), x, a + (b - a) * (i + 1) / (scan_points - 1));
  consider(std::clamp(from_coordinate(s, refined), s.parameter.low, s.parameter.high));
  consider(std::clamp(from_coordinate(s, x), s.parameter.low, s.parameter.high));
  return best;
}

double aic_score(double chi2_before, double chi2_after) { return chi2_before - chi2_after - 2.0; }

RankedEffect assess(const Signature& s, const std::vector<Comparand>& baseline,
                    const std::optional<std::vector<Comparand>>& confirmed,
                    const std::optional<std::vector<Comparand>>& reference) {
  RankedEffect r;
  r.effect = s.effect;
  r.stage = s.stage;
  r.parameter = s.parameter.name;
  r.unit = s.parameter.unit;
  const auto fit = recalibrate(s, baseline);
  r.value = fit.value;
  r.gap_before = total_gap(baseline);
  r.gap_after_predicted = total_gap(fit.predicted);
  r.confirmed = confirmed.has_value();
  const auto& after = confirmed ? *confirmed : fit.predicted;
  r.gap_after = total_gap(after);
  r.after = after;
  if (confirmed && reference) r.confirm_reference = total_gap(*reference);
  r.score = aic_score(r.confirm_reference ? r.confirm_reference->chi2 : r.gap_before.chi2, r.gap_after.chi2);
  r.explains = r.score > 0.0;
  r.significant = r.score > significant_score;
  std::vector<std::pair<double, std::string>> moved;
  for (std::size_t i = 0; i < baseline.size(); ++i) {
    ObservableShift o{baseline[i].test, baseline[i].observable, baseline[i].z(), after[i].z(), fit.predicted[i].z()};
    r.observables.push_back(o);
    const double dz = o.z_after - o.z_before;
    if (std::find(s.tests.begin(), s.tests.end(), o.test) != s.tests.end() && std::abs(dz) >= 0.5)
      moved.emplace_back(std::abs(dz), observable_key(o.test, o.observable) + " z " + format("%+.2f", o.z_before) +
                                           " -> " + format("%+.2f", o.z_after));
  }
  std::sort(moved.begin(), moved.end(), [](const auto& x, const auto& y) { return x.first > y.first; });
  for (auto& m : moved) r.moved.push_back(std::move(m.second));
  if (s.tests.empty()) r.note = "touches no measured test";
  return r;
}

void rank(std::vector<RankedEffect>& ranking) {
  std::stable_sort(ranking.begin(), ranking.end(), [](const RankedEffect& a, const RankedEffect& b) {
    return a.score != b.score ? a.score > b.score : a.effect < b.effect;
  });
}

void select_forward(std::vector<RankedEffect>& ranking, const std::vector<Signature>& signatures) {
  for (auto& r : ranking) {
    r.selected = false;
    r.score_given_selected.reset();
  }
  if (ranking.empty() || !ranking.front().significant) return;
  ranking.front().selected = true;
  ranking.front().score_given_selected = ranking.front().score;
  std::vector<Comparand> current = ranking.front().after;
  for (;;) {
    const double chi2 = chi2_of(current);
    RankedEffect* best = nullptr;
    std::vector<Comparand> best_after;
    for (auto& r : ranking) {
      if (r.selected) continue;
      const auto sig = std::find_if(signatures.begin(), signatures.end(), [&](const Signature& s) { return s.effect == r.effect; });
      if (sig == signatures.end()) continue;
      auto fit = recalibrate(*sig, current);
      r.score_given_selected = aic_score(chi2, fit.chi2);
      if (!best || *r.score_given_selected > *best->score_given_selected) {
        best = &r;
        best_after = std::move(fit.predicted);
      }
    }
    if (!best || !(*best->score_given_selected > significant_score)) return;
    best->selected = true;
    current = std::move(best_after);
  }
}

std::string verdict(const WhereReport& where, const std::vector<RankedEffect>& ranking) {
  bool implausible = false;
  for (const auto& t : where.tests) implausible = implausible || t.implausible();
  std::vector<const RankedEffect*> significant;
  for (const auto& r : ranking)
    if (r.selected) significant.push_back(&r);
  auto describe = [](const RankedEffect& r) {
    return r.effect + " (" + r.stage + ", " + r.parameter + " = " + value_text(r.value) + (r.unit.empty() || r.unit == "1" ? "" : " " + r.unit) +
           ": score " + format("%.1f", r.score) + ", chi2 " +
           (r.confirm_reference ? format("%.1f", r.confirm_reference->chi2) + " -> " + format("%.1f", r.gap_after.chi2) +
                                      " at the confirming seed (baseline " + format("%.1f", r.gap_before.chi2) + ")"
                                : format("%.1f", r.gap_before.chi2) + " -> " + format("%.1f", r.gap_after.chi2) +
                                      (r.confirmed ? " confirmed" : " predicted")) +
           ")";
  };
  if (!implausible) {
    std::string v = "no significant gap: no test is implausible (max |z| <= " + format("%g", implausibility_cutoff) + ")";
    if (!significant.empty()) v += "; still, " + describe(*significant.front()) + " would lower chi2 significantly";
    return v;
  }
  if (!significant.empty()) {
    std::string v = describe(*significant.front()) + " explains the gap";
    for (std::size_t i = 1; i < significant.size(); ++i)
      v += std::string(i > 1 ? "," : "; with it, also") + " " + significant[i]->effect + " (score " +
           format("%.1f", *significant[i]->score_given_selected) + " given the ones before)";
    std::string alone;
    for (const auto& r : ranking)
      if (r.significant && !r.selected) alone += (alone.empty() ? "" : ", ") + r.effect;
    if (!alone.empty()) v += "; significant alone but not beyond the selected: " + alone;
    return v;
  }
  if (ranking.empty()) return "the gap is significant, and no candidate effect was tried";
  if (ranking.front().explains)
    return "no effect in the catalogue explains the gap significantly (score > " + format("%g", significant_score) +
           "); best: " + describe(ranking.front());
  return "no effect in the catalogue explains the gap";
}

std::map<std::string, std::vector<std::string>> parse_test_sets(const std::vector<std::string>& arguments,
                                                                const std::string& option) {
  std::map<std::string, std::vector<std::string>> sets;
  for (const auto& set : arguments) {
    const auto colon = set.find(':');
    if (colon == std::string::npos || colon == 0 || set.find('=', colon) == std::string::npos)
      throw std::invalid_argument(option + " '" + set + "': expected TEST:KEY=VALUE, e.g. repose:repeats=3");
    const std::string test = set.substr(0, colon);
    try {
      lab::find_lab_test(test);
    } catch (const std::exception& e) {
      throw std::invalid_argument(option + " '" + set + "': " + e.what());
    }
    sets[test].push_back(set.substr(colon + 1));
  }
  return sets;
}

Diagnosis diagnose(const MeasurementSet& measured_in, const DiagnoseOptions& o) {
  if (o.runs.empty()) throw std::invalid_argument("gap diagnose: a folder for the runs is required");
  if (o.confirm < 0) throw std::invalid_argument("gap diagnose: expected --confirm >= 0");
  std::vector<const Effect*> candidates;
  std::vector<Effect> all = effects();
  if (o.effects.empty()) {
    for (const auto& e : all) candidates.push_back(&find_effect(e.name));
  } else if (!(o.effects.size() == 1 && o.effects.front() == "none")) {
    for (const auto& name : o.effects) candidates.push_back(&find_effect(name));
  }

  std::vector<std::string> measured_tests;
  for (const auto& m : measured_in.measurements)
    if (std::find(measured_tests.begin(), measured_tests.end(), m.test) == measured_tests.end()) measured_tests.push_back(m.test);
  for (const auto& t : o.tests)
    if (std::find(measured_tests.begin(), measured_tests.end(), t) == measured_tests.end())
      throw std::invalid_argument("gap diagnose: test '" + t + "' is not in the measurement file " + measured_in.source);
  MeasurementSet measured = measured_in;
  if (!o.tests.empty()) {
    auto chosen = [&](const std::string& t) { return std::find(o.tests.begin(), o.tests.end(), t) != o.tests.end(); };
    measured.measurements.erase(std::remove_if(measured.measurements.begin(), measured.measurements.end(),
                                               [&](const Measurement& m) { return !chosen(m.test); }),
                                measured.measurements.end());
    measured.curves.erase(std::remove_if(measured.curves.begin(), measured.curves.end(),
                                         [&](const MeasuredCurve& c) { return !chosen(c.test); }),
                          measured.curves.end());
    measured_tests = o.tests;
  }
  std::set<std::string> registered;
  for (const auto& t : lab::lab_tests()) registered.insert(t.name);

  auto setup_sets = [&](const std::string& test) { return sets_of(o, test); };
  auto setup_config = [&](const std::string& test) { return config_of(o, test); };
  auto run_options = [&](const std::string& test, std::vector<std::string> sets, const fs::path& out, std::uint64_t seed) {
    return lab_run_options(o, test, std::move(sets), out, seed);
  };
  auto log = [&](const std::string& line) {
    if (o.log) o.log(line);
  };

  Diagnosis d;
  d.source = measured.source;
  d.seed = o.seed;
  d.confirm_seed = o.confirm_seed.value_or(o.seed + 1000);
  if (d.confirm_seed == o.seed) throw std::invalid_argument("gap diagnose: the confirming seed must differ from --seed");
  d.baseline_seed = baseline_seed_of(o);
  if (d.baseline_seed == o.seed || d.baseline_seed == d.confirm_seed)
    throw std::invalid_argument("gap diagnose: the baseline seed must differ from --seed (the signatures') and the confirming seed");

  std::map<std::string, nlohmann::json> neutral;
  for (const auto& t : measured_tests) {
    if (!registered.count(t)) continue;
    if (const auto given = o.baseline.find(t); given != o.baseline.end()) {
      d.baseline[t] = given->second;
      if (from_run(given->second, o.seed, o.quick, o.threads, setup_sets(t), setup_config(t))) neutral[t] = given->second;
      continue;
    }
    if (!o.run_missing_baseline) continue;
    log("baseline " + t);
    // Its own seed: the signatures' neutral twin (seed) is run below, as for a given baseline.
    d.baseline[t] = run_or_reuse(t, run_options(t, setup_sets(t), o.runs / "baseline" / t, d.baseline_seed));
  }
  d.where = locate_gap(measured, d.baseline);
  if (const auto r = d.baseline.find("repose"); r != d.baseline.end())
    d.consistency = check_parameters(r->second, o.calibrated, measured_in, d.where);  // every measurement, even of tests left out
  d.counted = comparands(d.where);
  d.gap_before = total_gap(d.counted);

  std::vector<std::string> counted_tests;
  for (const auto& c : d.counted)
    if (std::find(counted_tests.begin(), counted_tests.end(), c.test) == counted_tests.end()) counted_tests.push_back(c.test);
  // The signatures' differences are taken from a neutral twin at their own seed, never from the
  // baseline (run at baseline_seed, or given: a campaign's verification runs) unless a given one
  // came from exactly that run.
  std::set<std::string> touched;
  for (const auto* e : candidates)
    for (const auto& t : e->tests)
      if (std::find(counted_tests.begin(), counted_tests.end(), t) != counted_tests.end()) touched.insert(t);
  for (const auto& t : touched)
    if (!neutral.count(t)) {
      log("neutral reference " + t);
      neutral[t] = run_or_reuse(t, run_options(t, setup_sets(t), o.runs / "neutral" / t, o.seed));
    }

  const SignatureRunOptions sro = signature_run_options(o, neutral);
  for (const auto* e : candidates) {
    log("signature " + e->name);
    d.signatures.push_back(measure_signature(*e, counted_tests, sro));
  }

  for (const auto& s : d.signatures) d.ranking.push_back(assess(s, d.counted));
  rank(d.ranking);

  // Confirming runs for the best K by the predicted score, each paired with a neutral twin at the
  // confirming seed (method 4).
  std::map<std::string, nlohmann::json> confirm_neutral;  // by test, run once
  auto reference_of = [&](const Signature& sig, std::string& failure) {
    std::vector<Comparand> reference = d.counted;
    std::vector<std::string> ignored;
    for (const auto& t : sig.tests) {
      try {
        if (!confirm_neutral.count(t)) {
          log("confirm neutral " + t);
          confirm_neutral[t] = run_or_reuse(t, run_options(t, setup_sets(t), o.runs / "confirm" / "neutral" / t, d.confirm_seed));
        }
        replace_with_result(reference, t, confirm_neutral[t], ignored);
      } catch (const std::exception& e) {
        failure += (failure.empty() ? "" : "; ") + t + " (neutral): " + e.what();
      }
    }
    return reference;
  };
  int confirmed = 0;
  for (auto& r : d.ranking) {
    if (confirmed >= o.confirm) break;
    const auto sig = std::find_if(d.signatures.begin(), d.signatures.end(), [&](const Signature& s) { return s.effect == r.effect; });
    if (sig->tests.empty()) continue;
    ++confirmed;
    const Effect& effect = find_effect(r.effect);
    auto comps = recalibrate(*sig, d.counted).predicted;
    std::vector<std::string> missing;
    std::string failure;
    const auto reference = reference_of(*sig, failure);
    for (const auto& t : sig->tests) {
      if (!failure.empty()) break;
      log("confirm " + r.effect + "=" + value_folder(r.value) + " " + t);
      auto run = run_options(t, probe_sets(effect, r.value, t, sro),
                             o.runs / "confirm" / r.effect / value_folder(r.value) / t, d.confirm_seed);
      if (remeasures(effect, t) && confirm_neutral.count(t) && confirm_neutral[t].contains("out"))
        run.sets.push_back(assign("measurement.piles_from",
                                  fs::absolute(confirm_neutral[t]["out"].get<std::string>()).string()));
      try {
        replace_with_result(comps, t, run_or_reuse(t, run), missing);
      } catch (const std::exception& e) {
        failure += (failure.empty() ? "" : "; ") + t + ": " + e.what();
      }
    }
    if (!failure.empty()) {
      r.note = "confirming run failed (" + failure + "); gap_after is the predicted one";
      continue;
    }
    const std::string note = r.note;
    r = assess(*sig, d.counted, comps, reference);
    r.note = note;
    if (!missing.empty()) {
      std::string list;
      for (const auto& m : missing) list += (list.empty() ? "" : ", ") + m;
      r.note += std::string(r.note.empty() ? "" : "; ") + "not in the confirming run (predicted kept): " + list;
    }
  }
  rank(d.ranking);
  select_forward(d.ranking, d.signatures);
  d.verdict = verdict(d.where, d.ranking);
  return d;
}

CampaignBaseline campaign_baseline(const fs::path& dir) {
  auto folder = campaign::open_campaign_folder(dir);
  const auto& c = folder.campaign;
  if (!folder.db.analysis_json())
    throw std::invalid_argument(dir.string() + ": the campaign is not analysed yet; run `calbench campaign analyze " +
                                dir.string() + "` first");
  const auto analysis = campaign::analyze_campaign(folder);
  if (!analysis.optimized || analysis.optimum.solutions.empty())
    throw std::invalid_argument(dir.string() + ": the campaign has no optimum (its file has no [target]), so no calibrated point");
  const auto& best = analysis.optimum.solutions.front();

  CampaignBaseline b;
  b.test = c.test;
  b.config_file = c.config_file;
  b.sets = c.sets;
  std::string point;
  for (std::size_t i = 0; i < c.factors.size(); ++i) {
    const double v = best.actual(static_cast<Eigen::Index>(i));
    b.sets.push_back(assign(c.factors[i].key, v));
    b.calibrated.push_back(c.factors[i].key);
    point += (point.empty() ? "" : ", ") + c.factors[i].key + " = " + format("%.4g", v);
  }
  b.summary = "campaign " + c.name + " (" + dir.string() + "): " + c.test + " at its optimum " + point;

  std::vector<nlohmann::json> runs;
  bool other_optimum = false;
  for (const auto& row : folder.db.runs("verification")) {
    if (row.status != "done" || row.result_json.empty()) continue;
    for (std::size_t i = 0; i < c.factors.size(); ++i)
      if (std::abs(row.coded[i] - best.coded(static_cast<Eigen::Index>(i))) > 1e-9) other_optimum = true;
    runs.push_back(nlohmann::json::parse(row.result_json));
  }
  if (other_optimum) {
    b.summary += "; its verification runs are at another optimum than this analysis, so they are not used";
  } else if (!runs.empty()) {
    nlohmann::json merged = runs.front();
    std::vector<double> samples;
    nlohmann::json repeats = nlohmann::json::array();
    for (const auto& r : runs) {
      for (const auto& s : r.value("samples", nlohmann::json::array())) samples.push_back(s.get<double>());
      if (r.contains("details") && r["details"].contains("repeats") && r["details"]["repeats"].is_array())
        for (const auto& rep : r["details"]["repeats"]) repeats.push_back(rep);
    }
    if (!samples.empty()) {
      merged.update(lab::summarise(samples));
      merged["samples"] = samples;
      if (merged.contains("details") && merged["details"].is_object()) merged["details"]["repeats"] = repeats;
      merged["merged_verification_runs"] = runs.size();
      b.verification = merged;
      b.verification_runs = static_cast<int>(runs.size());
      b.summary += "; baseline = its " + std::to_string(runs.size()) + " verification run(s)";
    }
  }
  if (c.quick) b.summary += " (the campaign ran at --quick)";
  return b;
}

nlohmann::json diagnosis_json(const Diagnosis& d) {
  nlohmann::json j = where_json(d.where);
  j["consistency"] = consistency_json(d.consistency);
  nlohmann::json ranking = nlohmann::json::array();
  for (const auto& r : d.ranking) {
    nlohmann::json obs = nlohmann::json::array();
    for (const auto& o : r.observables)
      obs.push_back({{"test", o.test},
                     {"observable", o.observable},
                     {"z_before", o.z_before},
                     {"z_after", o.z_after},
                     {"z_after_predicted", o.z_after_predicted ? nlohmann::json(*o.z_after_predicted) : nlohmann::json()}});
    ranking.push_back({{"effect", r.effect},
                       {"stage", r.stage},
                       {"parameter", r.parameter},
                       {"unit", r.unit},
                       {"value", to_json(r.value)},
                       {"score", r.score},
                       {"explains", r.explains},
                       {"significant", r.significant},
                       {"selected", r.selected},
                       {"score_given_selected", r.score_given_selected ? nlohmann::json(*r.score_given_selected) : nlohmann::json()},
                       {"confirmed", r.confirmed},
                       {"gap_before", r.gap_before.chi2},
                       {"gap_after", r.gap_after.chi2},
                       {"gap_after_predicted", r.gap_after_predicted.chi2},
                       {"confirm_reference_gap", r.confirm_reference ? nlohmann::json(r.confirm_reference->chi2) : nlohmann::json()},
                       {"gap_after_se", r.gap_after.se},
                       {"rms_z_before", r.gap_before.rms_z},
                       {"rms_z_after", r.gap_after.rms_z},
                       {"rms_z_after_se", r.gap_after.rms_z_se},
                       {"moved", r.moved},
                       {"note", r.note},
                       {"observables", obs}});
  }
  nlohmann::json signatures = nlohmann::json::object();
  for (const auto& s : d.signatures) signatures[s.effect] = signature_json(s);
  j["ranking"] = ranking;
  j["signatures"] = signatures;
  j["verdict"] = d.verdict;
  j["gap_before"] = total_json(d.gap_before);
  j["seed"] = d.seed;
  j["confirm_seed"] = d.confirm_seed;
  j["baseline_seed"] = d.baseline_seed;
  j["significant_score"] = significant_score;
  j["score"] = "delta AIC = chi2_before - chi2_after - 2 (one extra parameter); explains above 0, significant above 10";
  return j;
}

std::string ranking_table(const Diagnosis& d) {
  std::ostringstream out;
  char line[512];
  out << "gap before: chi2 " << format("%.2f", d.gap_before.chi2) << " +- " << format("%.2f", d.gap_before.se)
      << " over " << d.gap_before.n << " counted observables, rms z " << format("%.2f", d.gap_before.rms_z) << "\n\n";
  if (d.ranking.empty()) {
    out << "no candidate effect was tried\n\nverdict: " << d.verdict << '\n';
    return out.str();
  }
  std::snprintf(line, sizeof line, "%-4s %-20s %-12s %-18s %12s %8s %18s %10s  %s\n", "rank", "effect", "stage",
                "parameter", "value", "score", "chi2 after (+-se)", "predicted", "");
  out << line;
  int k = 0;
  for (const auto& r : d.ranking) {
    std::snprintf(line, sizeof line, "%-4d %-20s %-12s %-18s %12s %8.1f %10.2f (%5.2f) %10.2f  %s\n", ++k,
                  r.effect.c_str(), r.stage.c_str(), r.parameter.c_str(), value_text(r.value).c_str(), r.score,
                  r.gap_after.chi2, r.gap_after.se, r.gap_after_predicted.chi2,
                  r.selected       ? "SELECTED"
                  : r.significant  ? ("significant alone, not beyond the selected (" +
                                     format("%.1f", r.score_given_selected.value_or(0.0)) + ")").c_str()
                  : r.explains     ? "explains (not significant)"
                                   : "");
    out << line;
    if (!r.moved.empty()) {
      out << "       moved:";
      for (std::size_t i = 0; i < r.moved.size() && i < 4; ++i) out << (i ? "; " : " ") << r.moved[i];
      if (r.moved.size() > 4) out << "; ...";
      out << '\n';
    }
    if (r.confirm_reference)
      out << "       confirmed at seed " << d.confirm_seed << ": chi2 " << format("%.2f", r.confirm_reference->chi2)
          << " (neutral twin) -> " << format("%.2f", r.gap_after.chi2) << '\n';
    if (!r.note.empty()) out << "       note: " << r.note << '\n';
  }
  out << "(score = chi2_before - chi2_after - 2, delta AIC; explains above 0, significant above "
      << format("%g", significant_score) << "; chi2 after is a confirming run at seed " << d.confirm_seed
      << " where marked confirmed in --json, its score taken against the neutral twin at that seed "
         "(confirm_reference_gap), else predicted)\n\nverdict: " << d.verdict << '\n';
  return out.str();
}

}  // namespace calbench::gap
