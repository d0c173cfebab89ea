// `calbench peer export liggghts [repose] --out DIR`: the repose test as calbench's config describes
// it (data/lab/repose.toml with --quick and --set applied as `calbench run repose` applies them, read
// by repose's own read_setup) written as a LIGGGHTS 3.8 input, DIR/in.repose and the cylinder's STL
// (bench/peers/liggghts_repose.hpp). The final dump it makes is measured by `calbench pile measure
// DIR/final.dump --format liggghts`.
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench/cli/command.hpp"
#include "bench/config/strict_toml.hpp"
#include "bench/lab/lab_test.hpp"
#include "bench/lab/repose.hpp"
#include "bench/peers/liggghts_repose.hpp"

namespace calbench::cli {
namespace {

using ojson = nlohmann::ordered_json;
namespace repose = lab::repose;

struct Options {
  std::string scenario = "repose", out;
  std::vector<std::string> sets;
  std::uint64_t seed = 1;
  int size_classes = 5;
  bool quick = false, json = false;
};

// The repose config exactly as `calbench run repose` layers it: the embedded default, its [quick]
// section with --quick, then each --set; every key must be one the test reads.
repose::Setup read_repose(const Options& o) {
  const std::string source = "embedded:" + lab::find_lab_test("repose").default_config;
  auto document = config::Document::parse(lab::default_config_text("repose"), source);
  document.take_section("quick", o.quick);
  for (const auto& s : o.sets) document.set(s);
  const auto root = document.root();
  auto setup = repose::read_setup(root);
  root.finish_all();
  return setup;
}

void export_liggghts(const Options& o) {
  if (o.scenario != "repose") throw InputError("scenario " + o.scenario + ": expected repose");
  const auto setup = read_repose(o);
  std::string provenance;
  if (o.quick) provenance = "--quick";
  for (const auto& s : o.sets) provenance.append(provenance.empty() ? "" : " ").append("--set " + s);
  peers::liggghts::ReposeExportOptions options;
  options.size_classes = o.size_classes;
  options.seed = o.seed;
  options.provenance = provenance;
  const auto e = peers::liggghts::export_repose(setup, options);

  namespace fs = std::filesystem;
  const fs::path dir(o.out);
  fs::create_directories(dir);
  std::vector<std::string> files;
  for (const auto& f : e.files) {
    write_file_atomically(dir / f.name, f.contents);
    files.push_back(f.name);
  }
  if (o.json) {
    ojson j;
    j["scenario"] = o.scenario;
    j["out"] = o.out;
    j["files"] = files;
    j["time_step_s"] = e.time_step;
    j["rayleigh_time_s"] = e.rayleigh_time;
    j["size_factors"] = e.size_factors;
    j["spheres_per_stalk"] = e.spheres_per_stalk;
    j["count"] = setup.count;
    j["settle_steps"] = e.settle_steps;
    j["lift_steps"] = e.lift_steps;
    j["batch_steps"] = e.batch_steps;
    j["batches"] = e.batches;
    j["seeds"] = e.seeds;
    j["quick"] = o.quick;
    j["sets"] = o.sets;
    std::cout << j.dump(2) << '\n';
    return;
  }
  std::cout << "wrote " << o.out << "/: ";
  for (std::size_t i = 0; i < files.size(); ++i) std::cout << (i ? ", " : "") << files[i];
  std::cout << "\n  " << setup.count << " " << setup.level << " stalks at " << e.size_factors.size()
            << " size classes, time step " << e.time_step << " s, " << e.settle_steps << " + " << e.lift_steps
            << " steps\n  run: cd " << o.out << " && liggghts -in in.repose; then calbench pile measure "
            << (fs::path(o.out) / "final.dump").string() << " --format liggghts" << (o.quick ? " --quick" : "") << '\n';
}

void add(CLI::App& root) {
  auto& peer = group(root, "peer", "The lab tests as inputs for other DEM codes");
  auto& exp = group(peer, "export", "Write a lab test as another DEM code's input");
  auto* cmd = exp.add_subcommand("liggghts", "Write the repose test as a LIGGGHTS 3.8 input (in.repose, cylinder.stl)");
  static Options o;
  cmd->add_option("SCENARIO", o.scenario, "The lab test to write (repose)")->capture_default_str()
      ->check(CLI::IsMember({"repose"}));
  cmd->add_option("--out", o.out, "Folder to write in.repose and cylinder.stl into (created if missing)")->required();
  cmd->add_flag("--quick", o.quick, "The repose config's [quick] section, as `calbench run repose --quick`");
  cmd->add_option("--seed", o.seed, "Seed; the LIGGGHTS seeds (primes > 10000) follow from it")->capture_default_str();
  cmd->add_option("--set", o.sets, "Override one repose config key, e.g. --set particles.count=500 (repeatable)");
  cmd->add_option("--size-classes", o.size_classes, "Multisphere templates spanning the size law uniformly")
      ->capture_default_str()->check(CLI::Range(1, 100));
  cmd->add_flag("--json", o.json, "Print JSON instead of the summary");
  cmd->footer("The final dump (final.dump) is measured by `calbench pile measure DIR/final.dump --format liggghts`. "
              "What the input does not reproduce: docs/cli.md#calbench-peer-export-liggghts.");
  cmd->callback([] { export_liggghts(o); });
}

const CommandRegistration registration{74, add};

}  // namespace
}  // namespace calbench::cli
