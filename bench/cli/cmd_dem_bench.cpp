// `calbench dem bench`: the DEM speed benchmark case (bench/dem_bench/), printing
// particle-steps per second of its two timed phases from one run.
#include <cstdio>
#include <cstdlib>
#include <iostream>

#include <nlohmann/json.hpp>

#include "bench/cli/command.hpp"
#include "bench/dem_bench/benchmark.hpp"

namespace calbench::cli {
namespace {

void add(CLI::App& root) {
  auto& dem = group(root, "dem", "The DEM core: run scenarios, benchmark");
  auto* bench = dem.add_subcommand("bench", "Time the benchmark case (settling in a 100 mm cylinder, then the settled bed)");
  static dem_bench::BenchmarkOptions options;
  static bool json = false;
  bench->add_option("--n", options.particles, "Number of bodies: spheres (r = 2.5 mm), or stalks with --clumps")
      ->capture_default_str();
  bench->add_option("--clumps", options.clumps,
                    "Rigid cotton stalks of this level of particles/cotton_stalk.toml (coarse, medium, paper) "
                    "instead of spheres, at the template's size law, in a 200 mm cylinder");
  bench->add_option("--threads", options.threads, "OpenMP threads")->capture_default_str();
  bench->add_option("--steps", options.steps, "Steps per timed phase")->capture_default_str();
  bench->add_option("--settle-time", options.settle_time,
                    "Simulated time [s] before the bed phase; 0 runs until the bed is at rest")
      ->capture_default_str();
  bench->add_option("--seed", options.seed, "Seed of the random insertion")->capture_default_str();
  bench->add_option("--checkpoint", options.checkpoint,
                    "State file of the settled bed: loaded if it exists (only the bed phase runs, for "
                    "profiling), else written at the start of the bed phase");
  bench->add_flag("--json", json, "Print JSON instead of a table");
  bench->callback([] {
    const auto r = dem_bench::run_benchmark(options);
    auto phase = [](const dem_bench::PhaseResult& p) {
      return nlohmann::json{{"particle_steps_per_s", p.particle_steps_per_s},
                            {"sphere_steps_per_s", p.sphere_steps_per_s},
                            {"contact_updates_per_s", p.contact_updates_per_s},
                            {"steps", p.steps},
                            {"wall_seconds", p.wall_seconds},
                            {"cpu_seconds", p.cpu_seconds},
                            {"neighbour_builds", p.neighbour_builds},
                            {"coordination_number", p.coordination_number}};
    };
    if (json) {
      std::cout << nlohmann::json{{"particles", r.particles},
                                  {"spheres", r.spheres},
                                  {"clumps", r.clumps},
                                  {"active_constituents", r.active_constituents},
                                  {"threads", r.threads},
                                  // How OpenMP threads wait (calbench sets PASSIVE unless told otherwise, main.cpp).
                                  {"omp_wait_policy", std::getenv("OMP_WAIT_POLICY") ? std::getenv("OMP_WAIT_POLICY") : ""},
                                  {"time_step", r.time_step},
                                  {"settle", phase(r.settle)},
                                  {"bed", phase(r.bed)},
                                  {"settled_at", r.settled_at},
                                  {"bed_height", r.bed_height},
                                  {"peak_rss_bytes", r.peak_rss_bytes},
                                  {"baseline_rss_bytes", r.baseline_rss_bytes},
                                  {"state_fnv1a", [&] {
                                     char hex[17];
                                     std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(r.state_hash));
                                     return std::string(hex);
                                   }()},
                                  {"peak_rss_bytes_per_particle",
                                   static_cast<double>(r.peak_rss_bytes - r.baseline_rss_bytes) /
                                       static_cast<double>(r.particles)}}
                       .dump(2)
                << '\n';
      return;
    }
    if (r.clumps.empty())
      std::printf("calbench dem bench: %zu spheres, %d thread(s), dt = %.3g s\n", r.particles, r.threads, r.time_step);
    else
      std::printf("calbench dem bench: %zu %s stalks of %zu contact spheres (%zu moved every step at the end), "
                  "%d thread(s), dt = %.3g s\n",
                  r.particles, r.clumps.c_str(), r.spheres, r.active_constituents, r.threads, r.time_step);
    auto line = [&](const char* name, const dem_bench::PhaseResult& p) {
      std::printf("  %s %zu steps in %.2f s (cpu %.2f s) = %.3g body-steps/s, %.3g sphere-steps/s, %.3g contact "
                  "updates/s (%zu neighbour builds, Z = %.2f)\n",
                  name, p.steps, p.wall_seconds, p.cpu_seconds, p.particle_steps_per_s, p.sphere_steps_per_s,
                  p.contact_updates_per_s, p.neighbour_builds, p.coordination_number);
    };
    line("settle:", r.settle);
    line("bed:   ", r.bed);
    std::printf("  bed at rest after %.3f s simulated, height %.1f mm; peak RSS %.1f MB, of which the program "
                "%.1f MB: %.0f bytes/particle\n",
                r.settled_at, 1e3 * r.bed_height, r.peak_rss_bytes / 1e6, r.baseline_rss_bytes / 1e6,
                static_cast<double>(r.peak_rss_bytes - r.baseline_rss_bytes) / static_cast<double>(r.particles));
  });
}

const CommandRegistration registration{60, add};

}  // namespace
}  // namespace calbench::cli
