// `calbench run TEST`: one virtual lab test (bench/lab/) with the paper's procedure as default.
#include <iostream>
#include <string>
#include <vector>

#include "bench/cli/command.hpp"
#include "bench/lab/lab_test.hpp"

namespace calbench::cli {
namespace {

struct Options {
  std::string test;
  lab::LabRunOptions run;
  bool json = false;
  bool print_config = false;
};

void print_human(const nlohmann::json& r) {
  std::cout << r["test"].get<std::string>() << ": " << r["quantity"].get<std::string>() << " "
            << r["symbol"].get<std::string>();
  if (r.contains("mean")) {
    std::cout << " = " << r["mean"].get<double>();
    if (!r["sd"].is_null()) std::cout << " +/- " << r["sd"].get<double>() << " (sd)";
    if (!r["unit"].get<std::string>().empty()) std::cout << ' ' << r["unit"].get<std::string>();
  }
  std::cout << ", n = " << r["n"].get<std::size_t>();
  if (!r["equation"].get<std::string>().empty()) std::cout << ", by " << r["equation"].get<std::string>();
  std::cout << '\n';
  if (r.contains("input") && r.contains("mean"))
    std::cout << "  input " << r["input"].get<double>() << ", difference " << r["difference"].get<double>() << " ("
              << 100.0 * r["relative_difference"].get<double>() << " %)\n";
  std::cout << "  wrote " << r["out"].get<std::string>() << "/result.json";
  for (const auto& a : r["artefacts"]) std::cout << ", " << a.get<std::string>();
  std::cout << "  (" << r["wall_seconds"].get<double>() << " s)\n";
}

void run(const Options& o) {
  if (o.print_config) {
    std::cout << lab::default_config_text(o.test);
    return;
  }
  const auto result = lab::run_lab_test(o.test, o.run);  // progress goes to stderr, so --json stays clean
  if (o.json)
    std::cout << result.dump(2) << '\n';
  else
    print_human(result);
}

void add(CLI::App& root) {
  static Options options;
  std::string names, list;
  for (const auto& t : lab::lab_tests()) {
    names.append(names.empty() ? "" : "|").append(t.name);
    list.append("\n  ").append(t.name).append(": ").append(t.summary);
  }
  auto* cmd = root.add_subcommand("run", "Run one virtual lab test as in the paper (" + names + ")");
  cmd->footer("Tests:" + list +
              "\n\nThe default config of each is the paper's procedure (print it with --print-config); "
              "--config layers a TOML file over it, --set one key; unknown keys are errors. "
              "Writes result.json (quantity, mean, sd, n, inputs, seed, version), raw series (CSV) and plots (PNG).");
  std::vector<std::string> choices;
  for (const auto& t : lab::lab_tests()) choices.push_back(t.name);
  cmd->add_option("TEST", options.test, "The lab test")->required()->check(CLI::IsMember(choices));
  cmd->add_option("--config", options.run.config_file, "TOML file layered over the test's default config");
  cmd->add_option("--set", options.run.sets, "Override one config key, e.g. --set repeats=5 (repeatable)");
  cmd->add_option("--out", options.run.out, "Output folder (default: <TEST>-out)");
  cmd->add_option("--seed", options.run.seed, "Base random seed")->capture_default_str();
  cmd->add_option("--threads", options.run.threads, "OpenMP threads per simulation")->capture_default_str()
      ->check(CLI::Range(1, 256));
  cmd->add_flag("--quick", options.run.quick, "Lowest fidelity (the config's [quick] section): for tests and previews");
  cmd->add_flag("--json", options.json, "Print the result JSON instead of a summary");
  cmd->add_flag("--print-config", options.print_config, "Print the test's default config and exit");
  cmd->callback([] { run(options); });
}

const CommandRegistration registration{15, add};

}  // namespace
}  // namespace calbench::cli
