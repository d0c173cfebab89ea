#include "bench/dem_bench/benchmark.hpp"

#include <sys/resource.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "bench/io/files.hpp"
#include "dem/particles/insertion.hpp"
#include "dem/simulation.hpp"

namespace calbench::dem_bench {

using namespace calbench::dem;

namespace {

constexpr double radius = 2.5e-3, cylinder_radius = 0.05;

// Insertion height for a loose random packing of 0.25 (random sequential insertion jams near 0.38).
double insertion_height(std::size_t n) {
  const double solid = static_cast<double>(n) * 4.0 / 3.0 * M_PI * radius * radius * radius;
  return solid / 0.25 / (M_PI * (cylinder_radius - radius) * (cylinder_radius - radius)) + 2 * radius;
}

}  // namespace

double cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

std::size_t peak_rss_bytes() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<std::size_t>(usage.ru_maxrss) * 1024;  // Linux reports kilobytes
}

BenchmarkResult run_benchmark(const BenchmarkOptions& options) {
  if (options.particles < 10) throw std::invalid_argument("--n " + std::to_string(options.particles) + ": expected at least 10");
  if (options.threads < 1) throw std::invalid_argument("--threads " + std::to_string(options.threads) + ": expected at least 1");
  if (options.steps < 1) throw std::invalid_argument("--steps 0: expected at least 1");

  const std::size_t baseline_rss = peak_rss_bytes();
  material::PairTable table;
  table.add_material({"stalk", 326.0, 1e7, 0.35});
  material::PairParameters pair;
  pair.restitution = 0.45;
  pair.sliding_friction = 0.47;
  pair.rolling_friction = 0.16;
  table.set_pair("stalk", "stalk", pair);
  Simulation sim(table, contact::ContactLaw{});
  sim.set_threads(options.threads);
  sim.set_skin(0.5 * radius);  // as in the LIGGGHTS input: neighbor 0.00125 bin
  sim.set_spatial_sorting(true);

  walls::Wall floor;
  floor.shape = walls::Plane{};
  sim.add_wall(floor);
  walls::Wall wall;
  walls::Cylinder cylinder;
  cylinder.radius = cylinder_radius;
  cylinder.axial_min = 0.0;
  wall.shape = cylinder;
  sim.add_wall(wall);

  particles::InsertionRegion region;
  region.lo = Vec3(0, 0, 0);
  region.hi = Vec3(0, 0, insertion_height(options.particles));
  region.cylinder_radius = cylinder_radius;
  const auto placed = particles::random_placements(region, {radius, 1.0, 1.0}, options.particles, options.seed, {}, {}, 1000);
  if (placed.size() != options.particles)
    throw std::invalid_argument("benchmark: could place only " + std::to_string(placed.size()) + " of " +
                                std::to_string(options.particles) + " spheres");
  for (const auto& p : placed) sim.add_sphere(p.position, p.radius, 0);
  sim.set_time_step(0.2 * sim.rayleigh_time());
  sim.compute_forces();

  auto timed = [&](std::size_t steps) {
    const std::size_t builds = sim.neighbour_list_builds();
    const auto start = std::chrono::steady_clock::now();
    const double cpu_start = cpu_seconds();
    sim.run(steps);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return PhaseResult{steps, seconds, cpu_seconds() - cpu_start, static_cast<double>(steps * options.particles) / seconds,
                       sim.neighbour_list_builds() - builds, sim.coordination_number()};
  };

  BenchmarkResult result{};
  result.particles = options.particles;
  result.threads = options.threads;
  result.time_step = sim.time_step();
  const bool replay = !options.checkpoint.empty() && std::filesystem::exists(options.checkpoint);
  if (replay) {
    const std::string bytes = io::read_file(options.checkpoint);
    sim.load_state(std::vector<std::uint8_t>(bytes.begin(), bytes.end()));
    if (sim.spheres().size() != options.particles)
      throw std::invalid_argument("--checkpoint " + options.checkpoint + ": holds " +
                                  std::to_string(sim.spheres().size()) + " spheres, expected --n " +
                                  std::to_string(options.particles));
    result.settle = PhaseResult{0, 0.0, 0.0, 0.0, 0, 0.0};
  } else {
    result.settle = timed(options.steps);
  }

  // Untimed: until the bed is at rest (mean speed below 1 mm/s) or the given settling time.
  const std::size_t chunk = 1000;
  const double fall_time = std::sqrt(2.0 * region.hi.z() / 9.81);
  while (!replay) {
    sim.run(chunk);
    if (options.settle_time > 0) {
      if (sim.time() >= options.settle_time) break;
      continue;
    }
    const double mean_speed_sq = 2.0 * sim.translational_kinetic_energy() /
                                 (static_cast<double>(options.particles) * sim.spheres().mass[0]);
    if (sim.time() > fall_time && mean_speed_sq < 1e-6) break;
    if (sim.time() > 10.0 * fall_time + 2.0) break;
  }
  if (!replay && !options.checkpoint.empty()) {
    const auto state = sim.save_state();
    io::write_file_atomically(options.checkpoint, std::string(state.begin(), state.end()));
  }
  result.settled_at = sim.time();
  result.bed_height = 0.0;
  for (std::size_t i = 0; i < sim.spheres().size(); ++i)
    result.bed_height = std::max(result.bed_height, sim.spheres().position[i].z() + radius);
  result.bed = timed(options.steps);
  result.peak_rss_bytes = peak_rss_bytes();  // before the state's copy below
  result.baseline_rss_bytes = baseline_rss;
  result.state_hash = 0xcbf29ce484222325ULL;
  for (const std::uint8_t byte : sim.save_state()) result.state_hash = (result.state_hash ^ byte) * 0x100000001b3ULL;
  return result;
}

}  // namespace calbench::dem_bench
