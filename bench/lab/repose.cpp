#include "bench/lab/repose.hpp"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <limits>
#include <map>
#include <numeric>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string_view>

#include "bench/io/files.hpp"
#include "bench/lab/lab_test.hpp"
#include "bench/paper/paper_data.hpp"
#include "bench/particle/stalk_template.hpp"
#include "dem/clump/buried.hpp"
#include "dem/contact/contact_law.hpp"
#include "dem/integrate/time_step.hpp"
#include "dem/particles/insertion.hpp"
#include "calibration/table/data_table.hpp"
#include "dem/simulation.hpp"

namespace calbench::lab::repose {
namespace {

using dem::Quaternion;
using dem::Vec3;

int integer_in(const config::Table& t, const std::string& key, long long low, long long high) {
  const long long v = t.integer(key);
  if (v < low || v > high)
    throw std::invalid_argument(t.where(key) + ": key '" + (t.path().empty() ? key : t.path() + "." + key) +
                                "': expected an integer in [" + std::to_string(low) + ", " + std::to_string(high) +
                                "], got " + std::to_string(v));
  return static_cast<int>(v);
}

dem::material::PairParameters read_pair(const config::Table& t) {
  dem::material::PairParameters p;
  p.restitution = t.number_in("restitution", 1e-4, 1.0);
  p.sliding_friction = t.number_in("static_friction", 0.0, 10.0);
  p.rolling_friction = t.number_in("rolling_friction", 0.0, 1.0);
  return p;
}

/// A stalk of one size: shape and mass properties, and how far it reaches from its centre of mass.
struct StalkBody {
  dem::clump::ClumpShape shape;
  dem::clump::MassProperties mass;
  double bounding_radius;  ///< [m] from the centre of mass
  double half_length;      ///< [m] along the stalk axis (shape z), from the centre of mass
  double half_width;       ///< [m] across it
};

StalkBody describe(const dem::clump::ClumpShape& shape, const dem::clump::MassProperties& mass) {
  StalkBody b{shape, mass, 0.0, 0.0, 0.0};
  for (std::size_t k = 0; k < shape.radii.size(); ++k) {
    const Vec3 d = shape.centres[k] - mass.centre;
    b.bounding_radius = std::max(b.bounding_radius, d.norm() + shape.radii[k]);
    b.half_length = std::max(b.half_length, std::abs(d.z()) + shape.radii[k]);
    b.half_width = std::max(b.half_width, std::hypot(d.x(), d.y()) + shape.radii[k]);
  }
  return b;
}

/// Builds stalks of a level: once at full size, then scaled exactly (a uniform factor keeps the
/// sphere counts, build_stalk's own guarantee: lengths x s, volume and mass x s^3, inertia x s^5);
/// with independent diameter and length factors each stalk is built anew.
class StalkFactory {
 public:
  /// `buried_margin` >= 0: leave out the spheres buried deeper than this fraction of the stalk's
  /// smallest sphere radius (dem/clump/buried.hpp), keeping the whole union's mass properties;
  /// negative keeps every sphere.
  StalkFactory(const dem::particle::StalkTemplate& t, const std::string& level_name, double buried_margin)
      : template_(t), level_(t.level(level_name)), buried_margin_(buried_margin) {
    const auto p = dem::particle::build_stalk(template_, level_, 1.0, 1.0);
    full_spheres_ = p.shape.radii.size();
    smallest_radius_ = *std::min_element(p.shape.radii.begin(), p.shape.radii.end());
    unit_ = describe(contact_shape(p.shape), p.mass);
  }
  const StalkBody& unit() const { return unit_; }
  std::size_t full_spheres() const { return full_spheres_; }  ///< of the unit, buried ones included
  double smallest_radius() const { return smallest_radius_; }  ///< [m] of the unit, buried ones included
  StalkBody make(double diameter_factor, double length_factor) const {
    if (diameter_factor != length_factor) {
      const auto p = dem::particle::build_stalk(template_, level_, diameter_factor, length_factor);
      return describe(contact_shape(p.shape), p.mass);
    }
    const double s = diameter_factor;
    StalkBody b = unit_;
    for (auto& c : b.shape.centres) c *= s;
    for (auto& r : b.shape.radii) r *= s;
    b.mass.volume *= s * s * s;
    b.mass.mass *= s * s * s;
    b.mass.centre *= s;
    b.mass.inertia *= std::pow(s, 5);
    b.mass.principal_moments *= std::pow(s, 5);
    b.bounding_radius *= s;
    b.half_length *= s;
    b.half_width *= s;
    return b;
  }

 private:
  // The spheres that take part in contacts. A uniform scale scales the geometry and the margin
  // (a fraction of the smallest radius) alike, so the unit's buried set holds at every size.
  dem::clump::ClumpShape contact_shape(const dem::clump::ClumpShape& shape) const {
    return contact_spheres(shape, buried_margin_);
  }
  const dem::particle::StalkTemplate& template_;
  const dem::particle::Level& level_;
  double buried_margin_;
  std::size_t full_spheres_ = 0;
  double smallest_radius_ = 0.0;
  StalkBody unit_;
};

/// A lying stalk's footprint on the plate: a rectangle (centre, unit axis, half sizes).
struct Footprint {
  double x, y, ux, uy, a, b;
};

bool footprints_overlap(const Footprint& p, const Footprint& q) {
  const double dx = q.x - p.x, dy = q.y - p.y;
  if (dx * dx + dy * dy > std::pow(std::hypot(p.a, p.b) + std::hypot(q.a, q.b), 2)) return false;
  // Separating axes: the two rectangles' own axes.
  const std::array<std::array<double, 2>, 4> axes{{{p.ux, p.uy}, {-p.uy, p.ux}, {q.ux, q.uy}, {-q.uy, q.ux}}};
  for (const auto& n : axes) {
    auto reach = [&](const Footprint& f) {
      return f.a * std::abs(f.ux * n[0] + f.uy * n[1]) + f.b * std::abs(-f.uy * n[0] + f.ux * n[1]);
    };
    if (std::abs(dx * n[0] + dy * n[1]) > reach(p) + reach(q)) return false;
  }
  return true;
}

/// The cylinder while every stalk is inside it (filling, settling): the exact one-sided
/// cylinder, one contact test per sphere.
dem::walls::Wall cylinder_container(const Setup& s, int steel) {
  dem::walls::Cylinder cylinder;
  cylinder.radius = 0.5 * s.cylinder_diameter;
  cylinder.axial_min = 0.0;
  cylinder.axial_max = s.cylinder_height;
  cylinder.particles_inside = true;
  dem::walls::Wall wall;
  wall.shape = cylinder;
  wall.material = steel;
  wall.motion.velocity = Vec3(0, 0, s.lift_speed);
  wall.motion.start_time = dem::walls::infinite;  // set when settling ends
  return wall;
}

/// The cylinder while it is lifted: stalks are then on both sides of it, and the one-sided
/// container would pull those outside it in. "two_sided": the exact cylinder as a thin shell
/// (dem/walls Cylinder::two_sided), one contact test per sphere and no seam.
/// "mesh": two-sided triangle meshes (as the paper's imported Solidworks model). A sphere is tested
/// against every triangle of a mesh it is near, so the tube is split into `cylinder_sectors` meshes
/// of a few facets each; the price is that a sphere within ~sqrt(2 r overlap) (a fraction of a mm)
/// of a seam touches both neighbours, a ridge along each seam. Facets are tangent to the circle at
/// their middles.
std::vector<dem::walls::Wall> cylinder_tube(const Setup& s, int steel) {
  if (s.lifted_cylinder == "two_sided") {
    dem::walls::Wall wall = cylinder_container(s, steel);
    std::get<dem::walls::Cylinder>(wall.shape).two_sided = true;
    wall.motion.start_time = 0.0;  // the caller sets it
    return {wall};
  }
  const int n = s.cylinder_facets, per = n / s.cylinder_sectors;
  const double r = 0.5 * s.cylinder_diameter / std::cos(M_PI / n);
  std::vector<dem::walls::Wall> walls;
  for (int sector = 0; sector < s.cylinder_sectors; ++sector) {
    dem::walls::TriangleMesh mesh;
    for (int level = 0; level < 2; ++level)
      for (int k = 0; k <= per; ++k) {
        const double a = 2.0 * M_PI * (sector * per + k) / n;
        mesh.vertices.emplace_back(r * std::cos(a), r * std::sin(a), level * s.cylinder_height);
      }
    for (int k = 0; k < per; ++k) {
      const int top = per + 1;
      mesh.triangles.push_back({k, k + 1, top + k});
      mesh.triangles.push_back({k + 1, top + k + 1, top + k});
    }
    dem::walls::Wall wall;
    wall.shape = mesh;
    wall.material = steel;
    wall.motion.velocity = Vec3(0, 0, s.lift_speed);
    walls.push_back(wall);
  }
  return walls;
}

}  // namespace

Observation read_observation(const config::Table& c) {
  Observation o;
  const auto v = c.table("views");
  o.views = v.strings("directions");
  for (const auto& d : o.views)
    if (d != "+X" && d != "-X" && d != "+Y" && d != "-Y")
      throw std::invalid_argument(v.where("directions") + ": key 'views.directions': expected \"+X\", \"-X\", "
                                  "\"+Y\" or \"-Y\", got \"" + d + "\"");
  if (o.views.empty())
    throw std::invalid_argument(v.where("directions") + ": key 'views.directions': expected at least one view");
  o.field_width = v.number_in("field_width", 0.01, 20.0);
  o.width_px = integer_in(v, "width_px", 64, 20000);
  o.height_px = integer_in(v, "height_px", 32, 20000);
  o.supersampling = integer_in(v, "supersampling", 1, 8);
  o.view_tilt_deg = v.number_in("tilt_deg", -45.0, 45.0, 0.0);
  o.save_stages = v.string("save_stages", "");
  if (!o.save_stages.empty() && std::find(o.views.begin(), o.views.end(), o.save_stages) == o.views.end())
    throw std::invalid_argument(v.where("save_stages") + ": key 'views.save_stages': expected one of the views or "
                                "\"\", got \"" + o.save_stages + "\"");

  const auto m = c.table("measurement");
  o.band.toe_fraction = m.number_in("toe_fraction", imaging::toe_fraction_spec.minimum, imaging::toe_fraction_spec.maximum);
  o.band.apex_fraction = m.number_in("apex_fraction", imaging::apex_fraction_spec.minimum, imaging::apex_fraction_spec.maximum);
  o.band.validate(m.where());
  o.sectors = integer_in(m, "sectors", 2, 360);
  if (o.sectors % 2 != 0)
    throw std::invalid_argument(m.where("sectors") + ": key 'measurement.sectors': expected an even number "
                                "(opposite sectors are paired), got " + std::to_string(o.sectors));
  o.bin_width = m.number_in("bin_width", 1e-5, 0.1);
  o.threshold =
      imaging::Threshold::parse(m.string("threshold", "otsu"), m.where("threshold") + ": key 'measurement.threshold'");
  return o;
}

Setup read_setup(const config::Table& c) {
  Setup s;
  s.repeats = integer_in(c, "repeats", 1, 1000);

  const auto contact = c.table("contact");
  std::vector<std::string> rolling;
  for (const auto& m : dem::contact::models_of("rolling")) rolling.push_back(m.name);
  s.rolling_model = contact.choice("rolling", rolling, "edem_standard");
  s.clump_mass = read_clump_mass(contact);
  s.rolling_arm_factor = contact.number_in("rolling_arm_factor", 1e-3, 10.0, 1.0);
  s.stalk_stalk = read_pair(contact.table("stalk_stalk"));
  s.stalk_steel = read_pair(contact.table("stalk_steel"));
  // Cohesion is not in the paper's model (Hertz-Mindlin no slip). The moisture of 22-36 % (section
  // 2.1) wets every contact, so one surface energy serves both pairs unless the steel's is set apart;
  // names and meaning as the plate tests' contact.cohesion and contact.surface_energy.
  s.cohesion = contact.choice("cohesion", {"none", "jkr"}, "none");
  s.stalk_stalk.surface_energy = contact.number_in("surface_energy", 0.0, 1e3, 0.0);
  s.stalk_steel.surface_energy =
      contact.table("stalk_steel").number_in("surface_energy", 0.0, 1e3, s.stalk_stalk.surface_energy);

  const auto particles = c.table("particles");
  s.stalk_template = particle::load_stalk_template(particles.string("template"));
  std::vector<std::string> levels;
  for (const auto& l : s.stalk_template.levels) levels.push_back(l.name);
  s.level = particles.choice("level", levels, "coarse");
  // The stalk's length over its diameter times this factor at the same volume (L x f^(2/3),
  // d x f^(-1/3)): the aspect-ratio effect of the gap diagnosis; 1 keeps the template's 20 x 10 mm.
  const double aspect = particles.number_in("aspect_ratio_factor", 0.25, 4.0, 1.0);
  s.stalk_template.length *= std::pow(aspect, 2.0 / 3.0);
  s.stalk_template.diameter *= std::pow(aspect, -1.0 / 3.0);
  // The lower end of the uniform size law of 2.2.2 (0.5 to 1 times), as the plate tests'
  // particle.size_min_factor: the template's unless set (the size-distribution effect sets it).
  auto& law = s.stalk_template.size_law;
  law.min_factor = particles.number_in("size_min_factor", 0.05, 1.0, law.min_factor);
  if (law.min_factor > law.max_factor)
    throw std::invalid_argument(particles.where("size_min_factor") + ": key 'particles.size_min_factor': expected at "
                                "most the template's max_factor " + std::to_string(law.max_factor) + ", got " +
                                std::to_string(law.min_factor));
  s.count = integer_in(particles, "count", 1, 200000);
  // Spheres buried in the stalk deeper than this fraction of its smallest radius never touch
  // anything while overlaps stay below it (dem/clump/buried.hpp) and are left out of the contacts.
  s.buried_margin = particles.number_in("buried_margin", -1.0, 10.0, s.buried_margin);
  const double youngs = particles.number_in("youngs_modulus", 1e4, 1e12);

  const auto paper = paper::load_paper_data();
  const auto& t1 = paper.table1;
  s.table1_stalk_youngs_modulus = t1.stalk_youngs_modulus;
  s.stalk = {"stalk", t1.stalk_density, youngs, t1.stalk_poisson_ratio};
  s.steel = {"steel", t1.steel_density, t1.steel_youngs_modulus, t1.steel_poisson_ratio};

  const auto a = c.table("apparatus");
  s.cylinder_diameter = a.number_in("cylinder_diameter", 0.01, 2.0);
  s.cylinder_height = a.number_in("cylinder_height", 0.01, 5.0);
  s.cylinder_facets = integer_in(a, "cylinder_facets", 8, 4096);
  s.cylinder_sectors = integer_in(a, "cylinder_sectors", 1, s.cylinder_facets);
  if (s.cylinder_facets % s.cylinder_sectors != 0)
    throw std::invalid_argument(a.where("cylinder_sectors") + ": key 'apparatus.cylinder_sectors': expected a divisor "
                                "of apparatus.cylinder_facets (" + std::to_string(s.cylinder_facets) + "), got " +
                                std::to_string(s.cylinder_sectors));
  s.lifted_cylinder = a.choice("lifted_cylinder", {"two_sided", "mesh"}, "two_sided");
  s.lift_speed = a.number_in("lift_speed", 1e-4, 10.0);
  s.chassis = a.choice("chassis", {"paved", "none"}, "paved");
  s.chassis_diameter = a.number_in("chassis_diameter", s.cylinder_diameter, 20.0);
  s.chassis_attempts = integer_in(a, "chassis_attempts", 0, 100000000);

  const auto p = c.table("procedure");
  s.time_step_fraction = p.number_in("time_step_fraction", 1e-3, 1.0);
  s.settle_time = p.number_in("settle_time", 0.0, 1000.0);
  s.total_time = p.number_in("total_time", 0.0, 1000.0);
  s.insertion_interval = p.number_in("insertion_interval", 1e-4, 100.0);
  s.insertion_depth = p.number_in("insertion_depth", 1e-3, s.cylinder_height);
  s.rest_speed = p.number_in("rest_speed", 0.0, 10.0);
  s.rest_ends_phases = p.boolean("rest_ends_phases", true);
  s.sample_interval = p.number_in("sample_interval", 1e-5, 10.0);
  s.skin = p.number_in("skin", 1e-5, 0.05);
  s.size_delivery = p.choice("size_delivery", {"as_drawn", "fill_gaps"}, "as_drawn");
  if (s.total_time < s.settle_time)
    throw std::invalid_argument(p.where("total_time") + ": key 'procedure.total_time': expected at least "
                                "procedure.settle_time (" + std::to_string(s.settle_time) + " s), got " +
                                std::to_string(s.total_time));

  static_cast<Observation&>(s) = read_observation(c);
  const auto m = c.table("measurement");
  s.piles_from = m.string("piles_from", "");
  s.piles_from_where = m.where("piles_from");
  return s;
}

dem::clump::ClumpShape contact_spheres(const dem::clump::ClumpShape& shape, double buried_margin) {
  if (buried_margin < 0.0) return shape;
  const double smallest = *std::min_element(shape.radii.begin(), shape.radii.end());
  return dem::clump::without(shape, dem::clump::buried_spheres(shape, buried_margin * smallest));
}

std::string spheres_csv(const std::vector<PileSphere>& spheres, double base_z) {
  std::ostringstream csv;
  // 17 digits: the state read back by measurement.piles_from renders exactly as this one.
  csv << std::setprecision(17) << "# base_z_m = " << base_z << "\n" << "x_m,y_m,z_m,radius_m,chassis\n";
  for (const auto& s : spheres)
    csv << s.sphere.centre[0] << ',' << s.sphere.centre[1] << ',' << s.sphere.centre[2] << ',' << s.sphere.radius << ','
        << (s.chassis ? 1 : 0) << '\n';
  return csv.str();
}

std::vector<PileSphere> read_spheres_csv(const std::filesystem::path& file, double& base_z) {
  const auto table = calibration::DataTable::read(file);
  const auto x = table.numeric_column("x_m"), y = table.numeric_column("y_m"), z = table.numeric_column("z_m"),
             r = table.numeric_column("radius_m");
  const Eigen::VectorXd chassis =
      table.has_column("chassis") ? table.numeric_column("chassis") : Eigen::VectorXd::Zero(x.size());
  std::vector<PileSphere> out;
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    const auto row = static_cast<std::size_t>(i);
    if (!(r[i] > 0.0))
      throw std::invalid_argument(file.string() + ":" + std::to_string(table.line(row)) +
                                  ": column 'radius_m': expected a positive radius, got " + table.cell(row, table.column_index("radius_m")));
    if (chassis[i] != 0.0 && chassis[i] != 1.0)
      throw std::invalid_argument(file.string() + ":" + std::to_string(table.line(row)) +
                                  ": column 'chassis': expected 0 (pile) or 1 (chassis), got " +
                                  table.cell(row, table.column_index("chassis")));
    PileSphere p;
    p.sphere.centre = {x[i], y[i], z[i]};
    p.sphere.radius = r[i];
    p.chassis = chassis[i] != 0.0;
    out.push_back(p);
  }
  base_z = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t k = 0; k < table.comments().size(); ++k) {
    std::string c = table.comments()[k];
    const auto first = c.find_first_not_of(" \t");
    if (first == std::string::npos || c.compare(first, 8, "base_z_m") != 0) continue;
    const auto eq = c.find('=', first + 8);
    double value = 0.0;
    if (eq == std::string::npos || c.find_first_not_of(" \t", first + 8) != eq ||
        !calibration::parse_number(std::string_view(c).substr(eq + 1), value))
      throw std::invalid_argument(file.string() + ":" + std::to_string(table.comment_lines()[k]) +
                                  ": comment 'base_z_m': expected '# base_z_m = HEIGHT' in metres, got '#" + c + "'");
    base_z = value;
  }
  return out;
}

SimulationOutcome load_outcome(const std::filesystem::path& folder, const std::string& suffix,
                               const nlohmann::json& repeat) {
  SimulationOutcome out;
  const auto spheres_file = folder / ("spheres" + suffix + ".csv");
  if (!std::filesystem::exists(spheres_file))
    throw std::invalid_argument(spheres_file.string() + ": no such file (the pile of the run to re-measure)");
  // The base is taken from the run's record below (chassis_top_m), as simulate() gave it; the
  // file's own copy is for readers that have only the file.
  double file_base = 0.0;
  out.spheres = read_spheres_csv(spheres_file, file_base);
  const auto series_file = folder / ("series" + suffix + ".csv");
  if (!std::filesystem::exists(series_file))
    throw std::invalid_argument(series_file.string() + ": no such file (the series of the run to re-measure)");
  const auto series = calibration::DataTable::read(series_file);
  const auto time = series.numeric_column("time_s"), stalks = series.numeric_column("stalks"),
             energy = series.numeric_column("kinetic_energy_J"), speed = series.numeric_column("rms_speed_m_per_s"),
             lift = series.numeric_column("lift_m");
  const std::size_t phase = series.column_index("phase");
  for (std::size_t i = 0; i < series.rows(); ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    out.series.push_back({time[k], series.cell(i, phase), static_cast<std::size_t>(stalks[k]), energy[k], speed[k], lift[k]});
  }
  // The factory's sizes; runs made before they were recorded have none (their delivery is unknown).
  const auto sizes_file = folder / ("stalk_sizes" + suffix + ".csv");
  if (std::filesystem::exists(sizes_file)) {
    const auto sizes = calibration::DataTable::read(sizes_file);
    const auto d = sizes.numeric_column("diameter_factor"), l = sizes.numeric_column("length_factor");
    out.diameter_factors.assign(d.begin(), d.end());
    out.length_factors.assign(l.begin(), l.end());
  }
  try {
    out.stalks_inserted = repeat.at("stalks_inserted").get<std::size_t>();
    out.stalks_removed = repeat.at("stalks_removed").get<std::size_t>();
    out.chassis_stalks = repeat.at("chassis_stalks").get<std::size_t>();
    out.spheres_per_stalk_max = repeat.at("spheres_per_stalk").get<std::size_t>();
    out.buried_per_stalk = repeat.value("buried_per_stalk", std::size_t{0});
    out.pile_spheres = repeat.at("pile_spheres").get<std::size_t>();
    out.chassis_spheres = repeat.at("chassis_spheres").get<std::size_t>();
    out.chassis_coverage = repeat.at("chassis_coverage").get<double>();
    out.chassis_top = repeat.at("chassis_top_m").get<double>();
    out.time_step = repeat.at("time_step_s").get<double>();
    out.rayleigh_time = repeat.at("rayleigh_time_s").get<double>();
    out.settle_end = repeat.at("settle_end_s").get<double>();
    out.cleared_time = repeat.at("cylinder_cleared_s").get<double>();
    out.end_time = repeat.at("end_s").get<double>();
    out.at_rest = repeat.at("at_rest").get<bool>();
    out.final_rms_speed = repeat.at("final_rms_speed_m_per_s").get<double>();
    out.steps = repeat.at("steps").get<std::uint64_t>();
    out.neighbour_list_builds = repeat.at("neighbour_list_builds").get<std::size_t>();
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument((folder / "result.json").string() + ": details.repeats entry of " + spheres_file.filename().string() +
                                ": " + e.what());
  }
  return out;
}

SimulationOutcome simulate(const Setup& setup, std::uint64_t seed, int threads,
                           const std::function<void(double, const std::string&)>& progress) {
  const auto clock_start = std::chrono::steady_clock::now();
  SimulationOutcome out;
  dem::material::PairTable table;
  const int stalk = table.add_material(setup.stalk);
  const int steel = table.add_material(setup.steel);
  table.set_pair("stalk", "stalk", setup.in_contact(setup.stalk_stalk));
  table.set_pair("stalk", "steel", setup.in_contact(setup.stalk_steel));
  table.set_pair("steel", "steel", setup.in_contact(setup.stalk_steel));  // never used: no steel-steel contact exists
  dem::contact::ContactLaw law;
  dem::contact::select_model(law, "rolling", setup.rolling_model);
  dem::contact::select_model(law, "cohesion", setup.cohesion);
  dem::Simulation sim(table, law);
  sim.set_threads(threads);
  sim.set_clump_contact_mass(setup.clump_mass);

  dem::walls::Wall plate;
  plate.shape = dem::walls::Plane{};
  plate.material = steel;
  sim.add_wall(plate);
  const std::size_t tube = sim.add_wall(cylinder_container(setup, steel));

  const StalkFactory factory(setup.stalk_template, setup.level, setup.buried_margin);
  out.spheres_per_stalk_max = factory.unit().shape.radii.size();
  out.buried_per_stalk = factory.full_spheres() - factory.unit().shape.radii.size();
  const auto& law_size = setup.stalk_template.size_law;
  std::mt19937_64 rng(seed);

  // The chassis (Figure 5a): stalks lying flat at random yaw on the steel plate, placed one by one
  // where their footprints overlap none before them (random sequential adsorption), then frozen
  // (dem: fix_clump), so the pile's lowest stalks meet stalks, as in the paper.
  const double chassis_radius = 0.5 * setup.chassis_diameter;
  std::vector<Footprint> footprints;
  double footprint_area = 0.0;
  std::size_t fixed_clumps = 0;
  double chassis_top_sum = 0.0;
  if (setup.chassis == "paved") {
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    for (int attempt = 0; attempt < setup.chassis_attempts; ++attempt) {
      const auto size = dem::particle::draw_size(law_size, rng);
      const double yaw = 2.0 * M_PI * unit(rng);
      const double r = chassis_radius * std::sqrt(unit(rng)), phi = 2.0 * M_PI * unit(rng);
      const double a_full = factory.unit().half_length * size.length, b_full = factory.unit().half_width * size.diameter;
      Footprint f{r * std::cos(phi), r * std::sin(phi), std::cos(yaw), std::sin(yaw), a_full, b_full};
      // Wholly on the disc: its farthest corner within the chassis radius.
      const double corner = std::hypot(std::abs(f.x * f.ux + f.y * f.uy) + f.a, std::abs(-f.x * f.uy + f.y * f.ux) + f.b);
      if (corner > chassis_radius) continue;
      if (std::any_of(footprints.begin(), footprints.end(), [&](const Footprint& g) { return footprints_overlap(f, g); }))
        continue;
      footprints.push_back(f);
      footprint_area += 4.0 * f.a * f.b;
      const StalkBody body = factory.make(size.diameter, size.length);
      const Quaternion q = Quaternion(Eigen::AngleAxisd(yaw, Vec3::UnitZ())) *
                           Quaternion(Eigen::AngleAxisd(0.5 * M_PI, Vec3::UnitY()));
      double low = std::numeric_limits<double>::infinity(), high = -low;
      for (std::size_t k = 0; k < body.shape.radii.size(); ++k) {
        const double z = (q * (body.shape.centres[k] - body.mass.centre)).z();
        low = std::min(low, z - body.shape.radii[k]);
        high = std::max(high, z + body.shape.radii[k]);
      }
      const Vec3 position(f.x, f.y, -low);
      sim.fix_clump(sim.add_clump(body.shape, body.mass, stalk, position, q, Vec3::Zero(), Vec3::Zero()));
      ++fixed_clumps;
      chassis_top_sum += high - low;
    }
  }
  out.chassis_stalks = fixed_clumps;
  out.chassis_spheres = sim.spheres().size();
  out.chassis_coverage = footprint_area / (M_PI * chassis_radius * chassis_radius);
  out.chassis_top = fixed_clumps == 0 ? 0.0 : chassis_top_sum / static_cast<double>(fixed_clumps);
  // Time step: a fraction of the Rayleigh time of the smallest sphere any stalk can have.
  // (Buried spheres included: the step is the paper's rule over the particle as built.)
  const double smallest_radius = factory.smallest_radius() * law_size.min_factor;
  out.rayleigh_time = dem::integrate::rayleigh_time(smallest_radius, setup.stalk.density, setup.stalk.shear_modulus(),
                                                    setup.stalk.poisson_ratio);
  out.time_step = setup.time_step_fraction * out.rayleigh_time;
  sim.set_time_step(out.time_step);
  sim.set_skin(setup.skin);

  auto free_kinetic = [&](double& energy, double& mass) {
    energy = mass = 0.0;
    const auto& clumps = sim.clumps();
    for (std::size_t c = fixed_clumps; c < clumps.size(); ++c) {
      const Vec3 w_body = clumps.body_angular_momentum[c].cwiseQuotient(clumps.principal_inertia[c]);
      energy += 0.5 * clumps.mass[c] * clumps.velocity[c].squaredNorm() + 0.5 * clumps.body_angular_momentum[c].dot(w_body);
      mass += clumps.mass[c];
    }
  };
  auto highest_free_top = [&] {
    double top = 0.0;
    const auto& s = sim.spheres();
    for (std::size_t i = out.chassis_spheres; i < s.size(); ++i) top = std::max(top, s.position[i].z() + s.radius[i]);
    return top;
  };

  // The particle factory: a region at the top of the cylinder, a batch each interval.
  dem::particles::InsertionRegion region;
  region.cylinder_radius = 0.5 * setup.cylinder_diameter;
  region.lo = Vec3(0, 0, setup.cylinder_height - setup.insertion_depth);
  region.hi = Vec3(0, 0, setup.cylinder_height);
  const dem::particles::SizeDistribution sizes{factory.unit().bounding_radius, law_size.min_factor, law_size.max_factor};
  const bool uniform_scale = !law_size.independent;
  std::uint64_t batch = 0;
  double next_insertion = 0.0, last_insertion = 0.0;
  auto add_stalk = [&](const dem::particles::Placement& p, double fd, double fl) {
    const StalkBody body = factory.make(fd, fl);
    sim.add_clump(body.shape, body.mass, stalk, p.position, p.orientation, Vec3::Zero(), Vec3::Zero());
    out.diameter_factors.push_back(fd);
    out.length_factors.push_back(fl);
  };
  // "as_drawn": every stalk's size is drawn up front from the law; each batch tries the waiting
  // stalks in that order and one that does not fit waits for the next batch (those after it may
  // go first), so once all are in the pile holds exactly the drawn sample of the declared law.
  // "fill_gaps": each batch asks for all missing stalks at fresh sizes and keeps those that fit
  // into the nearly full region: mostly small ones.
  std::vector<dem::particle::SizeFactors> drawn;
  std::vector<std::size_t> waiting;  // indices into `drawn`, in drawing order
  if (setup.size_delivery == "as_drawn") {
    std::mt19937_64 size_rng(seed * 2862933555777941757ULL + 3037000493ULL);
    for (int k = 0; k < setup.count; ++k) {
      drawn.push_back(dem::particle::draw_size(law_size, size_rng));
      waiting.push_back(static_cast<std::size_t>(k));
    }
  }
  auto insert_batch = [&] {
    const auto& s = sim.spheres();
    std::vector<Vec3> existing(s.position.begin() + static_cast<long>(out.chassis_spheres), s.position.end());
    std::vector<double> radii(s.radius.begin() + static_cast<long>(out.chassis_spheres), s.radius.end());
    const std::size_t before = out.stalks_inserted;
    if (setup.size_delivery == "as_drawn") {
      ++batch;
      std::vector<std::size_t> still_waiting;
      for (const std::size_t k : waiting) {
        const auto f = drawn[k];
        // The bounding sphere of a stalk scaled by (fd, fl) lies within that of the larger factor.
        const double bound = std::max(f.diameter, f.length);
        const auto placed = dem::particles::random_placements(
            region, {sizes.base_radius, bound, bound}, 1, seed * 1000003ULL + batch * 65537ULL + k, existing, radii);
        if (placed.empty()) {
          still_waiting.push_back(k);
          continue;
        }
        add_stalk(placed.front(), f.diameter, f.length);
        existing.push_back(placed.front().position);
        radii.push_back(placed.front().radius);
        ++out.stalks_inserted;
      }
      waiting = std::move(still_waiting);
    } else {
      const std::size_t wanted = static_cast<std::size_t>(setup.count) - out.stalks_inserted;
      const auto placements =
          dem::particles::random_placements(region, sizes, wanted, seed * 1000003ULL + ++batch, existing, radii);
      for (const auto& p : placements) {
        double fd = p.scale, fl = p.scale;
        if (!uniform_scale) {
          const auto f = dem::particle::draw_size(law_size, rng);
          // the bounding sphere was sized for p.scale: keep both factors within it
          fd = std::min(f.diameter, p.scale);
          fl = std::min(f.length, p.scale);
        }
        add_stalk(p, fd, fl);
      }
      out.stalks_inserted += placements.size();
    }
    if (out.stalks_inserted > before) last_insertion = sim.time();
  };

  const dem::Box keep{Vec3(-chassis_radius, -chassis_radius, -0.05),
                      Vec3(chassis_radius, chassis_radius, setup.cylinder_height + 1.0)};
  std::string phase = "fill";
  std::vector<std::size_t> tube_sectors;
  double next_sample = 0.0;
  const double total = setup.total_time;
  while (true) {
    const double t = sim.time();
    if (phase == "fill" && t >= next_insertion - 1e-12) {
      insert_batch();
      next_insertion += setup.insertion_interval;
      if (out.stalks_inserted >= static_cast<std::size_t>(setup.count)) phase = "settle";
    }
    if (t >= next_sample - 1e-12) {
      next_sample += setup.sample_interval;
      out.stalks_removed += sim.remove_outside(keep);
      double energy, mass;
      free_kinetic(energy, mass);
      const double rms = mass > 0 ? std::sqrt(2.0 * energy / mass) : 0.0;
      const double lift = tube_sectors.empty() ? 0.0 : sim.walls()[tube_sectors.front()].translation.z();
      out.series.push_back({t, phase, sim.clumps().size() - fixed_clumps, energy, rms, lift});
      out.final_rms_speed = rms;
      const bool at_rest = rms < setup.rest_speed;
      if (t >= total - 1e-12) break;
      if (phase == "fill" || phase == "settle") {
        const bool all_in = phase == "settle";
        const bool settled = setup.rest_ends_phases && all_in && t - last_insertion > setup.insertion_interval && at_rest;
        if (t >= setup.settle_time - 1e-12 || settled) {
          phase = "lift";
          out.settle_end = t;
          // The container is parked far above (a wall cannot be removed) and the tube takes its place.
          sim.walls()[tube].translation = Vec3(0, 0, 1e3);
          tube_sectors.clear();
          for (auto wall : cylinder_tube(setup, steel)) {
            wall.motion.start_time = t;
            tube_sectors.push_back(sim.add_wall(wall));
          }
        }
      } else if (phase == "lift") {
        if (lift > highest_free_top()) {
          phase = "rest";
          out.cleared_time = t;
        }
      } else if (phase == "rest" && setup.rest_ends_phases && at_rest) {
        out.at_rest = true;
        break;
      }
      if (progress)
        progress(t / total, phase + ", " + std::to_string(sim.clumps().size() - fixed_clumps) + " stalks, v_rms " +
                                std::to_string(rms).substr(0, 6) + " m/s");
    }
    sim.step();
  }
  if (!setup.rest_ends_phases) out.at_rest = out.cleared_time >= 0 && out.final_rms_speed < setup.rest_speed;
  out.end_time = sim.time();
  out.steps = sim.step_count();
  out.neighbour_list_builds = sim.neighbour_list_builds();
  const auto& s = sim.spheres();
  for (std::size_t i = 0; i < s.size(); ++i)
    out.spheres.push_back(
        {{{s.position[i].x(), s.position[i].y(), s.position[i].z()}, s.radius[i]}, i < out.chassis_spheres});
  out.pile_spheres = s.size() - out.chassis_spheres;
  out.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - clock_start).count();
  return out;
}

GeometricAngle geometric_angle(const std::vector<imaging::render::Sphere>& pile, double base_z, int sectors,
                               double bin_width, const imaging::SideBand& band) {
  if (pile.empty()) throw std::invalid_argument("geometric angle: the pile has no spheres");
  double cx = 0, cy = 0, w = 0, rmax = 0;
  for (const auto& s : pile) {
    const double m = s.radius * s.radius * s.radius;
    cx += m * s.centre[0];
    cy += m * s.centre[1];
    w += m;
  }
  cx /= w;
  cy /= w;
  for (const auto& s : pile) rmax = std::max(rmax, std::hypot(s.centre[0] - cx, s.centre[1] - cy) + s.radius);
  const int bins = static_cast<int>(std::ceil(rmax / bin_width)) + 1;
  const double lowest = -std::numeric_limits<double>::infinity();
  std::vector<std::vector<double>> top(static_cast<std::size_t>(sectors), std::vector<double>(bins, lowest));
  const double sector_width = 2.0 * M_PI / sectors;
  for (const auto& s : pile) {
    const double dx = s.centre[0] - cx, dy = s.centre[1] - cy;
    const double rho = std::hypot(dx, dy);
    double phi = std::atan2(dy, dx);
    if (phi < 0) phi += 2.0 * M_PI;
    const int k = std::min(sectors - 1, static_cast<int>(phi / sector_width));
    const int b0 = std::max(0, static_cast<int>(std::floor((rho - s.radius) / bin_width)));
    const int b1 = std::min(bins - 1, static_cast<int>(std::ceil((rho + s.radius) / bin_width)));
    for (int b = b0; b <= b1; ++b) {
      const double r = (b + 0.5) * bin_width, d = r - rho;
      if (std::abs(d) >= s.radius) continue;
      const double h = s.centre[2] + std::sqrt(s.radius * s.radius - d * d) - base_z;
      top[k][b] = std::max(top[k][b], h);
    }
  }
  GeometricAngle g;
  for (int b = 0; b < bins; ++b) {
    double sum = 0.0, squares = 0.0;
    bool everywhere = true;
    for (int k = 0; k < sectors && everywhere; ++k) {
      everywhere = top[k][b] > 0.0;
      sum += top[k][b];
      squares += top[k][b] * top[k][b];
    }
    if (!everywhere) continue;
    const double mean = sum / sectors;
    g.profile_radius.push_back((b + 0.5) * bin_width);
    g.profile_height.push_back(mean);
    g.profile_sd.push_back(std::sqrt(std::max(0.0, (squares - sectors * mean * mean) / (sectors - 1))));
  }
  std::vector<double> sides;
  for (int k = 0; k < sectors / 2; ++k) {
    std::vector<double> x, h;
    for (int side = 0; side < 2; ++side) {
      const int sector = k + side * sectors / 2;
      for (int b = 0; b < bins; ++b)
        if (top[sector][b] > 0.0) {
          const double r = (b + 0.5) * bin_width;
          x.push_back(side == 0 ? -r : r);
          h.push_back(top[sector][b]);
        }
    }
    const double azimuth = (k + 0.5) * sector_width * 180.0 / M_PI;
    const auto fit = imaging::fit_profile_sides(x, h, band, "geometric profile of sectors at " +
                                                               std::to_string(static_cast<int>(azimuth)) + " deg", 5);
    g.pairs.push_back({azimuth, fit});
    sides.push_back(fit.left.angle_deg);
    sides.push_back(fit.right.angle_deg);
  }
  g.angle_deg = std::accumulate(sides.begin(), sides.end(), 0.0) / static_cast<double>(sides.size());
  double ss = 0;
  for (double a : sides) ss += (a - g.angle_deg) * (a - g.angle_deg);
  g.sd_deg = sides.size() > 1 ? std::sqrt(ss / static_cast<double>(sides.size() - 1)) : 0.0;
  return g;
}

imaging::ProfileFit silhouette_angle(const std::vector<imaging::render::Sphere>& pile, const std::string& direction,
                                     double base_z, double bin_width, const imaging::SideBand& band) {
  const int axis = (direction == "+X" || direction == "-X") ? 1 : 0;  // the horizontal picture axis
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto& s : pile) {
    lo = std::min(lo, s.centre[axis] - s.radius);
    hi = std::max(hi, s.centre[axis] + s.radius);
  }
  const int bins = static_cast<int>(std::ceil((hi - lo) / bin_width)) + 1;
  std::vector<double> top(bins, -std::numeric_limits<double>::infinity());
  for (const auto& s : pile) {
    const int b0 = std::max(0, static_cast<int>(std::floor((s.centre[axis] - s.radius - lo) / bin_width)));
    const int b1 = std::min(bins - 1, static_cast<int>(std::ceil((s.centre[axis] + s.radius - lo) / bin_width)));
    for (int b = b0; b <= b1; ++b) {
      const double d = lo + (b + 0.5) * bin_width - s.centre[axis];
      if (std::abs(d) >= s.radius) continue;
      top[b] = std::max(top[b], s.centre[2] + std::sqrt(s.radius * s.radius - d * d) - base_z);
    }
  }
  std::vector<double> x, h;
  for (int b = 0; b < bins; ++b)
    if (top[b] > 0.0) {
      x.push_back(lo + (b + 0.5) * bin_width);
      h.push_back(top[b]);
    }
  return imaging::fit_profile_sides(x, h, band, "silhouette from positions, view " + direction);
}

ViewGeometry view_geometry(const imaging::ReposeImageResult& measured, double metres_per_px, double bin_width) {
  ViewGeometry g;
  const auto toe = [](const imaging::SideFit& side) { return -side.line.intercept / side.line.slope; };
  const double left_toe = toe(measured.left), right_toe = toe(measured.right);
  g.pile_height = measured.height_px * metres_per_px;
  g.base_radius = 0.5 * (right_toe - left_toe) * metres_per_px;
  g.centre_px = 0.5 * (left_toe + right_toe);
  std::map<long, double> sum[2];
  std::map<long, int> count[2];
  for (std::size_t i = 0; i < measured.profile_x_px.size(); ++i) {
    const double r = (measured.profile_x_px[i] - g.centre_px) * metres_per_px;
    const int side = r < 0.0 ? 0 : 1;
    const long bin = static_cast<long>(std::floor(std::abs(r) / bin_width));
    sum[side][bin] += measured.profile_height_px[i] * metres_per_px;
    ++count[side][bin];
  }
  for (int side = 0; side < 2; ++side)
    for (const auto& [bin, total] : sum[side]) (side == 0 ? g.left_profile : g.right_profile)[bin] = total / count[side][bin];
  return g;
}

Profile combine_profiles(const std::vector<std::map<long, double>>& sides, double bin_width) {
  Profile p;
  if (sides.empty()) return p;
  for (const auto& [bin, first] : sides.front()) {
    (void)first;
    std::vector<double> h;
    for (const auto& side : sides)
      if (const auto it = side.find(bin); it != side.end()) h.push_back(it->second);
    if (h.size() != sides.size()) continue;
    const double mean = std::accumulate(h.begin(), h.end(), 0.0) / static_cast<double>(h.size());
    double ss = 0.0;
    for (double v : h) ss += (v - mean) * (v - mean);
    p.radius.push_back((static_cast<double>(bin) + 0.5) * bin_width);
    p.height.push_back(mean);
    p.sd.push_back(h.size() > 1 ? std::sqrt(ss / static_cast<double>(h.size() - 1)) : 0.0);
  }
  return p;
}

std::string profile_csv(const Profile& profile) {
  std::ostringstream out;
  out.precision(8);
  out << "radius_m,height_m,sd_m\n";
  for (std::size_t i = 0; i < profile.radius.size(); ++i)
    out << profile.radius[i] << ',' << profile.height[i] << ',' << profile.sd[i] << '\n';
  return out.str();
}

imaging::render::Camera view_camera(const Observation& setup, const std::string& direction) {
  imaging::render::Camera camera;
  const double sign = direction[0] == '-' ? -1.0 : 1.0;
  const double pitch = setup.view_tilt_deg * M_PI / 180.0, level = std::cos(pitch);
  camera.direction = direction[1] == 'X' ? std::array<double, 3>{sign * level, 0, -std::sin(pitch)}
                                         : std::array<double, 3>{0, sign * level, -std::sin(pitch)};
  camera.field_width = setup.field_width;
  camera.width_px = setup.width_px;
  camera.height_px = setup.height_px;
  camera.supersampling = setup.supersampling;
  const double field_height = setup.field_width * setup.height_px / setup.width_px;
  camera.look_at = {0.0, 0.0, 0.5 * field_height - 0.02 * field_height};
  return camera;
}

std::string view_stem(const std::string& direction) {
  return std::string("view_") + (direction[0] == '+' ? "plus_" : "minus_") +
         static_cast<char>(std::tolower(static_cast<unsigned char>(direction[1])));
}

PileMeasurement measure_pile(const std::vector<PileSphere>& spheres, double base_z, const Observation& observation,
                             bool keep_stages, const PileObserver& observer) {
  std::vector<imaging::render::Sphere> all, pile;
  for (const auto& s : spheres) {
    all.push_back(s.sphere);
    if (!s.chassis) pile.push_back(s.sphere);
  }
  if (pile.empty()) throw std::invalid_argument("the pile has no spheres off the chassis");
  imaging::ReposeImageOptions options;
  options.polarity = imaging::Polarity::dark;
  options.band = observation.band;
  options.threshold = observation.threshold;
  // The level camera's calibration: an orthographic view's pixels are square, field_width wide.
  const double metres_per_px = observation.field_width / observation.width_px;
  auto mean_of = [](const std::vector<double>& v) {
    return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
  };

  PileMeasurement out;
  std::vector<double> angles, heights, radii;
  std::vector<std::map<long, double>> image_sides;
  for (const auto& direction : observation.views) {
    ViewMeasurement view;
    view.direction = direction;
    view.image = imaging::render::render(all, view_camera(observation, direction));
    if (observer.rendered) observer.rendered(direction, view.image);
    view.has_stages = keep_stages && direction == observation.save_stages;
    try {
      view.measured = imaging::measure_repose_image(view.image, options, "view " + direction,
                                                    view.has_stages ? &view.stages : nullptr);
    } catch (const std::invalid_argument& e) {
      throw ViewUnmeasurable(direction, e.what());
    }
    try {
      view.silhouette = silhouette_angle(pile, direction, base_z, observation.bin_width, observation.band);
    } catch (const std::invalid_argument& e) {
      view.silhouette_error = e.what();
    }
    view.geometry = view_geometry(view.measured, metres_per_px, observation.bin_width);
    angles.push_back(view.measured.angle_deg());
    heights.push_back(view.geometry.pile_height);
    radii.push_back(view.geometry.base_radius);
    image_sides.push_back(view.geometry.left_profile);
    image_sides.push_back(view.geometry.right_profile);
    if (observer.measured) observer.measured(view);
    out.views.push_back(std::move(view));
  }
  out.angle_deg = mean_of(angles);
  out.pile_height = mean_of(heights);
  out.base_radius = mean_of(radii);
  out.profile = combine_profiles(image_sides, observation.bin_width);
  try {
    out.geometric = geometric_angle(pile, base_z, observation.sectors, observation.bin_width, observation.band);
  } catch (const std::invalid_argument& e) {
    out.geometric_error = e.what();
  }
  return out;
}

}  // namespace calbench::lab::repose
