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
    {"camera_axis_offset", "15"},    {"image_threshold", "64"},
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
          if (key == "particle.size_min_factor" && !table.contains(leaf)) {
            // Left to the stalk template's size law by every baseline config.
            const auto stalk = particle::load_stalk_template(
                document.root().table("particle").string("template", particle::default_stalk_template));
            CHECK(stalk.size_law.min_factor == std::stod(value));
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
                    Contains("moisture_cohesion") && Contains("[0, 0.5]") && Contains("got 5"));
  CHECK_THROWS_WITH(gap::parse_effect_assignment("moisture_cohesion=wet"), Contains("expected a number"));
  CHECK_THROWS_WITH(gap::parse_effect_assignment("rolling_model=edem"), Contains("one of cdt, epsd"));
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
                                           "image_threshold"};

TEST_CASE("Every effect on a test other than repose has a neutral-run case below", "[unit]") {
  std::vector<std::string> expected;
  for (const auto& e : gap::effects())
    if (!cheapest(e).empty()) expected.push_back(e.name);
  auto sorted = run_checked;
  std::sort(sorted.begin(), sorted.end());
  CHECK(sorted == expected);
}

TEST_CASE("Moisture cohesion at zero surface energy reproduces the rolling test exactly", "[physics]") {
  check_neutral(gap::find_effect("moisture_cohesion"));
}
TEST_CASE("The CDT rolling model set explicitly reproduces the restitution test exactly", "[physics]") {
  check_neutral(gap::find_effect("rolling_model"));
}
TEST_CASE("Shape level shift 0 reproduces the restitution test exactly", "[physics]") {
  check_neutral(gap::find_effect("shape_level"));
}
TEST_CASE("Size factor from 0.5 set explicitly reproduces the rolling test exactly", "[physics]") {
  check_neutral(gap::find_effect("size_distribution"));
}
TEST_CASE("Tilt rate factor 1 reproduces the incline test exactly", "[physics]") {
  check_neutral(gap::find_effect("tilt_rate"));
}
TEST_CASE("Drop height factor 1 reproduces the restitution test exactly", "[physics]") {
  check_neutral(gap::find_effect("drop_height"));
}
TEST_CASE("Camera axis offset 0 reproduces the restitution test exactly", "[physics]") {
  check_neutral(gap::find_effect("camera_axis_offset"));
}
TEST_CASE("Otsu's threshold set explicitly reproduces the restitution test exactly", "[physics]") {
  check_neutral(gap::find_effect("image_threshold"));
}

TEST_CASE("Repose-only effects at their neutral values reproduce a quick repose pile exactly", "[slow]") {
  const json& base = baseline("repose");
  for (const auto& e : gap::effects()) {
    if (!cheapest(e).empty()) continue;
    INFO(e.name);
    const auto sets = gap::effect_overrides("repose", true, {{&e, e.parameter.neutral}});
    CHECK(comparable(run_quick("repose", sets, e.name + "-neutral")) == comparable(base));
  }
}
