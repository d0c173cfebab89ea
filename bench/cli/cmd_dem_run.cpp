// `calbench dem run CASE.toml`: runs a DEM scenario file and writes probes (CSV), VTK frames and
// a manifest into an output folder, with a progress bar on the terminal.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "bench/cli/command.hpp"
#include "bench/io/vtk.hpp"
#include "bench/scenario/scenario.hpp"
#include "bench/version.hpp"

namespace calbench::cli {
namespace {

struct Options {
  std::string scenario;
  std::string out;
  bool quiet = false;
};

std::string probes_header(const dem::Simulation& sim) {
  std::string h = "time,spheres,kinetic_energy,coordination_number,pair_contacts,wall_contacts";
  for (std::size_t w = 0; w < sim.walls().size(); ++w)
    for (const char* c : {"fx", "fy", "fz", "tx", "ty", "tz"}) h += ",wall" + std::to_string(w) + "_" + c;
  return h + '\n';
}

std::string probes_row(const dem::Simulation& sim) {
  std::ostringstream row;
  row.precision(10);
  row << sim.time() << ',' << sim.spheres().size() << ',' << sim.kinetic_energy() << ',' << sim.coordination_number()
      << ',' << sim.pair_contact_count() << ',' << sim.wall_contact_count();
  for (std::size_t w = 0; w < sim.walls().size(); ++w) {
    const auto f = sim.wall_force(w), t = sim.wall_torque(w);
    row << ',' << f.x() << ',' << f.y() << ',' << f.z() << ',' << t.x() << ',' << t.y() << ',' << t.z();
  }
  row << '\n';
  return row.str();
}

void progress(double t, double duration, double steps_per_s, double seconds_left) {
  const int width = 30, filled = static_cast<int>(width * std::min(1.0, t / duration));
  std::fprintf(stderr, "\r[%.*s%*s] %5.1f%%  t = %.4g / %.4g s  %.3g steps/s  %.0f s left   ", filled,
               "##############################", width - filled, "", 100.0 * t / duration, t, duration, steps_per_s,
               seconds_left);
  std::fflush(stderr);
}

void run(const Options& o) {
  namespace fs = std::filesystem;
  auto scenario = scenario::load(o.scenario);
  dem::Simulation& sim = *scenario.simulation;
  const fs::path out = o.out.empty() ? fs::path(fs::path(o.scenario).stem().string() + "-out") : fs::path(o.out);
  fs::create_directories(out / "vtk");
  nlohmann::json manifest{{"program", "calbench dem run"},
                          {"version", calbench::version},
                          {"scenario", o.scenario},
                          {"resolved", scenario.description},
                          {"time_step", sim.time_step()},
                          {"rayleigh_time", scenario.rayleigh_time},
                          {"hertz_contact_time", scenario.hertz_contact_time},
                          {"spheres", sim.spheres().size()},
                          {"walls", sim.walls().size()},
                          {"contact", sim.law().describe()}};
  write_file_atomically(out / "manifest.json", manifest.dump(2) + "\n");
  write_file_atomically(out / "scenario.toml", read_file(o.scenario));

  std::string csv = probes_header(sim);
  const bool bar = !o.quiet && isatty(STDERR_FILENO);
  const auto steps_total = static_cast<std::size_t>(std::ceil(scenario.duration / sim.time_step()));
  const auto steps_per_output = std::max<std::size_t>(1, static_cast<std::size_t>(std::llround(scenario.output_interval / sim.time_step())));
  const auto start = std::chrono::steady_clock::now();
  std::size_t frame = 0, done = 0;
  sim.compute_forces();
  auto output = [&] {
    if (scenario.delete_outside) sim.remove_outside(*scenario.delete_outside);
    csv += probes_row(sim);
    if (scenario.vtk) {
      char name[64];
      std::snprintf(name, sizeof name, "spheres_%05zu.vtk", frame);
      write_file_atomically(out / "vtk" / name, io::spheres_vtk(sim));
    }
    ++frame;
  };
  output();
  while (done < steps_total) {
    const std::size_t chunk = std::min(steps_per_output, steps_total - done);
    sim.run(chunk);
    done += chunk;
    output();
    if (bar) {
      const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      const double rate = done / std::max(seconds, 1e-9);
      progress(sim.time(), scenario.duration, rate, (steps_total - done) / rate);
    }
  }
  if (bar) std::fprintf(stderr, "\n");
  write_file_atomically(out / "probes.csv", csv);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cout << "ran " << done << " steps (" << sim.time() << " s simulated) of " << sim.spheres().size()
            << " spheres in " << seconds << " s; wrote " << frame << " frames to " << out.string() << '\n';
}

void add(CLI::App& root) {
  auto& dem = group(root, "dem", "The DEM core: run scenarios, benchmark");
  auto* cmd = dem.add_subcommand("run", "Run a DEM scenario file (TOML) and write probes, VTK frames and a manifest");
  static Options options;
  cmd->add_option("CASE", options.scenario, "Scenario file (TOML)")->required();
  cmd->add_option("--out", options.out, "Output folder (default: <CASE>-out)");
  cmd->add_flag("--quiet", options.quiet, "No progress bar");
  cmd->callback([] { run(options); });
}

const CommandRegistration registration{61, add};

}  // namespace
}  // namespace calbench::cli
