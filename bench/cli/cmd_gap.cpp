// `calbench gap ...`: the sim-to-real gap diagnosis: the effects catalogue, the
// observables, synthetic measurements with a withheld effect, and the diagnosis: where a
// measurement set departs from the simulations, which effect explains it and how far.
#include <unistd.h>

#include <filesystem>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include "bench/cli/command.hpp"
#include "bench/gap/diagnose.hpp"
#include "bench/gap/effect.hpp"
#include "bench/gap/measurements.hpp"
#include "bench/gap/observables.hpp"
#include "bench/gap/synth.hpp"
#include "bench/gap/where.hpp"
#include "bench/lab/lab_test.hpp"

namespace calbench::cli {
namespace {

namespace fs = std::filesystem;

// A scratch folder for lab-test runs that must not be left beside the output (their result.json
// records the overrides, i.e. the withheld effect), removed when it goes out of scope.
class ScratchFolder {
 public:
  explicit ScratchFolder(const std::string& label)
      : path_(fs::temp_directory_path() / ("calbench-" + label + "-" + std::to_string(::getpid()))) {
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~ScratchFolder() {
    std::error_code ignored;
    fs::remove_all(path_, ignored);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

void print_effects(bool json) {
  if (json) {
    std::cout << gap::effects_json().dump(2) << '\n';
    return;
  }
  for (const auto& e : gap::effects()) {
    const auto& p = e.parameter;
    std::cout << e.name << " [" << e.stage << "]: " << e.summary << "\n  " << p.name;
    if (p.is_choice()) {
      std::cout << " one of";
      for (const auto& c : p.choices) std::cout << ' ' << c;
      std::cout << ", neutral " << std::get<std::string>(p.neutral);
    } else {
      std::cout << " [" << p.unit << "] in [" << p.low << ", " << p.high << "], neutral " << std::get<double>(p.neutral);
    }
    std::cout << "; tests:";
    for (const auto& t : e.tests) std::cout << ' ' << t;
    std::cout << '\n';
  }
}

void print_observables(bool json) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& s : gap::observable_catalogue()) {
    if (json) {
      out.push_back({{"test", s.test},
                     {"name", s.name},
                     {"unit", s.unit},
                     {"meaning", s.meaning},
                     {"headline", s.headline},
                     {"curve", s.curve},
                     {"simulated", s.read != nullptr},
                     {"missing", s.missing}});
      continue;
    }
    std::cout << s.test << '.' << s.name << " [" << s.unit << "]" << (s.headline ? " (headline)" : "") << ": "
              << s.meaning << '\n';
    if (!s.read) std::cout << "    not simulated: " << s.missing << '\n';
  }
  if (json) std::cout << out.dump(2) << '\n';
}

struct SynthArgs {
  std::vector<std::string> effects, tests;
  std::string out, keep_runs;
  gap::SynthOptions options;
};

void synth(SynthArgs& a) {
  for (const auto& e : a.effects) a.options.effects.push_back(gap::parse_effect_assignment(e));
  a.options.tests = a.tests;
  std::optional<ScratchFolder> scratch;
  if (a.keep_runs.empty()) {
    scratch.emplace("gap-synth");
    a.options.runs = scratch->path();
  } else {
    a.options.runs = a.keep_runs;
  }
  a.options.show_progress = true;
  const auto result = gap::synthesise(a.options);
  write_file_atomically(a.out, gap::format_measurements(result.measurements, gap::synth_header(a.options, result)));
  std::cout << "wrote " << a.out << ": " << result.measurements.measurements.size() << " measurements from "
            << result.results.size() << " lab tests";
  if (!result.missing.empty()) std::cout << " (" << result.missing.size() << " observables not simulated)";
  std::cout << '\n';
}

struct DiagnoseArgs {
  std::string measurements, results, keep_runs, campaign;
  std::vector<std::string> tests, effects, sets;
  bool json = false, quick = false;
  std::uint64_t seed = 1;
  int threads = 1, confirm = 2;
};

void diagnose(const DiagnoseArgs& a) {
  const auto measured = a.measurements == "paper" ? gap::paper_measurements() : gap::read_measurements(a.measurements);
  gap::DiagnoseOptions o;
  o.effects = a.effects;
  o.tests = a.tests;
  o.confirm = a.confirm;
  o.seed = a.seed;
  o.quick = a.quick;
  o.threads = a.threads;
  if (!a.json) o.log = [](const std::string& line) { std::cerr << "gap diagnose: " << line << '\n'; };
  std::string campaign_summary;
  if (!a.campaign.empty()) {
    const auto b = gap::campaign_baseline(a.campaign);
    o.sets[b.test] = b.sets;
    o.calibrated.insert(b.calibrated.begin(), b.calibrated.end());
    if (!b.config_file.empty()) o.config_files[b.test] = b.config_file;
    if (b.verification) o.baseline[b.test] = *b.verification;
    campaign_summary = b.summary;
  }
  for (auto& [test, sets] : gap::parse_test_sets(a.sets, "gap diagnose --set"))
    o.sets[test].insert(o.sets[test].end(), sets.begin(), sets.end());  // after a campaign's own
  if (!a.results.empty()) {
    o.run_missing_baseline = false;
    for (const auto& m : measured.measurements) {
      const fs::path file = fs::path(a.results) / m.test / "result.json";
      if (!o.baseline.count(m.test) && fs::exists(file)) o.baseline[m.test] = nlohmann::json::parse(read_file(file));
    }
  }
  std::optional<ScratchFolder> scratch;
  if (a.keep_runs.empty()) {
    scratch.emplace("gap-diagnose");
    o.runs = scratch->path();
  } else {
    o.runs = a.keep_runs;
  }
  const auto d = gap::diagnose(measured, o);
  if (a.json) {
    auto j = gap::diagnosis_json(d);
    if (!campaign_summary.empty()) j["campaign"] = campaign_summary;
    std::cout << j.dump(2) << '\n';
    return;
  }
  std::cout << "measurements: " << measured.source << '\n';
  if (!campaign_summary.empty()) std::cout << "baseline: " << campaign_summary << '\n';
  std::cout << '\n' << gap::where_table(d.where) << '\n';
  if (!d.consistency.empty())
    std::cout << "the model's parameters against their independent measurements:\n"
              << gap::consistency_table(d.consistency) << '\n';
  std::cout << gap::ranking_table(d);
}

void add(CLI::App& root) {
  auto& g = group(root, "gap", "Sim-to-real gap: effects the baseline leaves out, synthetic data, diagnosis");

  static bool effects_json = false;
  auto* effects = g.add_subcommand("effects", "List the catalogue of switchable effects (bench/gap/effects/)");
  effects->add_flag("--json", effects_json, "Print [{name, stage, parameter, neutral, range, tests}] as JSON");
  effects->callback([] { print_effects(effects_json); });

  static bool observables_json = false;
  auto* observables =
      g.add_subcommand("observables", "List the observables a measurement file may hold, and which are simulated");
  observables->add_flag("--json", observables_json, "Print as JSON");
  observables->callback([] { print_observables(observables_json); });

  static SynthArgs s;
  auto* sy = g.add_subcommand("synth", "Make measurements with hidden effects switched on, with measurement noise");
  sy->footer("Runs the lab tests with the effects' config overrides and reads their observables: one with simulated "
             "repeats is written as their mean, sd and n (each simulated repeat one physical repeat); a fitted one as "
             "its value and standard error; one without spread (one repeat) as its value without an sd, so it is not "
             "counted, unless --relative-sd F > 0 claims one: mean = simulated + N(0, sd^2/n), sd = F x |value|, "
             "n = --repeats. The file written does not name the effects.");
  sy->add_option("--effect", s.effects, "NAME=VALUE of an effect to switch on (repeatable; none: a control)");
  sy->add_option("--tests", s.tests, "Lab tests to run (default: all)")->delimiter(',');
  sy->add_option("--seed", s.options.seed, "Seed of the simulations and the noise")->capture_default_str();
  sy->add_option("--out", s.out, "Measurement file to write (TOML)")->required();
  sy->add_flag("--quick", s.options.quick, "Lowest fidelity of every lab test");
  sy->add_option("--threads", s.options.threads, "OpenMP threads per simulation")->capture_default_str()
      ->check(CLI::Range(1, 256));
  sy->add_option("--repeats", s.options.repeats, "n of an observable without simulated spread")
      ->capture_default_str()->check(CLI::Range(1, 100000));
  sy->add_option("--relative-sd", s.options.relative_sd, "sd / |value| claimed where the simulation gives no spread (0: no sd, not counted)")
      ->capture_default_str()->check(CLI::Range(0.0, 10.0));
  sy->add_option("--keep-runs", s.keep_runs, "Keep the lab-test runs in this folder (they name the effects)");
  sy->callback([] { synth(s); });

  static DiagnoseArgs d;
  auto* di = g.add_subcommand("diagnose", "Where the measurements depart from the simulations, which effect explains it, how far");
  di->footer("MEASUREMENTS is a measurement file (bench/gap/measurements.hpp) or 'paper' for the paper's own. "
             "Where: the measured lab tests run at the baseline (--quick, --seed; or --results, or --campaign's "
             "calibrated point) and give z per observable and max |z| per test (implausible above 3). "
             "Which: each candidate effect's tests run at a few values of its parameter (same seed), its parameter "
             "is re-fitted to minimise chi2 = sum z^2, and effects are ranked by delta AIC = chi2_before - "
             "chi2_after - 2 (significant above 10); the best --confirm effects are run again at the fitted value "
             "with another seed. How far: z before/after per observable, chi2 and rms z with their se. "
             "Runs are cached in --keep-runs DIR (reused by a re-run). See bench/gap/diagnose.hpp.");
  di->add_option("MEASUREMENTS", d.measurements, "Measurement file, or 'paper'")->required();
  di->add_option("--campaign", d.campaign,
                 "Campaign folder (campaign run/calibrate/reproduce): its test's baseline is the calibrated optimum, "
                 "and its verification runs if it has them");
  di->add_option("--effects", d.effects, "Candidate effects (default: the whole catalogue; none: the where-part only)")->delimiter(',');
  di->add_option("--confirm", d.confirm, "Confirming runs for the top K effects (0: none)")->capture_default_str()
      ->check(CLI::Range(0, 1000));
  di->add_option("--results", d.results, "Folder of lab-test outputs, DIR/TEST/result.json, as the baseline (tests without one are not run)");
  di->add_option("--tests", d.tests, "Only these tests")->delimiter(',');
  di->add_flag("--quick", d.quick, "Run everything at the lowest fidelity");
  di->add_option("--seed", d.seed,
                 "Seed of the signature runs and their neutral twin (baseline: seed + 2000; confirming runs: seed + 1000)")
      ->capture_default_str();
  di->add_option("--threads", d.threads, "OpenMP threads per simulation")->capture_default_str()
      ->check(CLI::Range(1, 256));
  di->add_option("--keep-runs", d.keep_runs, "Keep (and reuse) the runs in this folder");
  di->add_option("--set", d.sets,
                 "TEST:KEY=VALUE override of every run of a lab test (repeatable; e.g. repose:repeats=3 gives a "
                 "--quick pile a spread; after a --campaign's own)");
  di->add_flag("--json", d.json, "Print JSON: where, missing, cutoff, ranking, signatures, verdict, gap_before");
  di->callback([] { diagnose(d); });
}

const CommandRegistration registration{62, add};

}  // namespace
}  // namespace calbench::cli
