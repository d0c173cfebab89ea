#include "bench/scenario/scenario.hpp"

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "bench/config/strict_toml.hpp"
#include "bench/io/stl.hpp"
#include "dem/integrate/time_step.hpp"
#include "dem/particles/insertion.hpp"

namespace calbench::scenario {
namespace {

using config::Table;
using dem::Vec3;

Vec3 vector3(const Table& t, const std::string& key) {
  const auto v = t.numbers(key);
  if (v.size() != 3)
    throw std::invalid_argument(t.where(key) + ": key '" + t.path() + "." + key + "': expected 3 numbers [x, y, z], got " +
                                std::to_string(v.size()));
  return {v[0], v[1], v[2]};
}

Vec3 vector3(const Table& t, const std::string& key, const Vec3& fallback) {
  return t.contains(key) ? vector3(t, key) : fallback;
}

Vec3 unit(const Table& t, const std::string& key, const Vec3& fallback) {
  const Vec3 v = vector3(t, key, fallback);
  if (v.norm() == 0.0) throw std::invalid_argument(t.where(key) + ": key '" + t.path() + "." + key + "': must not be zero");
  return v.normalized();
}

dem::walls::Motion motion(const Table& wall) {
  dem::walls::Motion m;
  auto t = wall.optional_table("motion");
  if (!t) return m;
  m.velocity = vector3(*t, "velocity", Vec3::Zero());
  m.angular_velocity = vector3(*t, "angular_velocity", Vec3::Zero());
  m.rotation_centre = vector3(*t, "rotation_centre", Vec3::Zero());
  m.start_time = t->number_in("start_time", 0.0, 1e9, 0.0);
  m.end_time = t->number_in("end_time", m.start_time, INFINITY, INFINITY);
  return m;
}

dem::walls::Wall wall(const Table& t, const dem::material::PairTable& table, const std::string& base_folder) {
  dem::walls::Wall w;
  const std::string type = t.choice("type", {"plane", "cylinder", "mesh"}, "plane");
  const std::string material = t.string("material");
  if (!table.find(material)) throw std::invalid_argument(t.where("material") + ": key '" + t.path() + ".material': unknown material '" + material + "'");
  w.material = *table.find(material);
  if (type == "plane") {
    dem::walls::Plane p;
    p.point = vector3(t, "point", Vec3::Zero());
    p.normal = unit(t, "normal", Vec3::UnitZ());
    const Vec3 helper = std::abs(p.normal.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
    p.u = unit(t, "u", (helper - p.normal * p.normal.dot(helper)).normalized());
    p.half_length_u = t.number_in("half_length_u", 0.0, INFINITY, INFINITY);
    p.half_length_v = t.number_in("half_length_v", 0.0, INFINITY, INFINITY);
    w.shape = p;
  } else if (type == "cylinder") {
    dem::walls::Cylinder c;
    c.axis_point = vector3(t, "axis_point", Vec3::Zero());
    c.axis = unit(t, "axis", Vec3::UnitZ());
    c.radius = t.number_in("radius", 1e-6, 1e3);
    c.axial_min = t.number("axial_min", -INFINITY);
    c.axial_max = t.number("axial_max", INFINITY);
    c.particles_inside = t.boolean("inside", true);
    w.shape = c;
  } else {
    std::string file = t.string("file");
    if (!file.empty() && file[0] != '/') file = base_folder + file;
    w.shape = io::read_stl(file, t.number_in("scale", 1e-9, 1e9, 1.0));
  }
  w.motion = motion(t);
  return w;
}

std::string folder_of(const std::string& source) {
  const auto slash = source.find_last_of('/');
  return slash == std::string::npos ? std::string() : source.substr(0, slash + 1);
}

}  // namespace

Scenario parse(const std::string& text, const std::string& source) {
  const auto document = config::Document::parse(text, source);
  const Table root = document.root();
  std::ostringstream description;

  dem::material::PairTable table;
  for (const Table& m : root.tables("material")) {
    dem::material::Material material{m.string("name"), 0, 0, 0};
    const auto& specs = dem::material::Material::parameters;
    material.density = m.number_in("density", specs[0].minimum, specs[0].maximum);
    material.youngs_modulus = m.number_in("youngs_modulus", specs[1].minimum, specs[1].maximum);
    material.poisson_ratio = m.number_in("poisson_ratio", specs[2].minimum, specs[2].maximum);
    if (table.find(material.name)) throw std::invalid_argument(m.where("name") + ": material '" + material.name + "' is defined twice");
    table.add_material(material);
    description << "material " << material.name << ": density " << material.density << " kg/m^3, E "
                << material.youngs_modulus << " Pa, nu " << material.poisson_ratio << '\n';
  }
  for (const Table& p : root.tables("pair")) {
    const auto names = p.strings("materials");
    if (names.size() != 2) throw std::invalid_argument(p.where("materials") + ": key '" + p.path() + ".materials': expected two material names");
    for (const auto& n : names)
      if (!table.find(n)) throw std::invalid_argument(p.where("materials") + ": key '" + p.path() + ".materials': unknown material '" + n + "'");
    dem::material::PairParameters pair;
    const auto& specs = dem::material::PairParameters::parameters;
    pair.restitution = p.number_in("restitution", specs[0].minimum, specs[0].maximum);
    pair.sliding_friction = p.number_in("sliding_friction", specs[1].minimum, specs[1].maximum);
    pair.rolling_friction = p.number_in("rolling_friction", specs[2].minimum, specs[2].maximum, 0.0);
    pair.cohesion_energy_density = p.number_in("cohesion_energy_density", specs[3].minimum, specs[3].maximum, 0.0);
    pair.surface_energy = p.number_in("surface_energy", specs[4].minimum, specs[4].maximum, 0.0);
    table.set_pair(names[0], names[1], pair);
    description << "pair " << names[0] << "-" << names[1] << ": e " << pair.restitution << ", mu_s "
                << pair.sliding_friction << ", mu_r " << pair.rolling_friction << '\n';
  }
  // EDEM's "reduced shear modulus": every modulus times this factor, for a larger time step.
  if (const auto sim_table = root.optional_table("simulation")) {
    const double scale = sim_table->number_in("modulus_scale", 1e-6, 1.0, 1.0);
    if (scale != 1.0) {
      table.scale_moduli(scale);
      description << "moduli scaled by " << scale << " (reduced-modulus time-scale knob)\n";
    }
  }
  try {
    table.finalise();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(root.where("pair") + ": " + e.what());
  }

  dem::contact::ContactLaw law;
  if (auto c = root.optional_table("contact")) {
    for (const auto& axis : dem::contact::axis_names()) {
      std::vector<std::string> names;
      for (const auto& m : dem::contact::models_of(axis)) names.push_back(m.name);
      const std::string fallback = axis == "normal" ? "hertz" : axis == "damping" ? "hertz_mindlin"
                                   : axis == "tangential" ? "mindlin" : axis == "rolling" ? "edem_standard" : "none";
      const std::string model = c->choice(axis, names, fallback);
      std::map<std::string, double> values;
      if (auto parameters = c->optional_table(axis + "_parameters"))
        for (const auto& key : parameters->keys()) values[key] = parameters->number(key);
      try {
        dem::contact::select_model(law, axis, model, values);
      } catch (const std::invalid_argument& e) {
        throw std::invalid_argument(c->where(axis + "_parameters") + ": " + e.what());
      }
    }
  }
  description << "contact: " << law.describe() << '\n';

  Scenario scenario;
  scenario.simulation = std::make_unique<dem::Simulation>(table, law);
  dem::Simulation& sim = *scenario.simulation;
  const Table simulation = root.table("simulation");
  scenario.duration = simulation.number_in("duration", 0.0, 1e6);
  sim.set_gravity(vector3(simulation, "gravity", Vec3(0, 0, -9.81)));
  sim.set_threads(static_cast<int>(simulation.integer("threads", 1)));
  if (simulation.contains("skin")) sim.set_skin(simulation.number_in("skin", 0.0, 1.0));
  sim.set_spatial_sorting(simulation.boolean("spatial_sorting", true));

  const std::string folder = folder_of(source);
  if (root.contains("wall"))
    for (const Table& w : root.tables("wall")) sim.add_wall(wall(w, table, folder));

  if (root.contains("insert")) {
    for (const Table& ins : root.tables("insert")) {
      const std::string material = ins.string("material");
      if (!table.find(material)) throw std::invalid_argument(ins.where("material") + ": key '" + ins.path() + ".material': unknown material '" + material + "'");
      const auto count = ins.integer("count");
      if (count < 1) throw std::invalid_argument(ins.where("count") + ": key '" + ins.path() + ".count': expected at least 1, got " + std::to_string(count));
      dem::particles::SizeDistribution sizes{ins.number_in("radius", 1e-7, 10.0), ins.number_in("min_scale", 1e-3, 1e3, 1.0), 0.0};
      sizes.max_scale = ins.number_in("max_scale", sizes.min_scale, 1e3, sizes.min_scale);
      const Table r = ins.table("region");
      dem::particles::InsertionRegion region;
      region.lo = vector3(r, "lo");
      region.hi = vector3(r, "hi");
      region.cylinder_radius = r.number_in("cylinder_radius", 0.0, 1e3, 0.0);
      region.axis_point = vector3(r, "axis_point", Vec3::Zero());
      const auto seed = static_cast<std::uint64_t>(ins.integer("seed", 1));
      std::vector<Vec3> existing = sim.spheres().position;
      std::vector<double> existing_radii = sim.spheres().radius;
      const auto placed = dem::particles::random_placements(region, sizes, static_cast<std::size_t>(count), seed,
                                                            existing, existing_radii);
      if (placed.size() < static_cast<std::size_t>(count))
        throw std::invalid_argument(ins.where("count") + ": key '" + ins.path() + ".count': only " +
                                    std::to_string(placed.size()) + " of " + std::to_string(count) +
                                    " spheres fit in the region without overlap");
      for (const auto& p : placed) sim.add_sphere(p.position, p.radius, *table.find(material));
      description << "insert " << count << " x " << material << " radius " << sizes.base_radius << " m scale ["
                  << sizes.min_scale << ", " << sizes.max_scale << "] seed " << seed << '\n';
    }
  }
  if (sim.spheres().size() == 0) throw std::invalid_argument(source + ": the scenario has no particles (add an [[insert]])");

  // Time step: a fraction of the Rayleigh time, or given; either way checked.
  scenario.rayleigh_time = sim.rayleigh_time();
  const double impact_speed = simulation.number_in("impact_speed", 1e-6, 1e3, 2.0);
  // Shortest Hertz contact among the pairs that can occur: smallest spheres of each particle
  // material against each other particle material and against each wall material.
  double smallest = INFINITY, contact_time = INFINITY;
  std::vector<char> particle_material(table.material_count(), 0), wall_material(table.material_count(), 0);
  for (std::size_t i = 0; i < sim.spheres().size(); ++i) {
    smallest = std::min(smallest, sim.spheres().radius[i]);
    particle_material[sim.spheres().material[i]] = 1;
  }
  for (const auto& w : sim.walls()) wall_material[w.material] = 1;
  for (int a = 0; a < table.material_count(); ++a) {
    if (!particle_material[a]) continue;
    const double mass = table.material(a).density * 4.0 / 3.0 * M_PI * smallest * smallest * smallest;
    for (int b = 0; b < table.material_count(); ++b) {
      const double e_star = table.pair(a, b).effective_youngs_modulus;
      if (particle_material[b]) {
        const double mass_b = table.material(b).density * 4.0 / 3.0 * M_PI * smallest * smallest * smallest;
        contact_time = std::min(contact_time, dem::integrate::hertz_contact_time(mass * mass_b / (mass + mass_b),
                                                                                   smallest / 2, e_star, impact_speed));
      }
      if (wall_material[b])
        contact_time = std::min(contact_time, dem::integrate::hertz_contact_time(mass, smallest, e_star, impact_speed));
    }
  }
  scenario.hertz_contact_time = contact_time;
  std::string step_key = "time_step_fraction";
  double dt = 0.0;
  if (simulation.contains("time_step")) {
    step_key = "time_step";
    dt = simulation.number_in("time_step", 0.0, 1.0);
  } else {
    dt = simulation.number_in("time_step_fraction", 1e-6, 10.0, 0.2) * scenario.rayleigh_time;
  }
  const auto check = dem::integrate::check_time_step(dt, scenario.rayleigh_time, contact_time);
  if (!check.stable) throw std::invalid_argument(simulation.where(step_key) + ": key 'simulation." + step_key + "': " + check.reason);
  sim.set_time_step(dt);
  description << "time step " << dt << " s = " << 100 * check.rayleigh_fraction << "% of Rayleigh "
              << scenario.rayleigh_time << " s; Hertz contact at " << impact_speed << " m/s lasts "
              << check.steps_per_contact << " steps\n";

  if (auto d = root.optional_table("delete")) scenario.delete_outside = dem::Box{vector3(*d, "lo"), vector3(*d, "hi")};
  const Table output = root.optional_table("output").value_or(root);
  if (root.contains("output")) {
    scenario.output_interval = output.number_in("interval", dt, 1e6, std::max(dt, scenario.duration / 100));
    scenario.vtk = output.boolean("vtk", true);
  } else {
    scenario.output_interval = std::max(dt, scenario.duration / 100);
    scenario.vtk = true;
  }
  root.finish_all();
  scenario.description = description.str();
  return scenario;
}

Scenario load(const std::string& path) {
  std::ifstream file(path);
  if (!file) throw std::invalid_argument(path + ": cannot open the scenario file");
  std::ostringstream text;
  text << file.rdbuf();
  return parse(text.str(), path);
}

}  // namespace calbench::scenario
