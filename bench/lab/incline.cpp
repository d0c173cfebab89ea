#include "bench/lab/incline.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <sstream>
#include <stdexcept>

#include "bench/lab/lab_test.hpp"
#include "bench/paper/paper_data.hpp"
#include "bench/particle/stalk_template.hpp"
#include "dem/contact/contact_law.hpp"

namespace calbench::lab {

using dem::Quaternion;
using dem::Vec3;

namespace {

constexpr double degree = M_PI / 180.0;

}  // namespace

StalkOnSteel read_stalk_on_steel(const config::Table& root) {
  StalkOnSteel s;
  const auto& t1 = paper::load_paper_data().table1;

  const auto particle = root.table("particle");
  s.stalk = calbench::particle::load_stalk_template(particle.string("template", calbench::particle::default_stalk_template));
  const std::string level = particle.string("level");
  try {
    s.level = s.stalk.level(level);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(particle.where("level") + ": key 'particle.level': " + e.what());
  }
  s.random_size = particle.boolean("random_size", true);
  // The size law of 2.2.2 (0.5 to 1 times) is the template's; these keys let a study (the gap
  // diagnosis's size-distribution effect, bench/gap/effects/) change it without another template.
  s.stalk.size_law.min_factor = particle.number_in("size_min_factor", 0.05, 1.0, s.stalk.size_law.min_factor);
  s.stalk.size_law.max_factor = particle.number_in("size_max_factor", 0.05, 2.0, s.stalk.size_law.max_factor);
  if (s.stalk.size_law.min_factor > s.stalk.size_law.max_factor)
    throw std::invalid_argument(particle.where("size_min_factor") +
                                ": key 'particle.size_min_factor': expected at most particle.size_max_factor");

  const auto material = root.table("material");
  s.youngs_modulus_factor = material.number_in("youngs_modulus_factor", 1e-6, 1.0, 1.0);
  s.stalk.density = material.number_in("particle_density", 1.0, 1e5, t1.stalk_density);
  s.unit = dem::particle::build_stalk(s.stalk, s.level);  // after the density: its mass depends on it
  s.stalk_material = {"stalk", s.stalk.density,
                      s.youngs_modulus_factor *
                          material.number_in("particle_youngs_modulus", 1e3, 1e13, t1.stalk_youngs_modulus),
                      material.number_in("particle_poisson_ratio", 0.0, 0.49, t1.stalk_poisson_ratio)};
  s.steel = {"steel", material.number_in("plate_density", 1.0, 1e5, t1.steel_density),
             material.number_in("plate_youngs_modulus", 1e3, 1e13, t1.steel_youngs_modulus),
             material.number_in("plate_poisson_ratio", 0.0, 0.49, t1.steel_poisson_ratio)};

  const auto contact = root.table("contact");
  s.stalk_steel.restitution = contact.number_in("restitution", 0.01, 1.0, t1.stalk_steel_restitution);
  s.stalk_steel.sliding_friction = contact.number_in("sliding_friction", 0.0, 10.0, t1.stalk_steel_static_friction);
  s.stalk_steel.rolling_friction = contact.number_in("rolling_friction", 0.0, 1.0, t1.stalk_steel_rolling_friction);
  // Cohesion is not in the paper's model (Hertz-Mindlin no slip): "none" unless a study (e.g. the
  // moisture of 22-36 % of section 2.1) switches on JKR with a surface energy.
  s.stalk_steel.surface_energy = contact.number_in("surface_energy", 0.0, 1e3, 0.0);
  for (const char* axis : {"normal", "damping", "tangential", "rolling", "cohesion"}) {
    const std::string name = std::string(axis) == "cohesion" ? contact.string(axis, "none") : contact.string(axis);
    try {
      dem::contact::select_model(s.law, axis, name);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(contact.where(axis) + ": key 'contact." + axis + "': " + e.what());
    }
  }
  s.time_step_fraction = contact.number_in("time_step_fraction", 1e-3, 1.0);
  return s;
}

dem::Simulation StalkOnSteel::simulation() const {
  dem::material::PairTable table;
  table.add_material(stalk_material);
  table.add_material(steel);
  // One stalk on a plate: only stalk-steel contacts occur; the other pairs must exist in a
  // complete table and take the same values.
  table.set_pair("stalk", "steel", stalk_steel);
  table.set_pair("stalk", "stalk", stalk_steel);
  table.set_pair("steel", "steel", stalk_steel);
  return dem::Simulation(table, law);
}

dem::particle::StalkParticle StalkOnSteel::draw_particle(std::mt19937_64& rng) const {
  const auto f = random_size ? dem::particle::draw_size(stalk.size_law, rng) : dem::particle::SizeFactors{1.0, 1.0};
  if (f.diameter == f.length) return dem::particle::scaled(unit, f.diameter);
  return dem::particle::build_stalk(stalk, level, f.diameter, f.length);
}

nlohmann::json StalkOnSteel::inputs() const {
  return {{"particle",
           {{"template", stalk.name},
            {"level", level.name},
            {"random_size", random_size},
            {"min_factor", stalk.size_law.min_factor},
            {"max_factor", stalk.size_law.max_factor}}},
          {"stalk",
           {{"density", stalk_material.density},
            {"youngs_modulus", stalk_material.youngs_modulus},
            {"youngs_modulus_factor", youngs_modulus_factor},
            {"poisson_ratio", stalk_material.poisson_ratio}}},
          {"steel",
           {{"density", steel.density}, {"youngs_modulus", steel.youngs_modulus}, {"poisson_ratio", steel.poisson_ratio}}},
          {"stalk_steel",
           {{"restitution", stalk_steel.restitution},
            {"sliding_friction", stalk_steel.sliding_friction},
            {"rolling_friction", stalk_steel.rolling_friction},
            {"surface_energy", stalk_steel.surface_energy}}},
          {"contact_law", law.describe()},
          {"time_step_fraction", time_step_fraction}};
}

std::size_t place_on_plane(dem::Simulation& sim, const dem::particle::StalkParticle& particle,
                           const Quaternion& orientation, const Vec3& plane_point, const Vec3& plane_normal) {
  const Vec3 n = plane_normal.normalized();
  double lowest = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < particle.shape.radii.size(); ++k)
    lowest = std::min(lowest, (orientation * (particle.shape.centres[k] - particle.mass.centre)).dot(n) -
                                  particle.shape.radii[k]);
  return sim.add_clump(particle.shape, particle.mass, 0, plane_point - lowest * n, orientation, Vec3::Zero(),
                       Vec3::Zero());
}

Vec3 stalk_axis(const dem::Simulation& sim, std::size_t c, const dem::particle::StalkParticle& particle) {
  return sim.clumps().orientation[c] * (particle.mass.principal_axes.transpose() * Vec3::UnitZ());
}

double twist_about(const Quaternion& q, const Vec3& axis) {
  const double angle = 2.0 * std::atan2(q.vec().dot(axis.normalized()), q.w());
  return angle > M_PI ? angle - 2.0 * M_PI : (angle <= -M_PI ? angle + 2.0 * M_PI : angle);
}

namespace incline {

Settings read_settings(const config::Table& root) {
  Settings s;
  s.setup = read_stalk_on_steel(root);
  s.repeats = static_cast<int>(root.integer("repeats"));
  if (s.repeats < 1 || s.repeats > 100000)
    throw std::invalid_argument(root.where("repeats") + ": key 'repeats': expected 1 to 100000, got " +
                                std::to_string(s.repeats));
  const auto plate = root.table("plate");
  s.orientation = plate.choice("orientation", {"along", "across"}, "along");
  s.orientation_jitter = plate.number_in("orientation_jitter_deg", 0.0, 90.0) * degree;
  s.approach_angle = plate.number_in("approach_angle_deg", 0.0, 80.0) * degree;
  s.approach_rate = plate.number_in("approach_rate_deg_per_s", 1e-3, 1e3) * degree;
  s.tilt_rate = plate.number_in("tilt_rate_deg_per_s", 1e-3, 1e3) * degree;
  s.max_angle = plate.number_in("max_angle_deg", 1.0, 89.0) * degree;
  if (s.max_angle <= s.approach_angle)
    throw std::invalid_argument(plate.where("max_angle_deg") + ": key 'plate.max_angle_deg': expected more than " +
                                "plate.approach_angle_deg");
  s.settle_time = plate.number_in("settle_time", 0.0, 100.0);
  const auto detection = root.table("detection");
  s.frame_rate = detection.number_in("frame_rate", 1.0, 1e7);
  s.slip_threshold = 1e-3 * detection.number_in("slip_threshold_mm", 1e-4, 100.0);
  s.classify_distance = 1e-3 * detection.number_in("classify_distance_mm", 1e-3, 1000.0);
  if (s.classify_distance <= s.slip_threshold)
    throw std::invalid_argument(detection.where("classify_distance_mm") +
                                ": key 'detection.classify_distance_mm': expected more than slip_threshold_mm");
  s.classify_time = detection.number_in("classify_time", 1e-3, 100.0);
  s.roll_fraction = detection.number_in("roll_fraction", 0.01, 0.99);
  return s;
}

Trial run_trial(const Settings& s, std::uint64_t seed, int threads, const std::function<void(double)>& on_progress) {
  std::mt19937_64 rng(seed);
  Trial trial;
  const auto particle = s.setup.draw_particle(rng);
  trial.diameter_factor = particle.diameter_factor;
  trial.length_factor = particle.length_factor;
  trial.yaw = std::uniform_real_distribution<double>(-s.orientation_jitter, s.orientation_jitter)(rng);
  // Which side of the stalk faces the plate: a placed stalk lies as it happens to fall.
  const double spin = std::uniform_real_distribution<double>(0.0, 2.0 * M_PI)(rng);

  dem::Simulation sim = s.setup.simulation();
  sim.set_threads(threads);
  // The plate: level, as in Figure 4, through the origin; the tilt turns it about y, so +x runs
  // down the slope (the hinge through the stalk's contact, so the stalk is not carried around a
  // circle). It turns at the approach rate up to the approach angle, then at the tilt rate; the
  // rate is changed in the wall's motion between frames (never zero, so the core keeps checking
  // the rotating wall against every sphere).
  dem::walls::Plane plane;
  dem::walls::Wall plate;
  plate.shape = plane;
  plate.material = 1;
  const bool approaching = s.approach_angle > 0.0;
  plate.motion.angular_velocity = Vec3(0.0, approaching ? s.approach_rate : s.tilt_rate, 0.0);
  plate.motion.start_time = dem::walls::infinite;  // set once the stalk has settled
  sim.add_wall(plate);

  // Cylinder axis (z of the particle frame) down the slope (x) or across it (y), yawed about the
  // plate normal (z) by the jitter.
  const Quaternion lay = s.orientation == "along" ? Quaternion(Eigen::AngleAxisd(M_PI / 2, Vec3::UnitY()))
                                                  : Quaternion(Eigen::AngleAxisd(-M_PI / 2, Vec3::UnitX()));
  const Quaternion orientation = Quaternion(Eigen::AngleAxisd(trial.yaw, Vec3::UnitZ())) * lay *
                                 Quaternion(Eigen::AngleAxisd(spin, Vec3::UnitZ()));
  place_on_plane(sim, particle, orientation, Vec3::Zero(), plane.normal);
  sim.set_time_step(s.setup.time_step_fraction * sim.rayleigh_time());
  const auto frame_steps =
      std::max<std::size_t>(1, static_cast<std::size_t>(std::llround(1.0 / (s.frame_rate * sim.time_step()))));

  const auto& body = sim.clumps();
  auto& wall = sim.walls()[0];
  bool approach_done = !approaching;
  const Vec3 placed = wall.to_reference(body.position[0]);
  // Settled: at least settle_time on the level plate and then until the stalk is at rest (a stalk
  // laid on a ridge of its spheres rocks onto a face first); the tilt starts from there.
  const double at_rest = 1e-6 * particle.mass.mass * 9.81 * particle.diameter;  // [J]
  while (sim.time() < s.settle_time || (sim.kinetic_energy() > at_rest && sim.time() < 10.0 * s.settle_time + 1.0))
    sim.run(frame_steps);
  wall.motion.start_time = sim.time();
  // From here on the stalk is followed in the plate's frame: displacement and rotation relative
  // to the plate, as a camera fixed to the plate would see them.
  const Vec3 start = wall.to_reference(body.position[0]);
  const Quaternion start_orientation = wall.rotation.conjugate() * body.orientation[0];
  trial.settle_displacement = (start - placed).norm();
  const double radius = 0.5 * particle.diameter;

  bool moving = false;
  double onset_time = 0.0;
  for (;;) {
    sim.run(frame_steps);
    const Vec3 normal = wall.rotation * plane.normal;
    const double angle = std::acos(std::clamp(normal.z(), -1.0, 1.0));  // the goniometer
    if (!approach_done && angle >= s.approach_angle) {
      wall.motion.angular_velocity = Vec3(0.0, s.tilt_rate, 0.0);
      approach_done = true;
    }
    const double travel = (wall.to_reference(body.position[0]) - start).norm();
    const Vec3 axis = stalk_axis(sim, 0, particle);
    const Vec3 omega = body.angular_velocity(0) - wall.angular_velocity(sim.time());
    trial.max_axial_spin = std::max(trial.max_axial_spin, std::abs(omega.dot(axis)));
    if (!moving && travel > s.slip_threshold) {
      moving = true;
      onset_time = sim.time();
      trial.onset_angle = angle;
      trial.friction = std::tan(angle);  // eq. (8)
    }
    if (moving && (travel > s.classify_distance || sim.time() - onset_time > s.classify_time)) {
      const Quaternion relative = (wall.rotation.conjugate() * body.orientation[0]) * start_orientation.conjugate();
      const Vec3 axis_in_plate = wall.rotation.conjugate() * axis;
      trial.rolled_fraction = radius * std::abs(twist_about(relative, axis_in_plate)) / travel;
      trial.motion = trial.rolled_fraction > s.roll_fraction ? "roll" : "slip";
      break;
    }
    if (!moving && angle > s.max_angle) break;
    if (on_progress) on_progress(std::clamp(angle / s.max_angle, 0.0, 1.0));
  }
  trial.simulated_time = sim.time();
  return trial;
}

}  // namespace incline

namespace {

LabResult run(const config::Table& config, RunContext& ctx) {
  const auto s = incline::read_settings(config);
  ctx.config_read();

  Progress progress("incline", ctx.show_progress);
  std::vector<incline::Trial> trials;
  for (int k = 0; k < s.repeats; ++k) {
    const std::uint64_t seed = splitmix64(splitmix64(ctx.seed) + static_cast<std::uint64_t>(k));
    trials.push_back(incline::run_trial(s, seed, ctx.threads, [&](double f) {
      progress.update((k + f) / s.repeats, "repeat " + std::to_string(k + 1) + "/" + std::to_string(s.repeats));
    }));
  }
  progress.finish();

  LabResult r;
  r.quantity = "static friction coefficient stalk-steel";
  r.symbol = "mu_s";
  r.equation = "eq. (8): mu_s = tan(gamma) at slip onset";
  r.input = s.setup.stalk_steel.sliding_friction;
  r.has_input = true;
  r.inputs = s.setup.inputs();
  r.inputs["plate"] = {{"orientation", s.orientation},
                       {"orientation_jitter_deg", s.orientation_jitter / degree},
                       {"approach_angle_deg", s.approach_angle / degree},
                       {"approach_rate_deg_per_s", s.approach_rate / degree},
                       {"tilt_rate_deg_per_s", s.tilt_rate / degree},
                       {"max_angle_deg", s.max_angle / degree},
                       {"settle_time", s.settle_time}};
  r.inputs["detection"] = {{"frame_rate", s.frame_rate},
                           {"slip_threshold_mm", 1e3 * s.slip_threshold},
                           {"classify_distance_mm", 1e3 * s.classify_distance},
                           {"roll_fraction", s.roll_fraction}};

  std::ostringstream csv;
  csv << "repeat,diameter_factor,length_factor,yaw_deg,motion,onset_angle_deg,tan_onset_angle,rolled_fraction,"
         "max_axial_spin_rad_per_s,settle_displacement_mm,simulated_time_s\n";
  std::vector<double> roll_angles;
  int slips = 0, rolls = 0, none = 0;
  for (std::size_t k = 0; k < trials.size(); ++k) {
    const auto& t = trials[k];
    csv << k + 1 << ',' << t.diameter_factor << ',' << t.length_factor << ',' << t.yaw / degree << ',' << t.motion
        << ',' << (t.motion == "none" ? std::nan("") : t.onset_angle / degree) << ','
        << (t.motion == "none" ? std::nan("") : t.friction) << ',' << t.rolled_fraction << ',' << t.max_axial_spin
        << ',' << 1e3 * t.settle_displacement << ',' << t.simulated_time << '\n';
    if (t.motion == "slip") {
      ++slips;
      r.samples.push_back(t.friction);
    } else if (t.motion == "roll") {
      ++rolls;
      roll_angles.push_back(t.onset_angle / degree);
    } else {
      ++none;
    }
  }
  r.details["slipped"] = slips;
  r.details["rolled"] = rolls;
  r.details["did_not_move"] = none;
  r.details["note"] =
      "samples are the repeats that slid; a repeat that rolled (its twist about its own axis covers more than "
      "roll_fraction of its travel) measures rolling, not sliding friction, and is reported apart";
  if (!roll_angles.empty()) {
    r.details["roll_onset_angle_deg"] = summarise(roll_angles);
    std::vector<double> tangents;
    for (double a : roll_angles) tangents.push_back(std::tan(a * degree));
    r.details["roll_onset_tangent"] = summarise(tangents);
  }
  std::vector<double> slip_angles;
  for (double mu : r.samples) slip_angles.push_back(std::atan(mu) / degree);
  if (!slip_angles.empty()) {
    r.details["slip_angle_deg"] = summarise(slip_angles);
    // The camera sees slip only once the stalk has moved slip_threshold: for a rigid block with
    // Coulomb friction on a plate tilting at w from gamma_c, a = g w t / cos(gamma_c), so
    // d = g w t^3 / (6 cos(gamma_c)) and the reading is late by w t. Taking it off leaves what the
    // multi-sphere contact itself does.
    const double critical = std::atan(r.input), g = 9.81;
    const double lag = s.tilt_rate * std::cbrt(6.0 * s.slip_threshold * std::cos(critical) / (g * s.tilt_rate));
    const double mean_angle = r.details["slip_angle_deg"]["mean"].get<double>() * degree;
    r.details["detection_lag_deg"] = lag / degree;
    r.details["lag_corrected_mu_s"] = std::tan(mean_angle - lag);
  }
  r.details["input_angle_deg"] = std::atan(r.input) / degree;
  ctx.write_artefact("incline_trials.csv", csv.str());

  std::ostringstream gp;
  gp << "set datafile separator ','\n"
        "set title 'Inclined plate (section 2.3.4): plate angle at onset per repeat'\n"
        "set xlabel 'repeat'\nset ylabel 'plate angle at onset [deg]'\nset key bottom right\nset grid\n"
        "set xrange [0:"
     << s.repeats + 1 << "]\n"
     << "plot 'incline_trials.csv' using 1:(strcol(5) eq 'slip' ? $6 : 1/0) with points pt 7 ps 1.5 title 'slip', "
        "'' using 1:(strcol(5) eq 'roll' ? $6 : 1/0) with points pt 9 ps 1.5 title 'roll', "
     << std::atan(r.input) / degree << " with lines dt 2 lw 2 title 'atan(input mu_s)'\n";
  ctx.plot("incline_angles.png", gp.str());
  return r;
}

}  // namespace

const LabTestRegistration incline_registration{"incline", "Static friction on a tilting steel plate (2.3.4, eq. 8)",
                                               "lab/incline.toml", run};

}  // namespace calbench::lab
