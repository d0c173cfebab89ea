// The scoring and the case plan of the blind validation of the gap diagnosis
// (bench/gap/validation.hpp), on hand-made diagnoses: no simulation runs here.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "bench/gap/measurements.hpp"
#include "bench/gap/validation.hpp"
#include "tests/support/run_command.hpp"

using namespace calbench;
using namespace calbench::gap;
using Catch::Matchers::Contains;

namespace {

ValidationCase effect_case(const std::string& effect, double value) {
  ValidationCase c;
  c.effect = effect;
  c.value = value;
  c.strength = "full";
  c.id = effect + "=" + std::to_string(value);
  c.seed = case_seed(1, c.id);
  return c;
}

ValidationCase control_case(int k) {
  ValidationCase c;
  c.id = "control-" + std::to_string(k);
  c.value = 0.0;
  c.strength = "control";
  c.seed = case_seed(1, c.id);
  return c;
}

RankedAnswer ranked(const std::string& effect, double score, double chi2_after) {
  return {effect, 1.0, score, score > 10.0, true, chi2_after, std::nullopt};
}

CaseOutcome outcome(ValidationCase c, std::vector<RankedAnswer> ranking, double chi2_before) {
  CaseOutcome o;
  o.validation_case = std::move(c);
  o.ranking = std::move(ranking);
  o.chi2_before = chi2_before;
  o.n_observables = 8;
  return o;
}

// Five hand-made diagnoses: a hit, a miss with the hidden effect second, a miss with nothing
// significant, a quiet control and a control with a false alarm.
std::vector<CaseOutcome> hand_made() {
  return {outcome(effect_case("tilt_rate", 4), {ranked("tilt_rate", 90, 8), ranked("rolling_model", 20, 70)}, 100),
          outcome(effect_case("moisture_cohesion", 0.5),
                  {ranked("size_distribution", 40, 15), ranked("moisture_cohesion", 30, 25), ranked("tilt_rate", 12, 40)},
                  60),
          outcome(effect_case("rolling_model", 0), {ranked("rolling_model", 6, 4), ranked("tilt_rate", -2, 12)}, 12),
          outcome(control_case(1), {ranked("tilt_rate", 1, 7), ranked("rolling_model", -1, 9)}, 10),
          outcome(control_case(2), {ranked("rolling_model", 14, 6)}, 22)};
}

const std::vector<std::string> candidates{"moisture_cohesion", "rolling_model", "size_distribution", "tilt_rate"};

}  // namespace

TEST_CASE("The answer is the top-ranked effect only when it is significant, and then it removes its share of chi2",
          "[unit]") {
  const auto cases = hand_made();
  CHECK(cases[0].answer() == "tilt_rate");
  CHECK(cases[0].chi2_after() == 8);
  CHECK(cases[0].gap_removed() == Approx(0.92));
  CHECK(cases[0].hidden_rank() == 1);
  CHECK(cases[1].answer() == "size_distribution");
  CHECK(cases[1].significant() == std::vector<std::string>{"size_distribution", "moisture_cohesion", "tilt_rate"});
  CHECK(cases[1].hidden_rank() == 2);
  // Score 6 explains some of the gap, but not significantly (delta AIC <= 10): the answer is none
  // and none removes nothing, whatever the effect's own chi2_after.
  CHECK(cases[2].answer() == "none");
  CHECK(cases[2].chi2_after() == 12);
  CHECK(cases[2].gap_removed() == 0);
  CHECK(cases[2].hidden_rank() == 1);
  CHECK(cases[3].answer() == "none");
  CHECK(cases[4].answer() == "rolling_model");
  CHECK(outcome(control_case(3), {}, 0).gap_removed() == 0);  // no gap: nothing to remove, no division by zero
  // A confirmed answer removes its share of its paired reference (the neutral twin at the confirming
  // seed, 40), not of the baseline's chi2 (100), another sample; and the reference reads back.
  auto paired = ranked("tilt_rate", 25.0, 10.0);
  paired.chi2_reference = 40.0;
  const auto o = outcome(cases[0].validation_case, {paired}, 100.0);
  CHECK(o.chi2_before_answer() == 40.0);
  CHECK(o.gap_removed() == Approx(0.75));
  const auto back = outcome_from_json(nlohmann::json::parse(outcome_json(o).dump()), "outcome.json");
  CHECK(back.ranking.front().chi2_reference == 40.0);
  CHECK(back.gap_removed() == Approx(0.75));
}

TEST_CASE("Top-1, top-2, false alarms and the gap removed are counted over the right cases", "[unit]") {
  const auto s = score_validation(hand_made(), candidates);
  CHECK(s.effect_cases == 3);
  CHECK(s.controls == 2);
  CHECK(s.top1_hits == 1);
  CHECK(s.top1 == Approx(1.0 / 3.0));
  CHECK(s.top2_hits == 2);  // moisture_cohesion second among the significant ones counts for top-2
  CHECK(s.top2 == Approx(2.0 / 3.0));
  CHECK(s.false_alarms == 1);
  CHECK(s.gap_removed_n == 3);
  CHECK(s.gap_removed_mean == Approx((0.92 + 0.75 + 0.0) / 3.0));
  CHECK(s.gap_removed_median == Approx(0.75));
  // None of the hand-made cases has an implausible test: all three are undetectable, the hit among
  // them named, the wrong answer (size_distribution) a misattribution, "none" neither.
  CHECK(s.detectable_cases == 0);
  CHECK(s.undetectable_named == 1);
  CHECK(s.undetectable_misattributed == 1);
  auto cases = hand_made();
  cases[0].implausible_tests = {"incline"};  // tilt_rate's case shows: detectable, and a hit there
  cases[1].implausible_tests = {"rolling"};
  const auto d = score_validation(cases, candidates);
  CHECK(d.detectable_cases == 2);
  CHECK(d.detectable_top1_hits == 1);
  CHECK(d.detectable_top1 == Approx(0.5));
  CHECK(d.detectable_top2_hits == 2);
  CHECK(d.undetectable_named == 0);
  CHECK(d.undetectable_misattributed == 0);
}

TEST_CASE("Top-2 counts the hidden effect only among significant effects, not any second place", "[unit]") {
  // tilt_rate is ranked second but below the significance bar: no top-2 hit.
  const auto s = score_validation({outcome(effect_case("tilt_rate", 4),
                                           {ranked("moisture_cohesion", 50, 10), ranked("tilt_rate", 9, 40)}, 60)},
                                  candidates);
  CHECK(s.top1_hits == 0);
  CHECK(s.top2_hits == 0);
}

TEST_CASE("The confusion matrix has a row per hidden effect and the controls, a column per candidate and none",
          "[unit]") {
  const auto s = score_validation(hand_made(), candidates);
  CHECK(s.rows == std::vector<std::string>{"tilt_rate", "moisture_cohesion", "rolling_model", "control"});
  CHECK(s.columns ==
        std::vector<std::string>{"moisture_cohesion", "rolling_model", "size_distribution", "tilt_rate", "none"});
  CHECK(s.confusion.at("tilt_rate").at("tilt_rate") == 1);
  CHECK(s.confusion.at("moisture_cohesion").at("size_distribution") == 1);
  CHECK(s.confusion.at("moisture_cohesion").at("moisture_cohesion") == 0);
  CHECK(s.confusion.at("rolling_model").at("none") == 1);
  CHECK(s.confusion.at("control").at("none") == 1);
  CHECK(s.confusion.at("control").at("rolling_model") == 1);
  int total = 0;
  for (const auto& [row, cells] : s.confusion) {
    CHECK(cells.size() == s.columns.size());
    for (const auto& [column, n] : cells) total += n;
  }
  CHECK(total == 5);  // every case in exactly one cell

  CHECK(confusion_csv(s) ==
        "hidden,moisture_cohesion,rolling_model,size_distribution,tilt_rate,none\n"
        "tilt_rate,0,0,0,1,0\n"
        "moisture_cohesion,0,0,1,0,0\n"
        "rolling_model,0,0,0,0,1\n"
        "control,0,1,0,0,1\n");
  CHECK(confusion_plot_data(s) == "0 0 0 1 0\n0 0 1 0 0\n0 0 0 0 1\n0 1 0 0 1\n");
  const auto script = confusion_plot_script(s, "confusion.dat");
  CHECK_THAT(script, Contains("'size_distribution' 2") && Contains("'control' 3") && Contains("matrix with image"));

  // An answer outside the candidates still gets a column (before none), not a lost case.
  const auto odd = score_validation({outcome(effect_case("tilt_rate", 4), {ranked("substrate", 30, 3)}, 40)}, candidates);
  CHECK(odd.columns[odd.columns.size() - 2] == "substrate");
  CHECK(odd.confusion.at("tilt_rate").at("substrate") == 1);
}

TEST_CASE("A case outcome reads back from its JSON as it was, and a foreign file is refused by name", "[unit]") {
  for (const auto& o : hand_made()) {
    const auto j = outcome_json(o);
    const auto back = outcome_from_json(nlohmann::json::parse(j.dump()), "outcome.json");
    CHECK(outcome_json(back) == j);
    CHECK(back.validation_case.control() == o.validation_case.control());
    CHECK(back.answer() == o.answer());
  }
  CHECK_THROWS_WITH(outcome_from_json(nlohmann::json{{"id", "x"}}, "DIR/cases/x/outcome.json"),
                    Contains("DIR/cases/x/outcome.json") && Contains("not a validation case outcome"));

  const auto j = validation_json(hand_made(), score_validation(hand_made(), candidates), {{"control-9", "why"}});
  CHECK(j["cases"].size() == 5);
  CHECK(j["top1"] == Approx(1.0 / 3.0));
  CHECK(j["false_alarms"] == 1);
  CHECK(j["confusion"]["counts"]["control"]["none"] == 1);
  CHECK(j["gap_removed"]["median"] == Approx(0.75));
  CHECK(j["failed"][0]["id"] == "control-9");
  const auto csv = cases_csv(hand_made());
  CHECK(std::count(csv.begin(), csv.end(), '\n') == 6);
  CHECK_THAT(csv, Contains("tilt_rate=4.000000,tilt_rate,4,full,"));
}

TEST_CASE("The plan moves numbers half and fully towards the farther end (in log for factors) and takes every choice",
          "[unit]") {
  ValidationPlan plan;
  plan.quick = true;
  plan.controls = 2;
  const auto suite = plan_validation(plan);
  auto values = [&](const std::string& effect) {
    std::vector<std::string> v;
    for (const auto& c : suite.cases)
      if (c.effect == effect) v.push_back(c.strength + ":" + nlohmann::json(to_json(c.value)).dump());
    return v;
  };
  CHECK(values("tilt_rate") == std::vector<std::string>{"half:2.0", "full:4.0"});  // [0.25, 4]: a tie in log, upper
  CHECK(values("camera_axis_offset") == std::vector<std::string>{"half:-25.0", "full:-50.0"});  // [-50, 20]: the farther end
  CHECK(values("size_distribution") == std::vector<std::string>{"half:0.75", "full:1.0"});  // 0.5 in [0.3, 1]
  CHECK(values("moisture_cohesion") == std::vector<std::string>{"half:0.0075", "full:0.015"});
  const auto drop = values("drop_height");
  REQUIRE(drop.size() == 2);
  CHECK(drop[0].rfind("half:1.414213562373", 0) == 0);  // sqrt 2, between the signature probes 2^(1/3) and 2
  CHECK(values("rolling_model") == std::vector<std::string>{"choice:\"edem_element\"", "choice:\"epsd\""});
  CHECK(values("image_threshold").size() == 6);
  // At --quick the density test's stalks are 'medium': one step finer is 'paper', two is none.
  CHECK(values("shape_level") == std::vector<std::string>{"half:1.0"});
  CHECK(std::any_of(suite.notes.begin(), suite.notes.end(),
                    [](const std::string& n) { return n.find("shape_level=2 (full) dropped: density") == 0; }));
  CHECK(suite.tests == std::vector<std::string>{"density", "incline", "repose", "restitution", "rolling"});
  CHECK(suite.candidates.size() == effects().size());
  REQUIRE(suite.cases.size() >= 2);
  CHECK(suite.cases[suite.cases.size() - 2].id == "control-1");
  CHECK(suite.cases.back().id == "control-2");
}

TEST_CASE("Case seeds depend on the case and the base seed only, and never repeat the baseline's", "[unit]") {
  ValidationPlan all;
  all.quick = true;
  all.controls = 3;
  ValidationPlan one = all;
  one.effects = {"tilt_rate"};
  const auto a = plan_validation(all), b = plan_validation(one);
  auto seed_of = [](const PlannedSuite& s, const std::string& id) {
    for (const auto& c : s.cases)
      if (c.id == id) return c.seed;
    FAIL("no case " << id);
    return std::uint64_t{0};
  };
  CHECK(seed_of(a, "tilt_rate=4") == seed_of(b, "tilt_rate=4"));  // the same case in a smaller suite: resumable
  CHECK(seed_of(a, "control-1") != seed_of(a, "control-2"));
  CHECK(case_seed(1, "control-1") != case_seed(2, "control-1"));
  for (const auto& c : a.cases) {
    CHECK(c.seed != all.seed);
    CHECK(c.seed != all.seed + 1000);  // the diagnosis' default confirming seed
  }
}

TEST_CASE("The plan keeps to the measured tests, and names a hidden effect that touches none of them", "[unit]") {
  ValidationPlan plan;
  plan.quick = true;
  plan.tests = {"incline"};
  const auto suite = plan_validation(plan);
  for (const auto& c : suite.cases)
    if (!c.control()) CHECK_THAT(std::string("moisture_cohesion rolling_model shape_level size_distribution tilt_rate"),
                                 Contains(c.effect));
  CHECK(suite.tests == std::vector<std::string>{"incline"});

  plan.effects = {"lift_speed"};
  CHECK_THROWS_WITH(plan_validation(plan), Contains("'lift_speed' touches none of the measured tests (incline)"));
  plan.effects = {"tilt_rat"};
  CHECK_THROWS_WITH(plan_validation(plan), Contains("did you mean 'tilt_rate'"));
  plan.effects = {};
  plan.strengths = {"double"};
  CHECK_THROWS_WITH(plan_validation(plan), Contains("--strengths") && Contains("'double'"));
  plan.strengths = {"full"};
  plan.tests = {"inclined"};
  CHECK_THROWS_AS(plan_validation(plan), std::invalid_argument);
}

TEST_CASE("Shared runs made apart are the ones a diagnosis makes: afterwards it simulates nothing", "[unit]") {
  calbench::test::TemporaryFolder folder;
  gap::DiagnoseOptions o;
  o.runs = folder.path / "runs";
  o.quick = true;
  o.effects = {"tilt_rate"};
  o.confirm = 0;
  o.seed = 3;
  const auto measured =
      gap::parse_measurements("[incline.static_friction]\nmean = 0.70\nsd = 0.02\nn = 10\n", "m.toml", folder.path);
  for (const char* part : {"baseline:incline", "neutral:incline", "signature:tilt_rate"})
    gap::prepare_shared_run(part, {"incline"}, o);
  std::map<std::string, std::filesystem::file_time_type> made;
  for (const auto& e : std::filesystem::recursive_directory_iterator(o.runs))
    if (e.path().filename() == "result.json") made[e.path().string()] = std::filesystem::last_write_time(e.path());
  CHECK(made.size() == 6);  // baseline, twin, 4 probes of the factor (x1/4 .. x4)
  const auto d = gap::diagnose(measured, o);
  REQUIRE(d.ranking.size() == 1);
  std::size_t after = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(o.runs))
    if (e.path().filename() == "result.json") {
      ++after;
      INFO(e.path());
      REQUIRE(made.count(e.path().string()) == 1);
      CHECK(std::filesystem::last_write_time(e.path()) == made.at(e.path().string()));
    }
  CHECK(after == made.size());
  CHECK_THROWS_WITH(gap::prepare_shared_run("signatures:tilt_rate", {"incline"}, o),
                    Contains("baseline:TEST, neutral:TEST or signature:EFFECT") && Contains("signatures:tilt_rate"));
  CHECK_THROWS_WITH(gap::prepare_shared_run("signature:tilt_rte", {"incline"}, o), Contains("tilt_rte"));
}
