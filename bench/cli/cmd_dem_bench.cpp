// `calbench dem bench`: the DEM speed benchmark case (bench/dem_bench/), printing
// particle-steps per second of its two timed phases from one run.
#include <cstdio>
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
  bench->add_option("--n", options.particles, "Number of spheres (r = 2.5 mm)")->capture_default_str();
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
                            {"steps", p.steps},
                            {"wall_seconds", p.wall_seconds},
                            {"cpu_seconds", p.cpu_seconds},
                            {"neighbour_builds", p.neighbour_builds},
                            {"coordination_number", p.coordination_number}};
    };
    if (json) {
      std::cout << nlohmann::json{{"particles", r.particles},
                                  {"threads", r.threads},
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
    std::printf("calbench dem bench: %zu spheres, %d thread(s), dt = %.3g s\n", r.particles, r.threads, r.time_step);
    std::printf("  settle: %zu steps in %.2f s (cpu %.2f s) = %.3g particle-steps/s (%zu neighbour builds)\n",
                r.settle.steps, r.settle.wall_seconds, r.settle.cpu_seconds, r.settle.particle_steps_per_s,
                r.settle.neighbour_builds);
    std::printf("  bed:    %zu steps in %.2f s (cpu %.2f s) = %.3g particle-steps/s (%zu neighbour builds, Z = %.2f)\n",
                r.bed.steps, r.bed.wall_seconds, r.bed.cpu_seconds, r.bed.particle_steps_per_s,
                r.bed.neighbour_builds, r.bed.coordination_number);
    std::printf("  bed at rest after %.3f s simulated, height %.1f mm; peak RSS %.1f MB, of which the program "
                "%.1f MB: %.0f bytes/particle\n",
                r.settled_at, 1e3 * r.bed_height, r.peak_rss_bytes / 1e6, r.baseline_rss_bytes / 1e6,
                static_cast<double>(r.peak_rss_bytes - r.baseline_rss_bytes) / static_cast<double>(r.particles));
  });
}

const CommandRegistration registration{60, add};

}  // namespace
}  // namespace calbench::cli
