// The arithmetic of the gap diagnosis's "which" and "how far" (bench/gap/diagnose.hpp,
// bench/gap/signature.hpp) on hand-made signatures: interpolation, re-calibration, the AIC score,
// the delta-method standard error, ranking and the verdict. No simulation runs here.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "bench/gap/diagnose.hpp"
#include "bench/lab/lab_test.hpp"

using namespace calbench;
using namespace calbench::gap;
using Catch::Matchers::Contains;

namespace {

EffectParameter number_parameter(const std::string& name, double neutral, double low, double high,
                                 const std::string& unit = "1") {
  EffectParameter p;
  p.name = name;
  p.unit = unit;
  p.neutral = neutral;
  p.low = low;
  p.high = high;
  return p;
}

SimulatedValue sv(double value, double se) {
  SimulatedValue v;
  v.value = value;
  v.standard_error = se;
  v.n = 3;
  return v;
}

// A numeric signature of one test whose observables move linearly with the parameter:
// observable k at value t is base[k] + slope[k] (t - neutral), probed at `values` (neutral first).
Signature linear_signature(const std::string& effect, const std::string& test, EffectParameter p,
                           const std::vector<std::string>& observables, const std::vector<double>& base,
                           const std::vector<double>& slope, const std::vector<double>& values, double se) {
  Signature s;
  s.effect = effect;
  s.stage = "procedure";
  s.parameter = p;
  s.tests = {test};
  const double t0 = std::get<double>(p.neutral);
  for (const double t : values) {
    SignatureProbe probe;
    probe.value = t;
    for (std::size_t k = 0; k < observables.size(); ++k)
      probe.observables[observable_key(test, observables[k])] = sv(base[k] + slope[k] * (t - t0), se);
    s.probes.push_back(probe);
  }
  return s;
}

Comparand comparand(const std::string& test, const std::string& observable, double measured, double measured_se,
                    double simulated, double simulated_se) {
  return {test, observable, measured, measured_se, simulated, simulated_se, std::nullopt, std::nullopt};
}

WhereReport where_with(double implausibility) {
  WhereReport w;
  TestGap t;
  t.test = "incline";
  t.implausibility = implausibility;
  w.tests.push_back(t);
  return w;
}

}  // namespace

TEST_CASE("The probe rule takes one third and the whole of the way to each end, in log for a factor", "[unit]") {
  const auto cohesion = probe_values(number_parameter("surface_energy", 0.0, 0.0, 0.5, "J/m^2"), {1.0 / 3.0, 1.0});
  REQUIRE(cohesion.size() == 2);
  CHECK(cohesion[0] == Approx(0.5 / 3.0));
  CHECK(cohesion[1] == 0.5);

  const auto tilt = number_parameter("tilt_rate_factor", 1.0, 0.25, 4.0);
  CHECK(is_factor(tilt));
  const auto factors = probe_values(tilt, {1.0 / 3.0, 1.0});
  REQUIRE(factors.size() == 4);
  CHECK(factors[0] == 0.25);
  CHECK(factors[1] == Approx(std::pow(0.25, 1.0 / 3.0)));
  CHECK(factors[2] == Approx(std::pow(4.0, 1.0 / 3.0)));
  CHECK(factors[3] == 4.0);

  CHECK_FALSE(is_factor(number_parameter("band_shift", 0.0, -0.1, 0.1)));
  const auto band = probe_values(number_parameter("band_shift", 0.0, -0.1, 0.1), {1.0 / 3.0, 1.0});
  REQUIRE(band.size() == 4);
  CHECK(band[1] == Approx(-0.1 / 3.0));
}

TEST_CASE("A signature is interpolated piecewise linearly, in log of a factor, and held outside its probes", "[unit]") {
  auto s = linear_signature("tilt_rate", "incline", number_parameter("tilt_rate_factor", 1.0, 0.25, 4.0),
                            {"static_friction"}, {0.6}, {0.0}, {1.0, 4.0}, 0.01);
  s.log_scale = true;
  s.probes[1].observables["incline.static_friction"] = sv(0.8, 0.03);
  // Halfway in log between 1 and 4 is 2: halfway in value and in se.
  const auto mid = interpolate(s, "incline.static_friction", 2.0);
  REQUIRE(mid);
  CHECK(mid->value == Approx(0.7));
  REQUIRE(mid->standard_error);
  CHECK(*mid->standard_error == Approx(0.02));
  // Below the lowest probe (1): held at it.
  CHECK(interpolate(s, "incline.static_friction", 0.5)->value == Approx(0.6));
  CHECK_FALSE(interpolate(s, "incline.slip_angle", 2.0));

  s.log_scale = false;  // linear in value: 2 is a third of the way from 1 to 4
  CHECK(interpolate(s, "incline.static_friction", 2.0)->value == Approx(0.6 + 0.2 / 3.0));
}

TEST_CASE("The total gap is chi2 = sum z^2 with a delta-method se from the simulated standard errors", "[unit]") {
  // z = 3 and z = -4: chi2 = 25, rms z = sqrt(12.5).
  std::vector<Comparand> cs{comparand("incline", "static_friction", 1.3, 0.06, 1.0, 0.08),  // sigma 0.1, z 3
                            comparand("rolling", "rolling_friction", 0.0, 0.5, 2.0, 0.0)};  // sigma 0.5, z -4
  CHECK(cs[0].z() == Approx(3.0));
  CHECK(cs[1].z() == Approx(-4.0));
  const auto t = total_gap(cs);
  CHECK(t.n == 2);
  CHECK(t.chi2 == Approx(25.0));
  CHECK(t.rms_z == Approx(std::sqrt(12.5)));
  // d(z^2)/ds = -2 z / sigma: 2 * 3 * 0.08 / 0.1 = 4.8; the second has no simulated se.
  CHECK(t.se == Approx(4.8));
  CHECK(t.rms_z_se == Approx(4.8 / (2.0 * 2.0 * std::sqrt(12.5))));
  CHECK(aic_score(25.0, 3.0) == Approx(20.0));
}

TEST_CASE("A signature's change has the se of its paired repeats, or of independent probes without them, and "
          "widens the se of a predicted gap, not its chi2",
          "[unit]") {
  const auto p = number_parameter("band_shift", 0.0, -0.1, 0.1);
  Signature s = linear_signature("fit_band", "repose", p, {"angle"}, {32.0}, {10.0}, {-0.1, 0.0, 0.1}, 0.5);
  // linear_signature puts the probes in the given order; the neutral one goes first.
  std::swap(s.probes[0], s.probes[1]);
  auto with_samples = [](SignatureProbe& probe, std::vector<double> x) {
    auto& v = probe.observables.at("repose.angle");
    v.samples = x;
    v.value = (x[0] + x[1] + x[2]) / 3.0;
  };
  with_samples(s.probes[0], {30.0, 32.0, 34.0});   // neutral, 0
  with_samples(s.probes[2], {31.0, 33.5, 35.0});   // +0.1: paired differences 1, 1.5, 1
  with_samples(s.probes[1], {29.0, 31.0, 33.0});   // -0.1: exactly -1 on every repeat
  const double paired = std::sqrt((2.0 / 36.0 + 1.0 / 9.0) / 2.0) / std::sqrt(3.0);  // sd 0.2887 / sqrt 3
  CHECK(*shift_standard_error(s, "repose.angle", 0.1) == Approx(paired));
  CHECK(*shift_standard_error(s, "repose.angle", 0.05) == Approx(paired / 2.0));  // half of the +0.1 change
  CHECK(*shift_standard_error(s, "repose.angle", -0.1) == Approx(0.0).margin(1e-12));  // common random numbers
  CHECK(*shift_standard_error(s, "repose.angle", 0.0) == 0.0);
  CHECK(*shift_standard_error(s, "repose.pile_height", 0.1) == 0.0);  // no probe has it: no change
  // A probe without samples: the probes are combined as independent (se 0.5 each here).
  s.probes[2].observables.at("repose.angle").samples.clear();
  CHECK(*shift_standard_error(s, "repose.angle", 0.1) == Approx(std::sqrt(0.5 * 0.5 + 0.5 * 0.5)));
  CHECK(*shift_standard_error(s, "repose.angle", 0.05) == Approx(std::sqrt(0.25 * 0.25 + 0.25 * 0.25)));

  // Predicted at +0.1 (value 33.1667, se unchanged), against a measurement it matches within 1 sigma:
  // the shift's se adds to the total's se, z and chi2 are those without it.
  const std::vector<Comparand> baseline{comparand("repose", "angle", 33.0, 0.3, 32.0, 0.4)};
  const auto predicted = predict(s, baseline, 0.1);
  CHECK(predicted[0].simulated == Approx(32.0 + (33.1666666667 - 32.0)));
  CHECK(predicted[0].shift_se == Approx(std::sqrt(0.5)));
  Comparand without = predicted[0];
  without.shift_se = 0.0;
  CHECK(predicted[0].z() == without.z());
  const double d = 2.0 * predicted[0].z() / predicted[0].sigma();
  CHECK(total_gap(predicted).se == Approx(std::abs(d) * std::sqrt(0.4 * 0.4 + 0.5)));
  CHECK(total_gap(predicted).chi2 == total_gap({without}).chi2);
}

TEST_CASE("The re-calibration moves the means only: a probe with wider error bars does not win by them", "[unit]") {
  // The paper's repose at default fidelity: the neutral probe 34.45 +- 0.62, the band
  // moved down (-0.1) 34.92 +- 1.01, up (+0.1) 32.87 +- 0.76; the baseline 34.72 +- 0.58 (5 piles)
  // against 26.45 +- 0.127. Moving the se with the probes chose -0.1, away from the measurement.
  const auto p = number_parameter("band_shift", 0.0, -0.1, 0.1);
  Signature s = linear_signature("fit_band", "repose", p, {"angle"}, {34.45}, {0.0}, {0.0, -0.1, 0.1}, 0.62);
  s.probes[1].observables.at("repose.angle") = sv(34.92, 1.01);
  s.probes[2].observables.at("repose.angle") = sv(32.87, 0.76);
  std::sort(s.probes.begin() + 1, s.probes.end(),
            [](const SignatureProbe& a, const SignatureProbe& b) { return number_of(a.value) < number_of(b.value); });
  std::vector<Comparand> baseline{comparand("repose", "angle", 26.45, 0.57 / std::sqrt(20.0), 34.72, 0.58)};
  baseline[0].simulated_dof = 4.0;
  baseline[0].measured_dof = 19.0;
  const auto fit = recalibrate(s, baseline);
  CHECK(number_of(fit.value) == Approx(0.1));
  CHECK(fit.predicted[0].simulated == Approx(34.72 - 1.58));
  CHECK(*fit.predicted[0].simulated_se == 0.58);  // the baseline's
  CHECK(fit.chi2 < baseline[0].z() * baseline[0].z());
  // At -0.1 the mean moves away, and nothing else changes: a larger chi2 than before.
  const auto away = predict(s, baseline, -0.1);
  CHECK(std::abs(away[0].z()) > std::abs(baseline[0].z()));
}

TEST_CASE("A confirmed score is paired: against the neutral twin at the confirming seed, not the baseline", "[unit]") {
  // The baseline's sample drew z = 5 by chance; at the confirming seed the neutral twin reads z = 0.5 and
  // the effect z = 0.4: the effect did nothing, which the paired score says (-1.9), where a score
  // against the baseline would have called it significant (22.8).
  const auto p = number_parameter("tilt_deg", 0.0, -3.0, 3.0, "deg");
  const auto s = linear_signature("camera_tilt", "repose", p, {"angle"}, {25.0}, {0.0}, {0.0, -3.0, 3.0}, 0.8);
  const std::vector<Comparand> baseline{comparand("repose", "angle", 30.0, 0.6, 25.0, 0.8)};
  REQUIRE(baseline[0].z() == Approx(5.0));
  const std::vector<Comparand> reference{comparand("repose", "angle", 30.0, 0.6, 29.5, 0.8)};
  const std::vector<Comparand> confirmed{comparand("repose", "angle", 30.0, 0.6, 29.6, 0.8)};
  const auto paired = assess(s, baseline, confirmed, reference);
  CHECK(paired.confirmed);
  REQUIRE(paired.confirm_reference);
  CHECK(paired.confirm_reference->chi2 == Approx(0.25));
  CHECK(paired.score == Approx(0.25 - 0.16 - 2.0));
  CHECK_FALSE(paired.significant);
  CHECK(paired.gap_before.chi2 == Approx(25.0));  // the baseline's gap is still reported
  const auto unpaired = assess(s, baseline, confirmed);
  CHECK(unpaired.score == Approx(25.0 - 0.16 - 2.0));
}

TEST_CASE("The re-calibration finds the parameter that closes a gap between two probes", "[unit]") {
  // One observable, linear in the surface energy between 0 and 0.5: measured where gamma = 0.137.
  const auto p = number_parameter("surface_energy", 0.0, 0.0, 0.5, "J/m^2");
  const auto s = linear_signature("moisture_cohesion", "incline", p, {"static_friction"}, {0.62}, {1.0},
                                  {0.0, 0.5 / 3.0, 0.5}, 0.005);
  const std::vector<Comparand> baseline{comparand("incline", "static_friction", 0.62 + 0.137, 0.01, 0.62, 0.005)};
  const auto fit = recalibrate(s, baseline);
  CHECK(number_of(fit.value) == Approx(0.137).margin(1e-6));  // finer than the 401-point scan's 1.25e-3
  CHECK(fit.chi2 == Approx(0.0).margin(1e-8));
  CHECK(fit.predicted[0].simulated == Approx(0.757).margin(1e-6));
}

TEST_CASE("An effect whose signature matches the residual pattern ranks first and explains the gap", "[unit]") {
  // The measurements sit where a tilt rate x2.5 would put both incline observables; rolling matches.
  const double k = 2.5;
  const std::vector<Comparand> baseline{comparand("incline", "static_friction", 0.62 + 0.04 * (k - 1), 0.005, 0.62, 0.004),
                                        comparand("incline", "slip_angle", 31.8 + 1.2 * (k - 1), 0.15, 31.8, 0.1),
                                        comparand("rolling", "rolling_friction", 0.1105, 0.004, 0.1105, 0.003)};
  const auto tilt_p = number_parameter("tilt_rate_factor", 1.0, 0.25, 4.0);
  auto tilt = linear_signature("tilt_rate", "incline", tilt_p, {"static_friction", "slip_angle"}, {0.62, 31.8},
                               {0.04, 1.2}, {1.0, 0.25, 0.63, 1.587, 4.0}, 0.004);
  // Matches the pattern: both incline observables move up together.
  // A decoy that moves only one of them, and the other down: it can halve the gap at best.
  auto decoy = linear_signature("size_distribution", "incline", number_parameter("size_min_factor", 0.5, 0.3, 1.0),
                                {"static_friction", "slip_angle"}, {0.62, 31.8}, {0.2, -3.0}, {0.5, 0.3, 0.73, 1.0},
                                0.004);
  // One that moves only rolling, which has no gap.
  auto rolling = linear_signature("moisture_cohesion", "rolling", number_parameter("surface_energy", 0.0, 0.0, 0.5),
                                  {"rolling_friction"}, {0.1105}, {0.3}, {0.0, 0.1667, 0.5}, 0.003);
  std::vector<RankedEffect> ranking{assess(decoy, baseline), assess(rolling, baseline), assess(tilt, baseline)};
  rank(ranking);
  REQUIRE(ranking.size() == 3);
  CHECK(ranking[0].effect == "tilt_rate");
  // The linear signature in value is not linear in log: the fit is close to 2.5, not exact.
  CHECK(number_of(ranking[0].value) == Approx(k).epsilon(0.15));
  CHECK(ranking[0].significant);
  CHECK(ranking[0].gap_before.chi2 > 100.0);
  CHECK(ranking[0].gap_after.chi2 < 0.1 * ranking[0].gap_before.chi2);
  CHECK(ranking[0].score == Approx(ranking[0].gap_before.chi2 - ranking[0].gap_after.chi2 - 2.0));
  CHECK(ranking[0].observables.size() == 3);
  CHECK(ranking[0].moved.size() == 2);  // both incline observables; rolling is not the effect's
  CHECK_THAT(ranking[0].moved.front(), Contains("incline."));
  CHECK(ranking[2].effect == "moisture_cohesion");
  CHECK(ranking[2].score == Approx(-2.0));  // best left at neutral: nothing gained, one parameter paid
  CHECK_FALSE(ranking[2].explains);
  select_forward(ranking, {decoy, rolling, tilt});
  CHECK(ranking[0].selected);
  CHECK_THAT(verdict(where_with(12.0), ranking), Contains("tilt_rate") && Contains("explains the gap"));
}

TEST_CASE("A no-effect control ranks nothing as significant and the verdict says there is no significant gap",
          "[unit]") {
  // Residuals of pure noise (|z| ~ 1); every effect can fit some of it, none 12 chi2 units' worth.
  const std::vector<Comparand> baseline{comparand("incline", "static_friction", 0.625, 0.005, 0.62, 0.003),
                                        comparand("incline", "slip_angle", 31.65, 0.15, 31.8, 0.1),
                                        comparand("rolling", "rolling_friction", 0.113, 0.004, 0.1105, 0.003)};
  std::vector<RankedEffect> ranking{
      assess(linear_signature("tilt_rate", "incline", number_parameter("tilt_rate_factor", 1.0, 0.25, 4.0),
                              {"static_friction", "slip_angle"}, {0.62, 31.8}, {0.04, 1.2}, {1.0, 0.25, 4.0}, 0.003),
             baseline),
      assess(linear_signature("moisture_cohesion", "rolling", number_parameter("surface_energy", 0.0, 0.0, 0.5),
                              {"rolling_friction"}, {0.1105}, {0.3}, {0.0, 0.5}, 0.003),
             baseline)};
  rank(ranking);
  for (const auto& r : ranking) {
    INFO(r.effect << " score " << r.score);
    CHECK_FALSE(r.significant);
    CHECK(r.gap_after.chi2 <= r.gap_before.chi2);  // a fit never predicts worse than leaving it neutral
  }
  // moisture fits the rolling residual (z = 0.5) exactly: a gain of 0.25, less than the 2 it costs;
  // tilt_rate cannot fit two residuals of opposite sign that it moves alike, and ranks below.
  REQUIRE(ranking.front().effect == "moisture_cohesion");
  CHECK(ranking.front().score == Approx(0.25 - 2.0).margin(1e-6));
  CHECK(ranking.back().score < ranking.front().score);
  CHECK_THAT(verdict(where_with(1.1), ranking), Contains("no significant gap"));
  CHECK(verdict(where_with(5.0), ranking) == "no effect in the catalogue explains the gap");
}

TEST_CASE("A choice effect is re-calibrated over its choices, and a confirming run sets gap_after", "[unit]") {
  EffectParameter p;
  p.name = "rolling";
  p.neutral = std::string("cdt");
  p.choices = {"cdt", "epsd"};
  Signature s;
  s.effect = "rolling_model";
  s.stage = "contact";
  s.parameter = p;
  s.tests = {"rolling"};
  s.discrete = true;
  for (const auto& [choice, value] : std::vector<std::pair<std::string, double>>{{"cdt", 0.111}, {"epsd", 0.150}}) {
    SignatureProbe probe;
    probe.value = choice;
    probe.observables["rolling.rolling_friction"] = sv(value, 0.004);
    s.probes.push_back(probe);
  }
  const std::vector<Comparand> baseline{comparand("rolling", "rolling_friction", 0.16, 0.003, 0.111, 0.004)};
  CHECK(interpolate(s, "rolling.rolling_friction", EffectValue(std::string("epsd")))->value == 0.150);
  const auto r = assess(s, baseline);
  CHECK(std::get<std::string>(r.value) == "epsd");
  CHECK(r.gap_before.chi2 == Approx(std::pow(0.049 / 0.005, 2)));
  CHECK(r.gap_after.chi2 == Approx(std::pow(0.010 / 0.005, 2)));
  CHECK(r.score == Approx(r.gap_before.chi2 - r.gap_after.chi2 - 2.0));
  CHECK_FALSE(r.confirmed);

  // The confirming run (another seed) lands a little lower: gap_after is its, predicted kept.
  auto confirmed = predict(s, baseline, std::string("epsd"));
  confirmed[0].simulated = 0.145;
  const auto c = assess(s, baseline, confirmed);
  CHECK(c.confirmed);
  CHECK(c.gap_after.chi2 == Approx(std::pow(0.015 / 0.005, 2)));
  CHECK(c.gap_after_predicted.chi2 == Approx(r.gap_after.chi2));
  CHECK(c.observables[0].z_after == Approx(3.0));
  CHECK(*c.observables[0].z_after_predicted == Approx(2.0));
}

TEST_CASE("A signature's change is added to the baseline, so a baseline from other runs keeps its own values",
          "[unit]") {
  // A campaign's verification runs as the baseline (simulated 26.0) while the signature's neutral
  // run at the diagnosis's seed gave 27.0: the effect's +2 at its end applies to 26.
  const auto s = linear_signature("lift_speed", "repose", number_parameter("lift_speed_factor", 1.0, 0.25, 4.0),
                                  {"angle"}, {27.0}, {2.0 / 3.0}, {1.0, 4.0}, 0.5);
  const std::vector<Comparand> baseline{comparand("repose", "angle", 26.45, 0.13, 26.0, 0.4)};
  const auto at_end = predict(s, baseline, 4.0);
  CHECK(at_end[0].simulated == Approx(28.0));
  CHECK(predict(s, baseline, 1.0)[0].simulated == Approx(26.0));
}

TEST_CASE("Forward selection keeps an effect only if it still helps once the better ones are in", "[unit]") {
  // A large incline gap that tilt_rate x2.5 explains, a decoy that moves the same observables
  // less well (significant alone on a gap this large), and a rolling gap that only moisture explains.
  const double k = 2.5;
  const std::vector<Comparand> baseline{comparand("incline", "static_friction", 0.62 + 0.04 * (k - 1), 0.005, 0.62, 0.004),
                                        comparand("incline", "slip_angle", 31.8 + 1.2 * (k - 1), 0.15, 31.8, 0.1),
                                        comparand("rolling", "rolling_friction", 0.1105 + 0.03, 0.004, 0.1105, 0.003)};
  const auto tilt = linear_signature("tilt_rate", "incline", number_parameter("tilt_rate_factor", 1.0, 0.25, 4.0),
                                     {"static_friction", "slip_angle"}, {0.62, 31.8}, {0.04, 1.2},
                                     {1.0, 0.25, 0.63, 1.587, 4.0}, 0.004);
  const auto decoy = linear_signature("size_distribution", "incline", number_parameter("size_min_factor", 0.5, 0.3, 1.0),
                                      {"static_friction", "slip_angle"}, {0.62, 31.8}, {0.2, -3.0},
                                      {0.5, 0.3, 0.73, 1.0}, 0.004);
  const auto wet = linear_signature("moisture_cohesion", "rolling", number_parameter("surface_energy", 0.0, 0.0, 0.5),
                                    {"rolling_friction"}, {0.1105}, {0.3}, {0.0, 0.1667, 0.5}, 0.003);
  const std::vector<Signature> signatures{decoy, wet, tilt};
  std::vector<RankedEffect> ranking;
  for (const auto& s : signatures) ranking.push_back(assess(s, baseline));
  rank(ranking);
  select_forward(ranking, signatures);
  REQUIRE(ranking.front().effect == "tilt_rate");
  auto find = [&](const std::string& name) -> const RankedEffect& {
    for (const auto& r : ranking)
      if (r.effect == name) return r;
    FAIL("no " << name);
    return ranking.front();
  };
  const auto& decoy_r = find("size_distribution");
  const auto& wet_r = find("moisture_cohesion");
  CHECK(find("tilt_rate").selected);
  CHECK(*find("tilt_rate").score_given_selected == find("tilt_rate").score);
  CHECK(decoy_r.significant);  // alone it takes a bite out of the incline gap...
  CHECK_FALSE(decoy_r.selected);  // ...but adds nothing beyond tilt_rate
  REQUIRE(decoy_r.score_given_selected);
  CHECK(*decoy_r.score_given_selected < significant_score);
  CHECK(wet_r.selected);  // the rolling gap is its own: it stays significant given tilt_rate
  CHECK(*wet_r.score_given_selected > significant_score);
  const std::string v = verdict(where_with(40.0), ranking);
  CHECK_THAT(v, Contains("tilt_rate") && Contains("with it, also moisture_cohesion") &&
                    Contains("significant alone but not beyond the selected: size_distribution"));

  // Nothing significant at the top: nothing is selected.
  std::vector<RankedEffect> flat{assess(wet, {comparand("rolling", "rolling_friction", 0.1105, 0.004, 0.1105, 0.003)})};
  select_forward(flat, signatures);
  CHECK_FALSE(flat.front().selected);
}

TEST_CASE("A run that failed is remembered with its inputs and not simulated again", "[unit]") {
  const auto dir = std::filesystem::temp_directory_path() / ("calbench_failed_run_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  lab::LabRunOptions run;
  run.out = dir / "incline";
  run.quick = true;
  run.sets = {"no_such_key=1"};  // the lab test refuses it before simulating anything
  std::string first;
  try {
    run_or_reuse("incline", run);
  } catch (const std::exception& e) {
    first = e.what();
  }
  REQUIRE_FALSE(first.empty());
  REQUIRE(std::filesystem::exists(run.out / "failed.json"));
  // The same inputs: the same message again, marked as cached, without running.
  CHECK_THROWS_WITH(run_or_reuse("incline", run), Contains(first) && Contains("cached"));
  // Other inputs are not answered from it.
  run.seed = 7;
  CHECK_THROWS_WITH(run_or_reuse("incline", run), !Contains("cached"));
  std::filesystem::remove_all(dir);
}

TEST_CASE("A cached run is reused at its own thread count only: a pile at another one is another sample", "[unit]") {
  const auto dir = std::filesystem::temp_directory_path() / ("calbench_threads_run_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  lab::LabRunOptions run;
  run.out = dir / "incline";
  run.quick = true;
  run.sets = {"no_such_key=1"};  // were it run, the lab test would refuse it before simulating
  std::filesystem::create_directories(run.out);
  const nlohmann::json cached = {{"test", "incline"},  {"sets", run.sets},  {"seed", 1},
                                 {"quick", true},      {"threads", 1},      {"config_sources", {"embedded:lab/incline.toml"}},
                                 {"mean", 0.42}};
  std::ofstream(run.out / "result.json") << cached.dump();
  CHECK(run_or_reuse("incline", run)["mean"] == 0.42);
  run.threads = 2;
  CHECK_THROWS_WITH(run_or_reuse("incline", run), Contains("no_such_key"));  // run, not reused
  std::filesystem::remove_all(dir);
}
