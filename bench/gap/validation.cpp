#include "bench/gap/validation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>
#include <stdexcept>

#include "bench/gap/diagnose.hpp"
#include "bench/gap/measurements.hpp"
#include "bench/gap/signature.hpp"
#include "bench/gap/synth.hpp"
#include "bench/io/files.hpp"
#include "bench/lab/lab_test.hpp"
#include "common/number_text.hpp"

namespace calbench::gap {
namespace fs = std::filesystem;

namespace {

bool contains(const std::vector<std::string>& list, const std::string& s) {
  return std::find(list.begin(), list.end(), s) != list.end();
}

std::string join(const std::vector<std::string>& list, const std::string& separator) {
  std::string out;
  for (const auto& s : list) out += (out.empty() ? "" : separator) + s;
  return out;
}

std::string format(const char* f, double v) { return common::printf_text(f, v); }

// FNV-1a, 64 bit: a stable hash of the case id (std::hash may differ between libraries).
std::uint64_t fnv1a(const std::string& s) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (const unsigned char c : s) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

// The tests of `effect` among `tests`, in the effect's order.
std::vector<std::string> touched(const Effect& effect, const std::vector<std::string>& tests) {
  std::vector<std::string> out;
  for (const auto& t : effect.tests)
    if (contains(tests, t)) out.push_back(t);
  return out;
}

// Empty if every measured test the effect touches accepts `value`, else the first refusal.
std::string refusal(const Effect& effect, const EffectValue& value, const std::vector<std::string>& tests, bool quick) {
  for (const auto& t : touched(effect, tests)) {
    try {
      effect.overrides(t, value, baseline_config(t, quick).root());
    } catch (const std::exception& e) {
      return t + ": " + e.what();
    }
  }
  return {};
}

struct Strength {
  EffectValue value;
  std::string label;
};

// The strength rule of validation.hpp for one effect.
std::vector<Strength> strengths(const Effect& effect, const std::vector<std::string>& labels,
                                const std::vector<std::string>& tests, bool quick, std::vector<std::string>& notes) {
  const auto& p = effect.parameter;
  std::vector<Strength> out;
  if (p.is_choice()) {
    for (std::size_t i = 1; i < p.choices.size(); ++i) {
      const std::string why = refusal(effect, p.choices[i], tests, quick);
      if (why.empty())
        out.push_back({p.choices[i], "choice"});
      else
        notes.push_back(effect.name + "=" + p.choices[i] + " dropped: " + why);
    }
    return out;
  }
  const double t0 = std::get<double>(p.neutral);
  const bool factor = is_factor(p);
  auto distance = [&](double end) { return factor ? std::abs(std::log(end / t0)) : std::abs(end - t0); };
  const double end = distance(p.high) >= distance(p.low) ? p.high : p.low;
  for (const auto& label : labels) {
    const double f = label == "half" ? 0.5 : 1.0;
    double v = f == 1.0 ? end : factor ? t0 * std::pow(end / t0, f) : t0 + f * (end - t0);
    std::string why = refusal(effect, v, tests, quick);
    if (!why.empty() && std::round(v) != v && refusal(effect, std::round(v), tests, quick).empty()) {
      v = std::round(v);
      why.clear();
    }
    if (!why.empty()) {
      notes.push_back(effect.name + "=" + value_folder(v) + " (" + label + ") dropped: " + why);
      continue;
    }
    const bool seen = std::any_of(out.begin(), out.end(), [&](const Strength& s) { return std::get<double>(s.value) == v; });
    if (seen || v == t0) {
      notes.push_back(effect.name + " " + label + " = " + value_folder(v) + " is another strength's value or neutral: dropped");
      continue;
    }
    out.push_back({v, label});
  }
  return out;
}

nlohmann::json case_json(const ValidationCase& c) {
  return {{"id", c.id},
          {"effect", c.control() ? nlohmann::json(nullptr) : nlohmann::json(c.effect)},
          {"value", c.control() ? nlohmann::json(nullptr) : to_json(c.value)},
          {"strength", c.strength},
          {"seed", c.seed}};
}

fs::path case_folder(const fs::path& out, const ValidationCase& c) { return out / "cases" / c.id; }

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (const char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::string value_text(const nlohmann::json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_number()) return value_folder(v.get<double>());
  return "";
}

// Gnuplot string literal in single quotes (no escapes inside them but '').
std::string gnuplot_quoted(const std::string& s) {
  std::string q = "'";
  for (const char c : s) q += c == '\'' ? std::string("''") : std::string(1, c);
  return q + "'";
}

}  // namespace

std::uint64_t case_seed(std::uint64_t seed, const std::string& id) {
  return lab::splitmix64(lab::splitmix64(seed) ^ fnv1a(id));
}

PlannedSuite plan_validation(const ValidationPlan& plan) {
  if (plan.controls < 0) throw std::invalid_argument("gap validate: expected --controls >= 0, got " + std::to_string(plan.controls));
  for (const auto& s : plan.strengths)
    if (s != "half" && s != "full")
      throw std::invalid_argument("gap validate: expected --strengths among half, full; got '" + s + "'");
  const auto catalogue = effects();

  PlannedSuite suite;
  std::vector<std::string> registered;
  for (const auto& t : lab::lab_tests()) registered.push_back(t.name);
  if (plan.tests.empty()) {
    for (const auto& t : registered)
      if (std::any_of(catalogue.begin(), catalogue.end(), [&](const Effect& e) { return contains(e.tests, t); }))
        suite.tests.push_back(t);
  } else {
    for (const auto& t : plan.tests) {
      lab::find_lab_test(t);  // names the known tests if there is none called t
      if (!contains(suite.tests, t)) suite.tests.push_back(t);
    }
  }

  if (plan.candidates.empty()) {
    for (const auto& e : catalogue) suite.candidates.push_back(e.name);
  } else {
    for (const auto& name : plan.candidates)
      if (!contains(suite.candidates, find_effect(name).name)) suite.candidates.push_back(name);
  }

  std::vector<std::string> hidden;
  if (plan.effects.empty()) {
    for (const auto& e : catalogue)
      if (!touched(e, suite.tests).empty()) hidden.push_back(e.name);
  } else {
    for (const auto& name : plan.effects) {
      const Effect& e = find_effect(name);
      if (touched(e, suite.tests).empty())
        throw std::invalid_argument("gap validate: effect '" + name + "' touches none of the measured tests (" +
                                    join(suite.tests, ", ") + "); it touches " + join(e.tests, ", "));
      if (!contains(hidden, name)) hidden.push_back(name);
    }
    // Catalogue order whatever the order given, so cases and matrix rows read alike in every run.
    std::vector<std::string> ordered;
    for (const auto& e : catalogue)
      if (contains(hidden, e.name)) ordered.push_back(e.name);
    hidden = ordered;
  }

  for (const auto& name : hidden) {
    const Effect& e = find_effect(name);
    for (const auto& s : strengths(e, plan.strengths, suite.tests, plan.quick, suite.notes)) {
      ValidationCase c;
      c.effect = name;
      c.value = s.value;
      c.strength = s.label;
      c.id = name + "=" + value_folder(s.value);
      c.seed = case_seed(plan.seed, c.id);
      suite.cases.push_back(std::move(c));
    }
  }
  for (int k = 1; k <= plan.controls; ++k) {
    ValidationCase c;
    c.id = "control-" + std::to_string(k);
    c.value = 0.0;
    c.strength = "control";
    c.seed = case_seed(plan.seed, c.id);
    suite.cases.push_back(std::move(c));
  }
  return suite;
}

std::string CaseOutcome::answer() const {
  if (!ranking.empty() && ranking.front().significant) return ranking.front().effect;
  return "none";
}

std::vector<std::string> CaseOutcome::significant() const {
  std::vector<std::string> out;
  for (const auto& r : ranking)
    if (r.significant) out.push_back(r.effect);
  return out;
}

double CaseOutcome::chi2_after() const {
  if (answer() == "none") return chi2_before;
  return ranking.front().chi2_after;
}

double CaseOutcome::chi2_before_answer() const {
  return answer() != "none" && ranking.front().chi2_reference ? *ranking.front().chi2_reference : chi2_before;
}

double CaseOutcome::gap_removed() const {
  const double before = chi2_before_answer();
  if (!(before > 0.0)) return 0.0;
  return (before - chi2_after()) / before;
}

std::optional<int> CaseOutcome::hidden_rank() const {
  for (std::size_t i = 0; i < ranking.size(); ++i)
    if (ranking[i].effect == validation_case.effect) return static_cast<int>(i) + 1;
  return std::nullopt;
}

nlohmann::json outcome_json(const CaseOutcome& o) {
  nlohmann::json ranking = nlohmann::json::array();
  for (const auto& r : o.ranking)
    ranking.push_back({{"effect", r.effect},
                       {"value", r.value},
                       {"score", r.score},
                       {"significant", r.significant},
                       {"confirmed", r.confirmed},
                       {"chi2_after", r.chi2_after},
                       {"chi2_reference", r.chi2_reference ? nlohmann::json(*r.chi2_reference) : nlohmann::json()}});
  auto j = case_json(o.validation_case);
  j["ranking"] = ranking;
  j["implausible_tests"] = o.implausible_tests;
  j["verdict"] = o.verdict;
  j["chi2_before"] = o.chi2_before;
  j["n_observables"] = o.n_observables;
  j["seconds"] = o.seconds;
  // Derived, for readers of the file; outcome_from_json() recomputes them.
  j["answer"] = o.answer();
  j["hit"] = !o.validation_case.control() && o.answer() == o.validation_case.effect;
  j["chi2_after"] = o.chi2_after();
  j["gap_removed"] = o.gap_removed();
  const auto rank = o.hidden_rank();
  j["hidden_rank"] = rank ? nlohmann::json(*rank) : nlohmann::json(nullptr);
  return j;
}

CaseOutcome outcome_from_json(const nlohmann::json& j, const std::string& source) {
  try {
    CaseOutcome o;
    auto& c = o.validation_case;
    c.id = j.at("id").get<std::string>();
    c.strength = j.at("strength").get<std::string>();
    c.seed = j.at("seed").get<std::uint64_t>();
    if (!j.at("effect").is_null()) {
      c.effect = j.at("effect").get<std::string>();
      const auto& v = j.at("value");
      c.value = v.is_string() ? EffectValue(v.get<std::string>()) : EffectValue(v.get<double>());
    } else {
      c.value = 0.0;
    }
    for (const auto& r : j.at("ranking")) {
      RankedAnswer a;
      a.effect = r.at("effect").get<std::string>();
      a.value = r.at("value");
      a.score = r.at("score").get<double>();
      a.significant = r.at("significant").get<bool>();
      a.confirmed = r.at("confirmed").get<bool>();
      a.chi2_after = r.at("chi2_after").get<double>();
      if (r.contains("chi2_reference") && r["chi2_reference"].is_number()) a.chi2_reference = r["chi2_reference"].get<double>();
      o.ranking.push_back(std::move(a));
    }
    o.implausible_tests = j.at("implausible_tests").get<std::vector<std::string>>();
    o.verdict = j.at("verdict").get<std::string>();
    o.chi2_before = j.at("chi2_before").get<double>();
    o.n_observables = j.at("n_observables").get<int>();
    o.seconds = j.at("seconds").get<double>();
    return o;
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument(source + ": not a validation case outcome (" + e.what() + ")");
  }
}

ValidationScores score_validation(const std::vector<CaseOutcome>& outcomes, const std::vector<std::string>& candidates) {
  ValidationScores s;
  s.columns = candidates;
  for (const auto& o : outcomes) {
    const std::string a = o.answer();
    if (a != "none" && !contains(s.columns, a)) s.columns.push_back(a);
  }
  s.columns.push_back("none");
  bool any_control = false;
  for (const auto& o : outcomes) {
    if (o.validation_case.control())
      any_control = true;
    else if (!contains(s.rows, o.validation_case.effect))
      s.rows.push_back(o.validation_case.effect);
  }
  if (any_control) s.rows.push_back("control");
  for (const auto& r : s.rows)
    for (const auto& c : s.columns) s.confusion[r][c] = 0;

  std::vector<double> removed;
  for (const auto& o : outcomes) {
    const auto& c = o.validation_case;
    const std::string a = o.answer();
    if (c.control()) {
      ++s.controls;
      ++s.confusion["control"][a];
      if (a != "none") ++s.false_alarms;
      continue;
    }
    ++s.effect_cases;
    ++s.confusion[c.effect][a];
    const bool detectable = !o.implausible_tests.empty();
    bool top2 = false;
    const auto sig = o.significant();
    for (std::size_t i = 0; i < sig.size() && i < 2; ++i) top2 = top2 || sig[i] == c.effect;
    s.top1_hits += a == c.effect;
    s.top2_hits += top2;
    if (detectable) {
      ++s.detectable_cases;
      s.detectable_top1_hits += a == c.effect;
      s.detectable_top2_hits += top2;
    } else {
      s.undetectable_named += a == c.effect;
      s.undetectable_misattributed += a != "none" && a != c.effect;
    }
    removed.push_back(o.gap_removed());
  }
  if (s.effect_cases > 0) {
    s.top1 = double(s.top1_hits) / s.effect_cases;
    s.top2 = double(s.top2_hits) / s.effect_cases;
  }
  if (s.detectable_cases > 0) {
    s.detectable_top1 = double(s.detectable_top1_hits) / s.detectable_cases;
    s.detectable_top2 = double(s.detectable_top2_hits) / s.detectable_cases;
  }
  s.gap_removed_n = static_cast<int>(removed.size());
  s.gap_removed_median = median(removed);
  if (!removed.empty()) {
    double sum = 0.0;
    for (const double r : removed) sum += r;
    s.gap_removed_mean = sum / static_cast<double>(removed.size());
  }
  return s;
}

nlohmann::json validation_json(const std::vector<CaseOutcome>& outcomes, const ValidationScores& s,
                               const FailedCases& failed) {
  nlohmann::json failures = nlohmann::json::array();
  for (const auto& [id, why] : failed) failures.push_back({{"id", id}, {"error", why}});
  nlohmann::json cases = nlohmann::json::array();
  for (const auto& o : outcomes) cases.push_back(outcome_json(o));
  nlohmann::json counts = nlohmann::json::object();
  for (const auto& r : s.rows) {
    nlohmann::json row = nlohmann::json::object();
    for (const auto& c : s.columns) row[c] = s.confusion.at(r).at(c);
    counts[r] = row;
  }
  return {{"cases", cases},
          {"top1", s.top1},
          {"top2", s.top2},
          {"confusion", {{"rows", s.rows}, {"columns", s.columns}, {"counts", counts}}},
          {"false_alarms", s.false_alarms},
          {"gap_removed", {{"median", s.gap_removed_median}, {"mean", s.gap_removed_mean}, {"n", s.gap_removed_n}}},
          {"detectable",
           {{"cases", s.detectable_cases},
            {"top1", s.detectable_top1},
            {"top2", s.detectable_top2},
            {"top1_hits", s.detectable_top1_hits},
            {"top2_hits", s.detectable_top2_hits},
            {"undetectable_named", s.undetectable_named},
            {"undetectable_misattributed", s.undetectable_misattributed},
            {"rule", "detectable = the where-part finds some test implausible (max |z| > 3)"}}},
          {"counts",
           {{"effect_cases", s.effect_cases},
            {"controls", s.controls},
            {"top1_hits", s.top1_hits},
            {"top2_hits", s.top2_hits}}},
          {"failed", failures},
          {"rule",
           "answer = top-ranked effect if significant (delta AIC > 10), else none; top2 = hidden effect among the first "
           "two significant; false alarm = a control whose answer is not none; gap_removed = (chi2_before - "
           "chi2_after) / chi2_before of the answer, chi2_before the neutral twin's at the confirming seed where "
           "the answer was confirmed, 0 for none"}};
}

std::string cases_csv(const std::vector<CaseOutcome>& outcomes) {
  std::ostringstream out;
  out << "id,effect,value,strength,seed,answer,hit,hidden_rank,answer_score,significant,implausible_tests,"
         "chi2_before,chi2_after,gap_removed,n_observables,seconds,chi2_before_answer\n";
  for (const auto& o : outcomes) {
    const auto& c = o.validation_case;
    const auto rank = o.hidden_rank();
    out << csv_field(c.id) << ',' << c.effect << ',' << (c.control() ? "" : csv_field(value_text(to_json(c.value))))
        << ',' << c.strength << ',' << c.seed << ',' << o.answer() << ','
        << (c.control() ? "" : (o.answer() == c.effect ? "1" : "0")) << ',' << (rank ? std::to_string(*rank) : "")
        << ',' << (o.ranking.empty() ? "" : format("%.6g", o.ranking.front().score)) << ','
        << csv_field(join(o.significant(), ";")) << ',' << csv_field(join(o.implausible_tests, ";")) << ','
        << format("%.6g", o.chi2_before) << ',' << format("%.6g", o.chi2_after()) << ','
        << format("%.6g", o.gap_removed()) << ',' << o.n_observables << ',' << format("%.1f", o.seconds) << ','
        << format("%.6g", o.chi2_before_answer()) << '\n';
  }
  return out.str();
}

std::string confusion_csv(const ValidationScores& s) {
  std::ostringstream out;
  out << "hidden";
  for (const auto& c : s.columns) out << ',' << c;
  out << '\n';
  for (const auto& r : s.rows) {
    out << r;
    for (const auto& c : s.columns) out << ',' << s.confusion.at(r).at(c);
    out << '\n';
  }
  return out.str();
}

std::string validation_summary(const std::vector<CaseOutcome>& outcomes, const ValidationScores& s,
                               const FailedCases& failed) {
  std::ostringstream out;
  out << "Blind validation of the gap diagnosis (bench/gap/validation.hpp)\n"
      << "effect cases " << s.effect_cases << ", controls " << s.controls << '\n'
      << "top-1 " << format("%.3f", s.top1) << " (" << s.top1_hits << "/" << s.effect_cases << "), top-2 "
      << format("%.3f", s.top2) << " (" << s.top2_hits << "/" << s.effect_cases << ")\n"
      << "detectable cases (some test implausible) " << s.detectable_cases << ": top-1 "
      << format("%.3f", s.detectable_top1) << " (" << s.detectable_top1_hits << "/" << s.detectable_cases << "), top-2 "
      << format("%.3f", s.detectable_top2) << " (" << s.detectable_top2_hits << "/" << s.detectable_cases << ")\n"
      << "undetectable cases (" << s.effect_cases - s.detectable_cases << "): named all the same "
      << s.undetectable_named << ", a wrong effect named " << s.undetectable_misattributed << '\n'
      << "false alarms on controls " << s.false_alarms << "/" << s.controls << '\n'
      << "gap removed by the answer (effect cases): median " << format("%.3f", s.gap_removed_median) << ", mean "
      << format("%.3f", s.gap_removed_mean) << '\n'
      << "\nconfusion (rows: hidden effect; columns: the diagnosis' answer)\n";
  std::size_t width = 8;
  for (const auto& r : s.rows) width = std::max(width, r.size());
  for (std::size_t k = 0; k < s.columns.size(); ++k) out << "  c" << k << " = " << s.columns[k] << '\n';
  out << std::string(width, ' ');
  for (std::size_t k = 0; k < s.columns.size(); ++k) {
    const std::string label = "c" + std::to_string(k);
    out << std::string(label.size() < 5 ? 5 - label.size() : 1, ' ') << label;
  }
  out << '\n';
  for (const auto& r : s.rows) {
    out << r << std::string(width - r.size(), ' ');
    for (const auto& c : s.columns) out << format("%5.0f", s.confusion.at(r).at(c));
    out << '\n';
  }
  out << "\ncases (answer, score, chi2 before -> after, removed, wall time; undet = no test implausible,\n"
         "so 'none' is a right answer there; UNDET = a wrong effect named there)\n";
  for (const auto& o : outcomes) {
    const auto& c = o.validation_case;
    const std::string a = o.answer();
    const bool undetectable = !c.control() && o.implausible_tests.empty();
    out << (c.control() ? (a == "none" ? "  ok   " : "  ALARM")
            : a == c.effect ? "  hit  "
            : undetectable  ? (a == "none" ? "  undet" : "  UNDET")  // a == effect is a hit above
                            : "  miss ")
        << ' ' << c.id << ": " << a;
    if (!o.ranking.empty()) out << " (top " << o.ranking.front().effect << format(" %.1f", o.ranking.front().score) << ")";
    out << ", chi2 " << format("%.1f", o.chi2_before_answer()) << " -> " << format("%.1f", o.chi2_after())
        << (o.chi2_before_answer() != o.chi2_before ? " paired (baseline " + format("%.1f", o.chi2_before) + ")" : "")
        << ", "
        << format("%.0f %%", 100.0 * o.gap_removed()) << ", " << format("%.0f s", o.seconds);
    if (const auto rank = o.hidden_rank(); rank && !c.control()) out << ", hidden effect ranked " << *rank;
    out << '\n';
  }
  if (!failed.empty()) {
    out << "\ncases without a score (failed or not run)\n";
    for (const auto& [id, why] : failed) out << "  " << id << ": " << why << '\n';
  }
  return out.str();
}

std::string confusion_plot_data(const ValidationScores& s) {
  std::ostringstream out;
  for (const auto& r : s.rows) {
    for (std::size_t k = 0; k < s.columns.size(); ++k)
      out << (k ? " " : "") << s.confusion.at(r).at(s.columns[k]);
    out << '\n';
  }
  return out.str();
}

std::string confusion_plot_script(const ValidationScores& s, const std::string& data_name) {
  std::ostringstream g;
  auto tics = [](const std::vector<std::string>& names) {
    std::string t = "(";
    for (std::size_t k = 0; k < names.size(); ++k) t += (k ? ", " : "") + gnuplot_quoted(names[k]) + " " + std::to_string(k);
    return t + ")";
  };
  int most = 1;
  for (const auto& [r, row] : s.confusion)
    for (const auto& [c, n] : row) most = std::max(most, n);
  g << "set termoption noenhanced\n"
    << "set title 'gap validate: hidden effect (rows) x answer of the blind diagnosis (columns)'\n"
    << "set xtics " << tics(s.columns) << " rotate by 40 right\n"
    << "set ytics " << tics(s.rows) << "\n"
    << "set xrange [-0.5:" << s.columns.size() - 0.5 << "]\n"
    << "set yrange [" << s.rows.size() - 0.5 << ":-0.5]\n"
    << "set cbrange [0:" << most << "]\n"
    << "set cblabel 'cases'\n"
    << "set palette defined (0 'white', 1 '#c6dbef', " << most << " '#08306b')\n"
    << "set tics nomirror\nunset key\nset bmargin 10\nset lmargin 22\n"
    << "plot " << gnuplot_quoted(data_name) << " matrix with image, " << gnuplot_quoted(data_name)
    << " matrix using 1:2:($3 > 0 ? sprintf('%d', $3) : '') with labels tc rgb '#d62728' font ',12'\n";
  return g.str();
}

std::optional<CaseOutcome> finished_case(const fs::path& out, const ValidationCase& c) {
  const fs::path file = case_folder(out, c) / "outcome.json";
  if (!fs::exists(file)) return std::nullopt;
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(io::read_file(file));
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument(file.string() + ": not JSON (" + e.what() + "); remove it to run the case again");
  }
  auto o = outcome_from_json(j, file.string());
  if (o.validation_case.id != c.id || o.validation_case.seed != c.seed)
    throw std::invalid_argument(file.string() + ": written for case '" + o.validation_case.id + "' seed " +
                                std::to_string(o.validation_case.seed) + ", not '" + c.id + "' seed " +
                                std::to_string(c.seed) + "; remove it to run the case again");
  return o;
}

DiagnoseOptions case_diagnose_options(const PlannedSuite& suite, const ValidationRunOptions& options) {
  DiagnoseOptions d;
  d.effects = suite.candidates;
  d.confirm = options.plan.confirm;
  d.seed = options.plan.seed;
  d.quick = options.plan.quick;
  d.threads = options.threads;
  d.runs = options.out / "runs";
  d.sets = options.plan.sets;
  return d;
}

std::vector<std::vector<std::string>> shared_run_phases(const PlannedSuite& suite) {
  std::vector<std::string> first, second;
  for (const auto& t : suite.tests) {
    first.push_back("baseline:" + t);
    first.push_back("neutral:" + t);
  }
  for (const auto& e : suite.candidates) second.push_back("signature:" + e);
  return {first, second};
}

void prepare_validation_run(const std::string& part, const PlannedSuite& suite, const ValidationRunOptions& options) {
  prepare_shared_run(part, suite.tests, case_diagnose_options(suite, options));
}

CaseOutcome run_validation_case(const ValidationCase& c, const PlannedSuite& suite, const ValidationRunOptions& options) {
  if (auto done = finished_case(options.out, c)) return *done;
  const auto start = std::chrono::steady_clock::now();
  auto log = [&](const std::string& line) {
    if (options.log) options.log(c.id + ": " + line);
  };
  const fs::path folder = case_folder(options.out, c);
  fs::create_directories(folder);
  const fs::path file = folder / "measurements.toml";
  const fs::path synth_runs = options.out / "synth" / c.id;
  if (!fs::exists(file)) {
    SynthOptions so;
    if (!c.control()) so.effects.emplace_back(&find_effect(c.effect), c.value);
    so.tests = suite.tests;
    so.seed = c.seed;
    so.quick = options.plan.quick;
    so.threads = options.threads;
    so.runs = synth_runs;
    so.sets = options.plan.sets;
    log("synthesising the measurements (" + join(suite.tests, ", ") + ")");
    const auto synthetic = synthesise(so);
    io::write_file_atomically(file, format_measurements(synthetic.measurements, synth_header(so, synthetic)));
  }

  // Blind: the diagnosis is given what a user would give it, the file, and nothing of the case.
  const auto measured = read_measurements(file);
  DiagnoseOptions d = case_diagnose_options(suite, options);
  d.log = log;
  const auto diagnosis = diagnose(measured, d);
  io::write_file_atomically(folder / "diagnosis.json", diagnosis_json(diagnosis).dump(2) + "\n");

  CaseOutcome o;
  o.validation_case = c;
  for (const auto& r : diagnosis.ranking)
    o.ranking.push_back({r.effect, to_json(r.value), r.score, r.significant, r.confirmed, r.gap_after.chi2,
                         r.confirm_reference ? std::optional<double>(r.confirm_reference->chi2) : std::nullopt});
  for (const auto& t : diagnosis.where.tests)
    if (t.implausible()) o.implausible_tests.push_back(t.test);
  o.verdict = diagnosis.verdict;
  o.chi2_before = diagnosis.gap_before.chi2;
  o.n_observables = diagnosis.gap_before.n;
  o.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  io::write_file_atomically(folder / "outcome.json", outcome_json(o).dump(2) + "\n");
  if (!options.keep_runs) {
    std::error_code ignored;
    fs::remove_all(synth_runs, ignored);
  }
  return o;
}

nlohmann::json write_validation(const fs::path& out, const std::vector<CaseOutcome>& outcomes, const ValidationScores& s,
                                const FailedCases& failed) {
  fs::create_directories(out);
  auto j = validation_json(outcomes, s, failed);
  io::write_file_atomically(out / "validation.json", j.dump(2) + "\n");
  io::write_file_atomically(out / "cases.csv", cases_csv(outcomes));
  io::write_file_atomically(out / "confusion.csv", confusion_csv(s));
  io::write_file_atomically(out / "summary.txt", validation_summary(outcomes, s, failed));
  if (!s.rows.empty()) {
    lab::RunContext figures;
    figures.out = out;
    figures.write_artefact("confusion.dat", confusion_plot_data(s));
    figures.plot("confusion.png", confusion_plot_script(s, "confusion.dat"));
  }
  return j;
}

nlohmann::json plan_json(const ValidationPlan& plan, const PlannedSuite& suite) {
  nlohmann::json cases = nlohmann::json::array();
  for (const auto& c : suite.cases) cases.push_back(case_json(c));
  nlohmann::json settings = {{"seed", plan.seed},
                             {"quick", plan.quick},
                             {"tests", suite.tests},
                             {"candidates", suite.candidates},
                             {"confirm", plan.confirm}};
  if (!plan.sets.empty()) settings["sets"] = plan.sets;  // absent when none, as in suites made before it
  return {{"settings", settings}, {"cases", cases}, {"notes", suite.notes}};
}

}  // namespace calbench::gap
