#pragma once
// The DEM speed benchmark, run side by side with LIGGGHTS (bench/dem_bench/liggghts/):
// N monodisperse spheres (r = 2.5 mm, rho = 326 kg/m^3, E = 1e7 Pa, nu = 0.35, e = 0.45,
// mu_s = 0.47, mu_r = 0.16 CDT) inserted at random in a 100 mm cylinder and settling under
// gravity at 20% of the Rayleigh time. Two timed phases: `steps` steps of raining-in and settling
// from the moment of insertion, and `steps` steps on the settled bed (the dense regime of a pile).
// With `clumps` = a level of the cotton-stalk template (data/particles/cotton_stalk.toml: coarse,
// medium, paper) the bodies are N rigid stalks of that level instead, at the template's size law
// and random orientations, in a 200 mm cylinder, with the spheres buried in a stalk left out of
// the contacts as in the repose test; the same two phases.
#include <cstdint>
#include <string>

namespace calbench::dem_bench {

struct BenchmarkOptions {
  std::size_t particles = 5000;  ///< bodies: spheres, or stalks with `clumps`
  std::string clumps;            ///< "" spheres; else a stalk level name
  int threads = 1;
  std::size_t steps = 5000;       ///< per timed phase
  double settle_time = 0.0;       ///< [s] untimed settling between the phases; 0: until at rest
  std::uint64_t seed = 1;
  /// For profiling the bed phase alone: when this file exists, the settled state is loaded from it
  /// (Simulation::load_state) and only the bed phase runs (settle is reported with 0 steps);
  /// otherwise the run goes as usual and saves the state at the start of the bed phase there.
  /// The same bed then replays exactly, under callgrind or perf, on any thread count. Empty: none.
  std::string checkpoint;
};

struct PhaseResult {
  std::size_t steps;
  double wall_seconds;
  double cpu_seconds;           ///< process CPU time (all threads): shows how much the machine's load took away
  double particle_steps_per_s;  ///< bodies x steps / wall time
  double sphere_steps_per_s;    ///< contact spheres x steps / wall time (= the above for spheres)
  double contact_updates_per_s; ///< (pair + wall contacts at the phase's end) x steps / wall time
  std::size_t neighbour_builds;
  double coordination_number;  ///< at the end of the phase
};

struct BenchmarkResult {
  std::size_t particles;
  std::size_t spheres;       ///< contact spheres (= particles for spheres)
  std::size_t active_constituents;  ///< clump spheres moved every step at the end (near a neighbour or wall)
  std::string clumps;
  int threads;
  double time_step;          ///< [s]
  PhaseResult settle, bed;
  double settled_at;         ///< [s] simulated time when the bed phase started
  double bed_height;         ///< [m] highest sphere top at the start of the bed phase
  std::size_t peak_rss_bytes;
  std::size_t baseline_rss_bytes;  ///< peak RSS before the simulation was built (the program itself)
  /// FNV-1a hash of Simulation::save_state() after the bed phase: two builds or thread counts
  /// that agree here ran the same numbers bit for bit (an optimisation check, not a physics one).
  std::uint64_t state_hash;
};

/// Runs the benchmark case. Throws std::invalid_argument for a bad option (naming it).
BenchmarkResult run_benchmark(const BenchmarkOptions& options);

/// Peak resident set size of this process so far [bytes] (getrusage).
std::size_t peak_rss_bytes();

}  // namespace calbench::dem_bench
