#include "bench/dem_bench/benchmark.hpp"

#include <sys/resource.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "bench/io/files.hpp"
#include "bench/particle/stalk_template.hpp"
#include "bench/lab/repose.hpp"
#include "dem/particle/stalk.hpp"
#include "dem/particles/insertion.hpp"
#include "dem/simulation.hpp"

namespace calbench::dem_bench {

using namespace calbench::dem;

namespace {

constexpr double radius = 2.5e-3, sphere_cylinder_radius = 0.05, clump_cylinder_radius = 0.1;

// Insertion height for bounding spheres of radius `r` (mean volume factor `volume_factor`) at a
// loose random packing of 0.25 (random sequential insertion jams near 0.38).
double insertion_height(std::size_t n, double r, double cylinder_radius, double volume_factor = 1.0) {
  const double solid = static_cast<double>(n) * 4.0 / 3.0 * M_PI * r * r * r * volume_factor;
  return solid / 0.25 / (M_PI * (cylinder_radius - r) * (cylinder_radius - r)) + 2 * r;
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

  const bool clumped = !options.clumps.empty();
  const double cylinder_radius = clumped ? clump_cylinder_radius : sphere_cylinder_radius;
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
  region.cylinder_radius = cylinder_radius;
  if (!clumped) {
    region.hi = Vec3(0, 0, insertion_height(options.particles, radius, cylinder_radius));
    const auto placed =
        particles::random_placements(region, {radius, 1.0, 1.0}, options.particles, options.seed, {}, {}, 1000);
    if (placed.size() != options.particles)
      throw std::invalid_argument("benchmark: could place only " + std::to_string(placed.size()) + " of " +
                                  std::to_string(options.particles) + " spheres");
    for (const auto& p : placed) sim.add_sphere(p.position, p.radius, 0);
  } else {
    const auto stalk = calbench::particle::load_stalk_template("particles/cotton_stalk.toml");
    std::vector<std::string> names;
    for (const auto& l : stalk.levels) names.push_back(l.name);
    if (std::find(names.begin(), names.end(), options.clumps) == names.end()) {
      std::string known;
      for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
      throw std::invalid_argument("--clumps " + options.clumps + ": not a level of particles/cotton_stalk.toml (" +
                                  known + ")");
    }
    const auto unit = dem::particle::build_stalk(stalk, stalk.level(options.clumps));
    double smallest = INFINITY, bounding = 0.0;
    for (std::size_t k = 0; k < unit.shape.radii.size(); ++k) {
      smallest = std::min(smallest, unit.shape.radii[k]);
      bounding = std::max(bounding, (unit.shape.centres[k] - unit.mass.centre).norm() + unit.shape.radii[k]);
    }
    // The repose test's contact spheres (its default margin), scaled below with the stalk.
    const auto contact = lab::repose::contact_spheres(unit.shape, lab::repose::Setup{}.buried_margin);
    dem::particle::StalkParticle contact_unit = unit;
    contact_unit.shape = contact;
    const auto law = stalk.size_law;
    // Mean of s^3 for s uniform in [a, b]: (b^4 - a^4) / (4 (b - a)).
    const double a = law.min_factor, b = law.max_factor;
    const double volume_factor = b > a ? (b * b * b * b - a * a * a * a) / (4.0 * (b - a)) : a * a * a;
    region.hi = Vec3(0, 0, insertion_height(options.particles, bounding, cylinder_radius, volume_factor));
    const auto placed = particles::random_placements(region, {bounding, a, b}, options.particles, options.seed, {}, {},
                                                     1000);
    if (placed.size() != options.particles)
      throw std::invalid_argument("benchmark: could place only " + std::to_string(placed.size()) + " of " +
                                  std::to_string(options.particles) + " stalks");
    for (const auto& p : placed) {
      const auto body = dem::particle::scaled(contact_unit, p.scale);
      // Placements are of the bounding sphere around the centre of mass, which add_clump puts there.
      sim.add_clump(body.shape, body.mass, 0, p.position, p.orientation, Vec3::Zero(), Vec3::Zero());
    }
    sim.set_skin(0.5 * smallest * a);
  }
  sim.set_time_step(0.2 * sim.rayleigh_time());
  sim.compute_forces();

  auto timed = [&](std::size_t steps) {
    const std::size_t builds = sim.neighbour_list_builds();
    const auto start = std::chrono::steady_clock::now();
    const double cpu_start = cpu_seconds();
    sim.run(steps);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const double contacts = static_cast<double>(sim.pair_contact_count() + sim.wall_contact_count());
    return PhaseResult{steps,
                       seconds,
                       cpu_seconds() - cpu_start,
                       static_cast<double>(steps * options.particles) / seconds,
                       static_cast<double>(steps * sim.spheres().size()) / seconds,
                       contacts * static_cast<double>(steps) / seconds,
                       sim.neighbour_list_builds() - builds,
                       sim.coordination_number()};
  };

  BenchmarkResult result{};
  result.particles = options.particles;
  result.spheres = sim.spheres().size();
  result.clumps = options.clumps;
  result.threads = options.threads;
  result.time_step = sim.time_step();
  const bool replay = !options.checkpoint.empty() && std::filesystem::exists(options.checkpoint);
  if (replay) {
    const std::string bytes = io::read_file(options.checkpoint);
    sim.load_state(std::vector<std::uint8_t>(bytes.begin(), bytes.end()));
    if (sim.spheres().size() != result.spheres)
      throw std::invalid_argument("--checkpoint " + options.checkpoint + ": holds " +
                                  std::to_string(sim.spheres().size()) + " spheres, expected " +
                                  std::to_string(result.spheres) + " (--n, --clumps)");
    result.settle = PhaseResult{0, 0.0, 0.0, 0.0, 0.0, 0.0, 0, 0.0};
  } else {
    result.settle = timed(options.steps);
  }

  double total_mass = 0.0;
  if (clumped)
    for (double m : sim.clumps().mass) total_mass += m;
  else
    for (double m : sim.spheres().mass) total_mass += m;
  // Untimed: until the bed is at rest (mean speed below 1 mm/s) or the given settling time.
  const std::size_t chunk = 1000;
  const double fall_time = std::sqrt(2.0 * region.hi.z() / 9.81);
  while (!replay) {
    sim.run(chunk);
    if (options.settle_time > 0) {
      if (sim.time() >= options.settle_time) break;
      continue;
    }
    const double mean_speed_sq = 2.0 * sim.translational_kinetic_energy() / total_mass;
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
    result.bed_height = std::max(result.bed_height, sim.spheres().position[i].z() + sim.spheres().radius[i]);
  result.bed = timed(options.steps);
  result.active_constituents = sim.active_member_count();
  result.peak_rss_bytes = peak_rss_bytes();  // before the state's copy below
  result.baseline_rss_bytes = baseline_rss;
  result.state_hash = 0xcbf29ce484222325ULL;
  for (const std::uint8_t byte : sim.save_state()) result.state_hash = (result.state_hash ^ byte) * 0x100000001b3ULL;
  return result;
}

}  // namespace calbench::dem_bench
