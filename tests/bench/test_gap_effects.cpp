// The effects catalogue of the gap diagnosis (bench/gap/effect.hpp, bench/gap/effects/): each
// effect's neutral value reproduces the baseline exactly (same seed, same result.json numbers) at
// --quick on the cheapest lab test it touches, and a value away from neutral does change it (else
// the neutral run would prove nothing).
#include <catch2/catch.hpp>
#include <algorithm>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "bench/gap/effect.hpp"
#include "bench/gap/signature.hpp"
#include "bench/io/files.hpp"
#include "bench/lab/lab_test.hpp"
#include "bench/particle/stalk_template.hpp"
#include "tests/support/run_command.hpp"

using namespace calbench;
using Catch::Matchers::Contains;
using nlohmann::json;

namespace {

// What may differ between two runs of the same simulation: timings, the output folder, the
// overrides as typed, and the models' names among the inputs (moisture's neutral names "jkr").
void strip(json& j, bool in_inputs) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end();) {
      const std::string key = it.key();
      if (key.find("wall_seconds") != std::string::npos || (in_inputs && it->is_string()))
        it = j.erase(it);
      else {
        strip(*it, in_inputs || key == "inputs");
        ++it;
      }
    }
  } else if (j.is_array()) {
    for (auto& e : j) strip(e, in_inputs);
  }
}

json comparable(json result) {
  for (const char* k : {"out", "sets", "config_sources", "artefacts", "wall_seconds"}) result.erase(k);
  strip(result, false);
  return result;
}

json run_quick(const std::string& test, const std::vector<std::string>& sets, const std::string& label) {
  static test::TemporaryFolder folder;
  lab::LabRunOptions o;
  o.quick = true;
  o.seed = 5;
  o.sets = sets;
  o.out = folder.path / (test + "-" + label);
  o.show_progress = false;
  return lab::run_lab_test(test, o);
}

const json& baseline(const std::string& test) {
  static std::map<std::string, json> cache;
  auto it = cache.find(test);
  if (it == cache.end()) it = cache.emplace(test, run_quick(test, {}, "baseline")).first;
  return it->second;
}

// The cheapest test of an effect that is not the repose test (a minute per quick pile).
std::string cheapest(const gap::Effect& e) {
  for (const auto& t : e.tests)
    if (t != "repose") return t;
  return "";
}

// A value that should move the result of the effect's cheapest test.
const std::map<std::string, std::string> strong{
    {"moisture_cohesion", "0.01"},   {"rolling_model", "epsd"},      {"shape_level", "1"},
    {"size_distribution", "0.95"},   {"tilt_rate", "4"},             {"drop_height", "2"},
    {"camera_axis_offset", "15"},    {"image_threshold", "64"},      {"aspect_ratio", "2"},
    {"clump_mass", "share"},         {"time_step", "0.25"},
};

void check_neutral(const gap::Effect& e) {
  const std::string test = cheapest(e);
  REQUIRE(!test.empty());
  const auto sets = gap::effect_overrides(test, true, {{&e, e.parameter.neutral}});
  REQUIRE(!sets.empty());
  const json neutral = run_quick(test, sets, e.name + "-neutral");
  INFO(e.name << " on " << test << " with " << sets.front());
  CHECK(comparable(neutral) == comparable(baseline(test)));
  const json moved = run_quick(test, gap::effect_overrides(test, true, {{&e, gap::parse_effect_value(e, strong.at(e.name))}}),
                               e.name + "-strong");
  CHECK(moved["samples"] != baseline(test)["samples"]);
}

}  // namespace

TEST_CASE("Every effect names a stage, a parameter with a neutral value in its range, and its tests", "[unit]") {
  const auto all = gap::effects();
  REQUIRE(all.size() >= 8);
  std::set<std::string> stages;
  std::vector<std::string> registered;
  for (const auto& t : lab::lab_tests()) registered.push_back(t.name);
  for (const auto& e : all) {
    INFO(e.name);
    stages.insert(e.stage);
    CHECK(!e.summary.empty());
    CHECK(!e.parameter.doc.empty());
    for (const auto& t : e.tests) CHECK(std::find(registered.begin(), registered.end(), t) != registered.end());
    // The neutral value parses back as a valid value of its own parameter.
    CHECK(gap::parse_effect_value(e, e.parameter.is_choice() ? std::get<std::string>(e.parameter.neutral)
                                                             : gap::to_config_text(e.parameter.neutral)) ==
          e.parameter.neutral);
  }
  CHECK(stages == std::set<std::string>{"contact", "particle", "procedure", "observation"});
  const json j = gap::effects_json();
  REQUIRE(j.size() == all.size());
  for (const auto& row : j)
    for (const char* k : {"name", "stage", "parameter", "neutral", "range", "tests"}) CHECK(row.contains(k));
}

TEST_CASE("At its neutral value an effect sets each key to the value the baseline config already has", "[unit]") {
  // Moisture switches on a cohesion model the baseline does not name (with zero pull-off), so only a
  // run can show it changes nothing: the [physics] case below does.
  for (const auto& e : gap::effects()) {
    if (e.name == "moisture_cohesion") continue;
    for (const auto& test : e.tests)
      for (bool quick : {false, true}) {
        INFO(e.name << " on " << test << (quick ? " --quick" : ""));
        const auto document = gap::baseline_config(test, quick);
        for (const auto& s : gap::effect_overrides(test, quick, {{&e, e.parameter.neutral}})) {
          INFO(s);
          const auto eq = s.find('=');
          const std::string key = s.substr(0, eq), value = s.substr(eq + 1);
          auto table = document.root();
          std::string leaf = key;
          for (auto dot = leaf.find('.'); dot != std::string::npos; dot = leaf.find('.')) {
            table = table.table(leaf.substr(0, dot));
            leaf = leaf.substr(dot + 1);
          }
          if ((key == "particle.size_min_factor" || key == "particles.size_min_factor") && !table.contains(leaf)) {
            // Left to the stalk template's size law by every baseline config.
            const auto stalk = particle::load_stalk_template(document.root()
                                                                 .table(key.substr(0, key.find('.')))
                                                                 .string("template", particle::default_stalk_template));
            CHECK(stalk.size_law.min_factor == std::stod(value));
            continue;
          }
          // Keys the repose config leaves to the code's default (data/lab/repose.toml names them in comments).
          static const std::map<std::string, std::string> code_defaults{
              {"views.tilt_deg", "0"}, {"measurement.threshold", "\"otsu\""},
              {"particles.aspect_ratio_factor", "1"}, {"particle.aspect_ratio_factor", "1"}};
          if (!table.contains(leaf) && code_defaults.count(key)) {
            CHECK(code_defaults.at(key) == value);
            continue;
          }
          REQUIRE(table.contains(leaf));
          if (value.front() == '"')
            CHECK(table.string(leaf) == value.substr(1, value.size() - 2));
          else
            CHECK(table.number(leaf) == std::stod(value));
        }
      }
  }
}

TEST_CASE("Effect values are checked against their parameter, errors naming effect and value", "[unit]") {
  CHECK_THROWS_WITH(gap::parse_effect_assignment("moisture_cohesio=0.1"), Contains("did you mean 'moisture_cohesion'"));
  CHECK_THROWS_WITH(gap::parse_effect_assignment("moisture_cohesion=5"),
                    Contains("moisture_cohesion") && Contains("[0, 0.015]") && Contains("got 5"));
  CHECK_THROWS_WITH(gap::parse_effect_assignment("moisture_cohesion=wet"), Contains("expected a number"));
  CHECK_THROWS_WITH(gap::parse_effect_assignment("rolling_model=edem"), Contains("one of edem_standard, edem_element, epsd"));
  CHECK_THROWS_WITH(gap::parse_effect_assignment("rolling_model"), Contains("NAME=VALUE"));
  const auto [effect, value] = gap::parse_effect_assignment("lift_speed=2");
  CHECK(effect->name == "lift_speed");
  CHECK(gap::effect_overrides("repose", false, {{effect, value}}) ==
        std::vector<std::string>{"apparatus.lift_speed=0.1"});
  CHECK(gap::effect_overrides("incline", false, {{effect, value}}).empty());  // not a test it touches
  const auto& shape = gap::find_effect("shape_level");
  CHECK(gap::effect_overrides("density", true, {{&shape, 1.0}}) ==
        std::vector<std::string>{"particle.level=\"paper\"", "bulk.level=\"medium\""});
  CHECK_THROWS_WITH(gap::effect_overrides("incline", true, {{&shape, -1.0}}), Contains("coarse"));
  CHECK_THROWS_WITH(gap::effect_overrides("incline", true, {{&shape, 0.5}}), Contains("whole number"));
}

// One case per effect (a few seconds each at --quick); the first checks that none is left out.
const std::vector<std::string> run_checked{"moisture_cohesion", "rolling_model", "shape_level", "size_distribution",
                                           "tilt_rate",         "drop_height",   "camera_axis_offset",
                                           "image_threshold",   "aspect_ratio",  "clump_mass",
                                           "time_step"};

TEST_CASE("Every effect on a test other than repose has a neutral-run case below", "[unit]") {
  std::vector<std::string> expected;
  for (const auto& e : gap::effects())
    if (!cheapest(e).empty()) expected.push_back(e.name);
  auto sorted = run_checked;
  std::sort(sorted.begin(), sorted.end());
  CHECK(sorted == expected);
}

TEST_CASE("Moisture cohesion at zero surface energy reproduces the rolling test exactly", "[unit]") {
  check_neutral(gap::find_effect("moisture_cohesion"));
}
TEST_CASE("The CDT rolling model set explicitly reproduces the restitution test exactly", "[unit]") {
  check_neutral(gap::find_effect("rolling_model"));
}
TEST_CASE("Shape level shift 0 reproduces the restitution test exactly", "[unit]") {
  check_neutral(gap::find_effect("shape_level"));
}
TEST_CASE("Size factor from 0.5 set explicitly reproduces the rolling test exactly", "[unit]") {
  check_neutral(gap::find_effect("size_distribution"));
}
TEST_CASE("Tilt rate factor 1 reproduces the incline test exactly", "[unit]") {
  check_neutral(gap::find_effect("tilt_rate"));
}
TEST_CASE("Drop height factor 1 reproduces the restitution test exactly", "[unit]") {
  check_neutral(gap::find_effect("drop_height"));
}
TEST_CASE("Camera axis offset 0 reproduces the restitution test exactly", "[unit]") {
  check_neutral(gap::find_effect("camera_axis_offset"));
}
TEST_CASE("Otsu's threshold set explicitly reproduces the restitution test exactly", "[unit]") {
  check_neutral(gap::find_effect("image_threshold"));
}
TEST_CASE("Aspect ratio factor 1 reproduces the restitution test exactly", "[unit]") {
  check_neutral(gap::find_effect("aspect_ratio"));
}
TEST_CASE("Contacts damped with the whole stalk's mass set explicitly reproduce the restitution test exactly", "[unit]") {
  check_neutral(gap::find_effect("clump_mass"));
}
TEST_CASE("Time step factor 1 reproduces the restitution test exactly", "[unit]") {
  check_neutral(gap::find_effect("time_step"));
}

namespace {

// A repose pile cheap enough for the default suite (a few seconds): the --quick pile with fewer
// stalks on a smaller paved chassis; every stage still runs (fill, settle, lift, rest, views, fits).
const std::vector<std::string> cheap_repose{"particles.count=120", "apparatus.chassis_diameter=0.22",
                                            "apparatus.chassis_attempts=4000", "views.field_width=0.2",
                                            "views.width_px=800", "views.height_px=300"};

json run_cheap_repose(std::vector<std::string> sets, const std::string& label) {
  sets.insert(sets.begin(), cheap_repose.begin(), cheap_repose.end());
  return run_quick("repose", sets, label);
}

// Away from neutral, on the cheap pile: each must move the angle, else its neutral run proves nothing.
const std::map<std::string, std::string> strong_on_repose{
    {"moisture_cohesion", "0.0075"}, {"size_distribution", "0.95"}, {"image_threshold", "64"},
    {"camera_tilt", "3"},         {"fill_height", "2.4"},        {"lift_speed", "4"},
    {"substrate", "none"},        {"fit_band", "0.1"},           {"rolling_model", "epsd"},
    {"shape_level", "1"},         {"aspect_ratio", "2"},         {"clump_mass", "share"},
    {"time_step", "0.5"},         {"fill_rate", "4"},            {"size_delivery", "fill_gaps"}};

}  // namespace

TEST_CASE("Every effect on the repose test is neutral together on a cheap pile, and each one alone moves it",
          "[unit]") {
  const json base = run_cheap_repose({}, "cheap-baseline");
  std::vector<std::pair<const gap::Effect*, gap::EffectValue>> neutral;
  std::vector<std::string> names;
  for (const auto& e : gap::effects())
    if (std::find(e.tests.begin(), e.tests.end(), "repose") != e.tests.end()) {
      neutral.emplace_back(&gap::find_effect(e.name), e.parameter.neutral);
      names.push_back(e.name);
    }
  // All neutral values at once: a single run, since an exact match cannot come from effects
  // cancelling each other (the [slow] case below runs each alone on the full quick pile).
  const auto sets = gap::effect_overrides("repose", true, neutral);
  CHECK(sets.size() >= names.size());
  CHECK(comparable(run_cheap_repose(sets, "cheap-neutral")) == comparable(base));
  // Each new or newly repose-touching effect away from neutral (the others are checked on their
  // cheapest test above or by the sweep of bench/lab/repose_sweep.csv).
  for (const char* name :
       {"moisture_cohesion", "size_distribution", "image_threshold", "camera_tilt", "fill_height", "aspect_ratio",
        "clump_mass", "time_step", "fill_rate", "size_delivery"}) {
    INFO(name);
    const auto& e = gap::find_effect(name);
    REQUIRE(std::find(names.begin(), names.end(), name) != names.end());
    const json moved = run_cheap_repose(
        gap::effect_overrides("repose", true, {{&e, gap::parse_effect_value(e, strong_on_repose.at(name))}}),
        std::string("cheap-") + name);
    CHECK(moved["samples"] != base["samples"]);
  }
  for (const auto& n : names) CHECK(strong_on_repose.count(n) == 1);
}

TEST_CASE("Every effect on the repose test alone at its neutral value reproduces a quick repose pile exactly",
          "[slow]") {
  const json& base = baseline("repose");
  for (const auto& e : gap::effects()) {
    if (std::find(e.tests.begin(), e.tests.end(), "repose") == e.tests.end()) continue;
    INFO(e.name);
    const auto sets = gap::effect_overrides("repose", true, {{&e, e.parameter.neutral}});
    CHECK(comparable(run_quick("repose", sets, e.name + "-neutral")) == comparable(base));
  }
}

TEST_CASE("Re-measuring a repose run's piles gives what simulating them again gives, and refuses another "
          "simulation's piles",
          "[unit]") {
  static test::TemporaryFolder folder;
  auto cheap = [](std::vector<std::string> sets) {
    sets.insert(sets.begin(), cheap_repose.begin(), cheap_repose.end());
    return sets;
  };
  lab::LabRunOptions o;
  o.quick = true;
  o.seed = 5;
  o.show_progress = false;
  o.sets = cheap({});
  o.out = folder.path / "simulated";
  const json simulated = lab::run_lab_test("repose", o);
  auto without_source = [](json r) {
    for (auto& rep : r["details"]["repeats"]) rep.erase("piles_from");
    return comparable(r);
  };
  lab::LabRunOptions again = o;
  again.out = folder.path / "re-measured";
  again.sets.push_back(gap::assign("measurement.piles_from", o.out.string()));
  const json remeasured = lab::run_lab_test("repose", again);
  CHECK(remeasured["inputs"]["piles_from"] == o.out.string());
  CHECK(remeasured["details"]["repeats"][0]["piles_from"] == o.out.string());
  CHECK(without_source(remeasured) == without_source(simulated));

  // An observation effect away from neutral: the re-measured pile reads what a new simulation at
  // the same seed with the effect on reads.
  const auto& threshold = gap::find_effect("image_threshold");
  const auto at64 = gap::effect_overrides("repose", true, {{&threshold, gap::parse_effect_value(threshold, "64")}});
  lab::LabRunOptions effect_simulated = o, effect_remeasured = again;
  effect_simulated.out = folder.path / "64-simulated";
  effect_remeasured.out = folder.path / "64-re-measured";
  for (const auto& s : at64) {
    effect_simulated.sets.push_back(s);
    effect_remeasured.sets.push_back(s);
  }
  const json a = lab::run_lab_test("repose", effect_simulated), b = lab::run_lab_test("repose", effect_remeasured);
  CHECK(a["samples"] != simulated["samples"]);
  CHECK(without_source(b) == without_source(a));

  // Piles of another simulation (another stalk count, another seed) are refused by name.
  lab::LabRunOptions other = again;
  other.out = folder.path / "other";
  other.sets.push_back("particles.count=119");
  CHECK_THROWS_WITH(lab::run_lab_test("repose", other),
                    Contains("measurement.piles_from") && Contains("particles.count=119") && Contains("simulated another pile"));
  other = again;
  other.out = folder.path / "other-seed";
  other.seed = 6;
  CHECK_THROWS_WITH(lab::run_lab_test("repose", other), Contains("seed") && Contains("simulated another pile"));
  other = again;
  other.sets.back() = gap::assign("measurement.piles_from", (folder.path / "missing").string());
  CHECK_THROWS_WITH(lab::run_lab_test("repose", other), Contains("measurement.piles_from") && Contains("does not exist"));
}

TEST_CASE("An observation effect's repose probes re-measure the neutral probe's piles, and other effects simulate",
          "[unit]") {
  static test::TemporaryFolder folder;
  gap::SignatureRunOptions o;
  o.runs = folder.path;
  o.seed = 5;
  o.quick = true;
  o.sets["repose"] = cheap_repose;
  const auto signature = gap::measure_signature(gap::find_effect("fit_band"), {"repose"}, o);
  REQUIRE(signature.probes.size() == 5);
  const auto neutral = std::filesystem::absolute(folder.path / "signature" / "fit_band" / "0" / "repose");
  const auto read = [](const std::filesystem::path& f) { return json::parse(io::read_file(f)); };
  CHECK(read(neutral / "result.json")["inputs"]["piles_from"] == "");
  // A probe the images cannot measure (at -0.1 the cheap pile's toe band reaches the frame's edge) is
  // rejected, its failed.json naming the re-measurement among its inputs; at least two are measured.
  const std::string source = gap::assign("measurement.piles_from", neutral.string());
  int measured = 0;
  for (std::size_t k = 1; k < signature.probes.size(); ++k) {
    const auto dir = folder.path / "signature" / "fit_band" / gap::value_folder(signature.probes[k].value) / "repose";
    INFO(dir);
    if (signature.probes[k].rejected.empty()) {
      CHECK(read(dir / "result.json")["inputs"]["piles_from"] == neutral.string());
      CHECK(signature.probes[k].observables.at("repose.angle").value !=
            signature.probes[0].observables.at("repose.angle").value);
      ++measured;
    } else {
      const auto sets = read(dir / "failed.json")["inputs"]["sets"].get<std::vector<std::string>>();
      CHECK(std::find(sets.begin(), sets.end(), source) != sets.end());
    }
  }
  CHECK(measured >= 2);
  CHECK(gap::remeasures(gap::find_effect("camera_tilt"), "repose"));
  CHECK(gap::remeasures(gap::find_effect("image_threshold"), "repose"));
  CHECK_FALSE(gap::remeasures(gap::find_effect("image_threshold"), "restitution"));
  CHECK_FALSE(gap::remeasures(gap::find_effect("fill_height"), "repose"));
}
