#include "bench/lab/density.hpp"
#include "bench/lab/size_delivery.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <sstream>
#include <stdexcept>

#include "bench/lab/lab_test.hpp"
#include "bench/paper/paper_data.hpp"
#include "dem/particles/insertion.hpp"

namespace calbench::lab::density {

using dem::Vec3;
using dem::clump::ClumpShape;

namespace {

constexpr double gravity = 9.81;  // [m/s^2] the simulation's g

// Spheres bucketed on a regular grid (each sphere listed in every bucket its bounding box
// touches), so a point asks only the spheres of its own bucket.
class SphereGrid {
 public:
  explicit SphereGrid(const ClumpShape& shape) : shape_(shape) {
    double largest = 0.0;
    lo_ = Vec3::Constant(std::numeric_limits<double>::infinity());
    Vec3 hi = -lo_;
    for (std::size_t k = 0; k < shape.radii.size(); ++k) {
      largest = std::max(largest, shape.radii[k]);
      lo_ = lo_.cwiseMin(shape.centres[k] - Vec3::Constant(shape.radii[k]));
      hi = hi.cwiseMax(shape.centres[k] + Vec3::Constant(shape.radii[k]));
    }
    bucket_ = std::max(largest, 1e-12);
    for (int a = 0; a < 3; ++a) n_[a] = static_cast<long>(std::floor((hi[a] - lo_[a]) / bucket_)) + 1;
    buckets_.resize(static_cast<std::size_t>(n_[0] * n_[1] * n_[2]));
    for (std::size_t k = 0; k < shape.radii.size(); ++k) {
      long b0[3], b1[3];
      for (int a = 0; a < 3; ++a) {
        b0[a] = index(shape.centres[k][a] - shape.radii[k], a);
        b1[a] = index(shape.centres[k][a] + shape.radii[k], a);
      }
      for (long z = b0[2]; z <= b1[2]; ++z)
        for (long y = b0[1]; y <= b1[1]; ++y)
          for (long x = b0[0]; x <= b1[0]; ++x)
            buckets_[static_cast<std::size_t>((z * n_[1] + y) * n_[0] + x)].push_back(static_cast<std::uint32_t>(k));
    }
  }

  bool contains(const Vec3& p) const {
    long b[3];
    for (int a = 0; a < 3; ++a) {
      const double u = (p[a] - lo_[a]) / bucket_;
      if (u < 0 || u >= static_cast<double>(n_[a])) return false;
      b[a] = static_cast<long>(u);
    }
    for (auto k : buckets_[static_cast<std::size_t>((b[2] * n_[1] + b[1]) * n_[0] + b[0])]) {
      const double r = shape_.radii[k];
      if ((p - shape_.centres[k]).squaredNorm() < r * r) return true;
    }
    return false;
  }

 private:
  long index(double v, int a) const {
    return std::clamp(static_cast<long>(std::floor((v - lo_[a]) / bucket_)), 0L, n_[a] - 1);
  }
  const ClumpShape& shape_;
  Vec3 lo_;
  double bucket_;
  long n_[3];
  std::vector<std::vector<std::uint32_t>> buckets_;
};

}  // namespace

Immersion immersion_volume(const ClumpShape& shape, double cell, std::mt19937_64& rng) {
  if (shape.radii.empty() || !(cell > 0))
    throw std::invalid_argument("immersion: expected spheres and a positive cell size");
  const SphereGrid grid(shape);
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (std::size_t k = 0; k < shape.radii.size(); ++k) {
    lo = lo.cwiseMin(shape.centres[k] - Vec3::Constant(shape.radii[k]));
    hi = hi.cwiseMax(shape.centres[k] + Vec3::Constant(shape.radii[k]));
  }
  lo -= Vec3::Constant(2 * cell);  // a layer of liquid all round, connected
  long n[3];
  for (int a = 0; a < 3; ++a) n[a] = static_cast<long>(std::ceil((hi[a] + 2 * cell - lo[a]) / cell));
  const std::size_t total = static_cast<std::size_t>(n[0] * n[1] * n[2]);
  const auto at = [&](long x, long y, long z) { return static_cast<std::size_t>((z * n[1] + y) * n[0] + x); };

  enum : std::uint8_t { unknown = 0, solid = 1, liquid = 2 };
  std::vector<std::uint8_t> state(total, unknown);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::size_t solid_count = 0;
  for (long z = 0; z < n[2]; ++z)
    for (long y = 0; y < n[1]; ++y)
      for (long x = 0; x < n[0]; ++x) {
        const Vec3 p = lo + cell * Vec3(x + uniform(rng), y + uniform(rng), z + uniform(rng));
        if (grid.contains(p)) {
          state[at(x, y, z)] = solid;
          ++solid_count;
        }
      }
  // Flood from the outer layer through the cells that are not solid.
  std::vector<std::size_t> queue;
  for (long z = 0; z < n[2]; ++z)
    for (long y = 0; y < n[1]; ++y)
      for (long x = 0; x < n[0]; ++x)
        if ((x == 0 || y == 0 || z == 0 || x == n[0] - 1 || y == n[1] - 1 || z == n[2] - 1) &&
            state[at(x, y, z)] == unknown) {
          state[at(x, y, z)] = liquid;
          queue.push_back(at(x, y, z));
        }
  const long stride[3] = {1, n[0], n[0] * n[1]};
  while (!queue.empty()) {
    const std::size_t c = queue.back();
    queue.pop_back();
    const long coordinate[3] = {static_cast<long>(c) % n[0], (static_cast<long>(c) / n[0]) % n[1],
                                static_cast<long>(c) / (n[0] * n[1])};
    for (int a = 0; a < 3; ++a)
      for (int side : {-1, 1}) {
        const long m = coordinate[a] + side;
        if (m < 0 || m >= n[a]) continue;
        const std::size_t neighbour = c + static_cast<std::size_t>(side * stride[a]);
        if (state[neighbour] == unknown) {
          state[neighbour] = liquid;
          queue.push_back(neighbour);
        }
      }
  }
  std::size_t displaced_count = 0;
  for (auto s : state) displaced_count += s != liquid;
  // Cells next to a cell of the other kind: where the surface may cut.
  std::vector<std::uint8_t> solid_edge(total, 0), displaced_edge(total, 0);
  for (long z = 0; z < n[2]; ++z)
    for (long y = 0; y < n[1]; ++y)
      for (long x = 0; x < n[0]; ++x) {
        const std::size_t c = at(x, y, z);
        const long coordinate[3] = {x, y, z};
        for (int a = 0; a < 3; ++a) {
          if (coordinate[a] + 1 >= n[a]) continue;
          const std::size_t d = c + static_cast<std::size_t>(stride[a]);
          if ((state[c] == solid) != (state[d] == solid)) solid_edge[c] = solid_edge[d] = 1;
          if ((state[c] == liquid) != (state[d] == liquid)) displaced_edge[c] = displaced_edge[d] = 1;
        }
      }
  std::size_t solid_boundary = 0, displaced_boundary = 0;
  for (std::size_t c = 0; c < total; ++c) {
    solid_boundary += solid_edge[c];
    displaced_boundary += displaced_edge[c];
  }
  const double v = cell * cell * cell;
  Immersion out;
  out.cell = cell;
  out.cells = total;
  out.solid = v * static_cast<double>(solid_count);
  out.displaced = v * static_cast<double>(displaced_count);
  out.solid_error = v * std::sqrt(static_cast<double>(solid_boundary) / 4.0);
  out.displaced_error = v * std::sqrt(static_cast<double>(displaced_boundary) / 4.0);
  return out;
}

double union_volume_in_cylinder(const ClumpShape& shape, double radius, double height, double cell,
                                std::mt19937_64& rng) {
  if (shape.radii.empty()) return 0.0;
  const SphereGrid grid(shape);
  const long across = static_cast<long>(std::ceil(2 * radius / cell)), up = static_cast<long>(std::ceil(height / cell));
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::size_t count = 0;
  for (long z = 0; z < up; ++z)
    for (long y = 0; y < across; ++y)
      for (long x = 0; x < across; ++x) {
        const Vec3 p = Vec3(-radius, -radius, 0.0) + cell * Vec3(x + uniform(rng), y + uniform(rng), z + uniform(rng));
        if (p.z() < height && p.x() * p.x() + p.y() * p.y() < radius * radius && grid.contains(p)) ++count;
      }
  return cell * cell * cell * static_cast<double>(count);
}

Settings read_settings(const config::Table& root) {
  Settings s;
  s.setup = read_stalk_on_steel(root);
  s.samples = static_cast<int>(root.integer("samples"));
  if (s.samples < 1 || s.samples > 1000000)
    throw std::invalid_argument(root.where("samples") + ": key 'samples': expected 1 to 1000000 particles, got " +
                                std::to_string(s.samples));
  const auto immersion = root.table("immersion");
  s.cells_per_diameter = static_cast<int>(immersion.integer("cells_per_diameter"));
  if (s.cells_per_diameter < 8 || s.cells_per_diameter > 1000)
    throw std::invalid_argument(immersion.where("cells_per_diameter") +
                                ": key 'immersion.cells_per_diameter': expected 8 to 1000, got " +
                                std::to_string(s.cells_per_diameter));

  const auto bulk = root.table("bulk");
  s.bulk = bulk.boolean("enabled", true);
  s.bulk_level = bulk.string("level");
  try {
    s.setup.stalk.level(s.bulk_level);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(bulk.where("level") + ": key 'bulk.level': " + e.what());
  }
  s.pours = static_cast<int>(bulk.integer("pours"));
  if (s.pours < 1 || s.pours > 1000)
    throw std::invalid_argument(bulk.where("pours") + ": key 'bulk.pours': expected 1 to 1000, got " +
                                std::to_string(s.pours));
  s.container_diameter = 1e-3 * bulk.number_in("container_diameter_mm", 5.0, 1e4);
  s.container_height = 1e-3 * bulk.number_in("container_height_mm", 5.0, 1e4);
  s.fill_height = 1e-3 * bulk.number_in("fill_height_mm", 5.0, 1e5);
  if (s.fill_height <= s.container_height + 2 * s.setup.stalk.length)
    throw std::invalid_argument(bulk.where("fill_height_mm") +
                                ": key 'bulk.fill_height_mm': expected more than the container height plus two stalk "
                                "lengths (the stalks are inserted above the rim)");
  s.stalks = static_cast<int>(bulk.integer("stalks"));
  if (s.stalks < 1 || s.stalks > 1000000)
    throw std::invalid_argument(bulk.where("stalks") + ": key 'bulk.stalks': expected 1 to 1000000, got " +
                                std::to_string(s.stalks));
  const auto& optimum = paper::load_paper_data().optimum;  // section 3.2: e, mu_s, mu_r stalk-stalk
  s.stalk_stalk.restitution = bulk.number_in("stalk_stalk_restitution", 0.01, 1.0, optimum.at(0));
  s.stalk_stalk.sliding_friction = bulk.number_in("stalk_stalk_sliding_friction", 0.0, 10.0, optimum.at(1));
  s.stalk_stalk.rolling_friction = bulk.number_in("stalk_stalk_rolling_friction", 0.0, 1.0, optimum.at(2));
  s.settle_kinetic_ratio = bulk.number_in("settle_kinetic_ratio", 0.0, 1.0);
  s.min_time = bulk.number_in("min_time", 0.0, 100.0);
  s.max_time = bulk.number_in("max_time", 0.01, 1000.0);
  s.sample_cell = 1e-3 * bulk.number_in("sample_cell_mm", 0.01, 100.0);
  return s;
}

Particle immerse(const Settings& s, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  const auto p = s.setup.draw_particle(rng);
  Particle out;
  out.diameter_factor = p.diameter_factor;
  out.length_factor = p.length_factor;
  out.mass = p.mass.mass;
  out.volume = immersion_volume(p.shape, p.diameter / s.cells_per_diameter, rng);
  out.density = out.mass / out.volume.displaced;
  out.solid_density = out.mass / out.volume.solid;
  out.cylinder_volume = M_PI * 0.25 * p.diameter * p.diameter * p.length;
  out.envelope_density = out.mass / out.cylinder_volume;
  return out;
}

Pour pour(const Settings& s, std::uint64_t seed, int threads, const std::function<void(double)>& on_progress) {
  const auto& setup = s.setup;
  dem::material::PairTable table;
  table.add_material(setup.stalk_material);
  table.add_material(setup.steel);
  table.set_pair("stalk", "stalk", s.stalk_stalk);
  table.set_pair("stalk", "steel", setup.stalk_steel);
  table.set_pair("steel", "steel", setup.stalk_steel);  // no steel-steel contact occurs
  dem::Simulation sim(table, setup.law);
  sim.set_threads(threads);

  const double radius = 0.5 * s.container_diameter;
  dem::walls::Wall floor;
  floor.shape = dem::walls::Plane{};
  floor.material = 1;
  sim.add_wall(floor);
  // The container and, above its rim, a guide tube of the same bore up to the insertion zone, so
  // every stalk lands in the container (the rim is where the measure ends, not a wall's end).
  dem::walls::Cylinder tube;
  tube.radius = radius;
  tube.axial_min = 0.0;
  tube.axial_max = s.fill_height + setup.stalk.length;
  dem::walls::Wall wall;
  wall.shape = tube;
  wall.material = 1;
  sim.add_wall(wall);

  const auto& level = setup.stalk.level(s.bulk_level);
  const auto unit = s.bulk_level == setup.level.name ? setup.unit : dem::particle::build_stalk(setup.stalk, level);
  double bounding = 0.0;
  for (std::size_t k = 0; k < unit.shape.radii.size(); ++k)
    bounding = std::max(bounding, (unit.shape.centres[k] - unit.mass.centre).norm() + unit.shape.radii[k]);

  // A particle factory above the rim (EDEM's dynamic generation, section 2.4.2): a zone two stalk
  // lengths deep is filled with as many stalks as fit, they fall, the zone is filled again.
  dem::particles::InsertionRegion zone;
  zone.cylinder_radius = radius;
  zone.lo = Vec3(0, 0, s.fill_height - 2 * setup.stalk.length);
  zone.hi = Vec3(0, 0, s.fill_height);
  Pour out;
  // Sizes are drawn up front and inserted in that order, a stalk that does not fit waiting for
  // the next wave: a random insertion that gave up on a stalk would favour the small ones.
  std::mt19937_64 rng(seed);
  std::vector<double> pending;
  for (int k = 0; k < s.stalks; ++k)
    pending.push_back(setup.random_size ? dem::particle::draw_size(setup.stalk.size_law, rng).diameter : 1.0);
  std::vector<Vec3> positions;
  std::vector<double> bounding_radii;
  double smallest = std::numeric_limits<double>::infinity();
  for (double r : unit.shape.radii) smallest = std::min(smallest, r);
  smallest *= *std::min_element(pending.begin(), pending.end());
  double mean_mass = 0.0;
  const double chunk = 0.01;  // [s] between checks
  int empty_waves = 0;
  std::size_t next = 0;
  while (next < pending.size()) {
    positions.assign(sim.clumps().position.begin(), sim.clumps().position.end());
    const std::size_t before = next;
    while (next < pending.size()) {
      const double f = pending[next];
      const auto placed = dem::particles::random_placements(zone, {bounding, f, f}, 1, rng(), positions,
                                                            bounding_radii, 50);
      if (placed.empty()) break;
      // One factor for diameter and length: the template's default law (independent = false).
      const auto stalk = dem::particle::scaled(unit, f);
      sim.add_clump(stalk.shape, stalk.mass, 0, placed[0].position, placed[0].orientation, Vec3(0, 0, -1.0),
                    Vec3::Zero());
      positions.push_back(placed[0].position);
      bounding_radii.push_back(placed[0].radius);
      mean_mass += stalk.mass.mass;
      ++next;
    }
    empty_waves = next == before ? empty_waves + 1 : 0;
    if (empty_waves * chunk > 0.5) {  // 0.5 s without a place in the zone: the column reaches the factory
      if (next == 0)
        throw std::invalid_argument("bulk pour: no stalk fits in the insertion zone; raise bulk.fill_height_mm or "
                                    "widen bulk.container_diameter_mm");
      out.column_reached_factory = true;
      break;
    }
    if (out.time_step == 0.0 && sim.clumps().size() > 0) {
      // The smallest stalk may come in a later wave: the step is set for the smallest drawn.
      out.time_step = setup.time_step_fraction * sim.rayleigh_time() * smallest /
                      *std::min_element(sim.spheres().radius.begin(), sim.spheres().radius.end());
      sim.set_time_step(out.time_step);
    }
    sim.run(static_cast<std::size_t>(std::ceil(chunk / sim.time_step())));
    if (on_progress) on_progress(0.5 * static_cast<double>(next) / s.stalks);
  }
  out.inserted = next;
  out.size_factors.assign(pending.begin(), pending.begin() + static_cast<long>(next));
  mean_mass /= static_cast<double>(out.inserted);
  const double scale_energy = static_cast<double>(out.inserted) * mean_mass * gravity * setup.stalk.diameter;
  const double insertion_end = sim.time();
  for (;;) {
    sim.run(static_cast<std::size_t>(std::ceil(chunk / sim.time_step())));
    out.kinetic_ratio = sim.kinetic_energy() / scale_energy;
    const double settling = sim.time() - insertion_end;
    if (on_progress) on_progress(0.5 + 0.5 * std::min(1.0, settling / s.max_time));
    if ((settling >= s.min_time && out.kinetic_ratio < s.settle_kinetic_ratio) || settling >= s.max_time) break;
  }
  out.simulated_time = sim.time();

  ClumpShape all;
  const auto& spheres = sim.spheres();
  for (std::size_t i = 0; i < spheres.size(); ++i) {
    all.centres.push_back(spheres.position[i]);
    all.radii.push_back(spheres.radius[i]);
    out.fill_level = std::max(out.fill_level, spheres.position[i].z() + spheres.radius[i]);
  }
  std::mt19937_64 sampling(splitmix64(seed ^ 0xb01c));
  const double container = M_PI * radius * radius * s.container_height;
  out.mass_inside = setup.stalk_material.density *
                    union_volume_in_cylinder(all, radius, s.container_height, s.sample_cell, sampling);
  for (std::size_t c = 0; c < sim.clumps().size(); ++c)
    if (sim.clumps().position[c].z() <= s.container_height) {
      ++out.inside;
      out.mass_by_centres += sim.clumps().mass[c];
    }
  out.bulk_density = out.mass_inside / container;
  out.bulk_density_by_centres = out.mass_by_centres / container;
  out.solid_fraction = out.bulk_density / setup.stalk_material.density;
  return out;
}

namespace {

LabResult run(const config::Table& config, RunContext& ctx) {
  const auto s = read_settings(config);
  ctx.config_read();

  Progress progress("density", ctx.show_progress);
  LabResult r;
  r.quantity = "particle density (liquid immersion)";
  r.symbol = "rho";
  r.unit = "kg/m^3";
  r.equation = "rho = m / V_displaced (section 2.3.1, ASTM D854-10)";
  r.input = s.setup.stalk_material.density;
  r.has_input = true;
  r.inputs = s.setup.inputs();
  r.inputs["immersion"] = {{"samples", s.samples}, {"cells_per_diameter", s.cells_per_diameter}};

  std::ostringstream csv;
  csv << "particle,diameter_factor,length_factor,mass_kg,solid_volume_m3,solid_volume_se_m3,displaced_volume_m3,"
         "displaced_volume_se_m3,density_kg_per_m3,density_se_kg_per_m3,solid_density_kg_per_m3,cavity_fraction,"
         "cylinder_volume_m3,envelope_density_kg_per_m3\n";
  std::vector<double> solid_densities, cavity_fractions, relative_errors, envelope_densities;
  const double work = s.samples + (s.bulk ? 20.0 * s.pours : 0.0);  // a pour costs ~ 20 immersions of time
  for (int k = 0; k < s.samples; ++k) {
    const auto p = immerse(s, splitmix64(splitmix64(ctx.seed) + static_cast<std::uint64_t>(k)));
    const double se = p.density * p.volume.displaced_error / p.volume.displaced;
    const double cavity = (p.volume.displaced - p.volume.solid) / p.volume.displaced;
    csv << k + 1 << ',' << p.diameter_factor << ',' << p.length_factor << ',' << p.mass << ',' << p.volume.solid
        << ',' << p.volume.solid_error << ',' << p.volume.displaced << ',' << p.volume.displaced_error << ','
        << p.density << ',' << se << ',' << p.solid_density << ',' << cavity << ',' << p.cylinder_volume << ','
        << p.envelope_density << '\n';
    envelope_densities.push_back(p.envelope_density);
    r.samples.push_back(p.density);
    solid_densities.push_back(p.solid_density);
    cavity_fractions.push_back(cavity);
    relative_errors.push_back(p.volume.displaced_error / p.volume.displaced);
    progress.update((k + 1.0) / work, "particle " + std::to_string(k + 1));
  }
  ctx.write_artefact("density_particles.csv", csv.str());
  r.details["solid_density"] = summarise(solid_densities);
  r.details["closed_cavity_fraction"] = summarise(cavity_fractions);
  r.details["volume_relative_standard_error"] = summarise(relative_errors);
  r.details["envelope_density"] = summarise(envelope_densities);
  r.details["envelope_density"]["note"] =
      "m / (pi (d/2)^2 l): the clump's mass over the cylinder it stands for; below the input when the union of "
      "the spheres is smaller than the cylinder (the paper level's scalloped shell), so a simulated stalk "
      "weighs less than a real one of the same size";
  r.details["note"] =
      "V_displaced counts the cells liquid cannot reach (closed cavities between the spheres) with the solid; "
      "solid_density = m / V_solid checks the mass integration against the independent grid count";

  if (s.bulk) {
    std::ostringstream pours;
    pours << "pour,inserted,inside_by_centre,mass_inside_kg,bulk_density_kg_per_m3,bulk_density_by_centres_kg_per_m3,"
             "solid_fraction,fill_level_mm,kinetic_ratio,simulated_time_s,time_step_s\n";
    std::vector<double> bulk, by_centres, fractions, size_factors;
    nlohmann::json underfilled = nlohmann::json::array(), at_factory = nlohmann::json::array();
    for (int k = 0; k < s.pours; ++k) {
      const auto p = pour(s, splitmix64(splitmix64(ctx.seed ^ 0xb01c) + static_cast<std::uint64_t>(k)), ctx.threads,
                          [&](double f) {
                            progress.update((s.samples + 20.0 * (k + f)) / work, "pour " + std::to_string(k + 1));
                          });
      pours << k + 1 << ',' << p.inserted << ',' << p.inside << ',' << p.mass_inside << ',' << p.bulk_density << ','
            << p.bulk_density_by_centres << ',' << p.solid_fraction << ',' << 1e3 * p.fill_level << ','
            << p.kinetic_ratio << ',' << p.simulated_time << ',' << p.time_step << '\n';
      bulk.push_back(p.bulk_density);
      by_centres.push_back(p.bulk_density_by_centres);
      fractions.push_back(p.solid_fraction);
      if (p.fill_level < s.container_height) underfilled.push_back(k + 1);
      if (p.column_reached_factory) at_factory.push_back(k + 1);
      size_factors.insert(size_factors.end(), p.size_factors.begin(), p.size_factors.end());
    }
    ctx.write_artefact("density_pours.csv", pours.str());
    r.details["bulk_density"] = summarise(bulk);
    r.details["bulk_density"]["unit"] = "kg/m^3";
    r.details["bulk_density_by_centres"] = summarise(by_centres);
    r.details["bulk_solid_fraction"] = summarise(fractions);
    r.details["bulk_underfilled_pours"] = underfilled;
    // Pours whose insertion ended with stalks still waiting, the column standing up to the factory
    // (their `inserted` in density_pours.csv is below bulk.stalks); the container is overfilled all the same.
    r.details["bulk_pours_ended_at_factory"] = at_factory;
    // The factory's sizes against the declared law (2.2.2), pooled over the pours.
    const auto& law = s.setup.stalk.size_law;
    const auto delivered = s.setup.random_size ? size_delivery(size_factors, law.min_factor, law.max_factor)
                                             : size_delivery(size_factors, 1.0, 1.0);
    ctx.write_artefact("size_histogram.csv", size_delivery_csv(delivered));
    r.details["bulk_size_delivered"] = size_delivery_json(delivered, "size_histogram.csv");
    r.inputs["bulk"] = {{"level", s.bulk_level},
                        {"pours", s.pours},
                        {"stalks", s.stalks},
                        {"container_diameter_mm", 1e3 * s.container_diameter},
                        {"container_height_mm", 1e3 * s.container_height},
                        {"fill_height_mm", 1e3 * s.fill_height},
                        {"stalk_stalk",
                         {{"restitution", s.stalk_stalk.restitution},
                          {"sliding_friction", s.stalk_stalk.sliding_friction},
                          {"rolling_friction", s.stalk_stalk.rolling_friction}}}};
  }
  progress.finish();

  std::ostringstream gp;
  gp << "set datafile separator ','\n"
        "set title 'Particle density by immersion (section 2.3.1)'\n"
        "set xlabel 'size factor'\nset ylabel 'density [kg/m^3]'\nset key bottom right\nset grid\n"
        "plot 'density_particles.csv' using 2:9:10 with yerrorbars pt 7 title 'm / V displaced', "
        "'' using 2:11 with points pt 6 title 'm / V solid', "
        "'' using 2:14 with points pt 4 title 'm / V cylinder (envelope)', "
     << r.input << " with lines dt 2 lw 2 title 'input (Table 1)'\n";
  ctx.plot("density_particles.png", gp.str());
  return r;
}

}  // namespace

const LabTestRegistration registration{"density", "Particle density by immersion and bulk density of a pour (2.3.1)",
                                       "lab/density.toml", run};

}  // namespace calbench::lab::density
