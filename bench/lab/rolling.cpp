#include "bench/lab/rolling.hpp"

#include <gsl/gsl_fit.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <random>
#include <sstream>
#include <stdexcept>

#include "bench/lab/lab_test.hpp"

namespace calbench::lab::rolling {

using dem::Quaternion;
using dem::Vec3;

namespace {

constexpr double degree = M_PI / 180.0;
constexpr double gravity = 9.81;  // [m/s^2] the simulation's g (dem::Simulation's default)

double rotational_energy(const dem::ClumpStore& c, std::size_t k) {
  const Vec3& l = c.body_angular_momentum[k];
  return 0.5 * l.cwiseProduct(l).cwiseQuotient(c.principal_inertia[k]).sum();
}

// Distance along the slope at which the spheres touch the plane: the largest distance of a
// sphere's lowest point from the axis, i.e. the radius the stalk rolls on.
double rolling_radius(const dem::particle::StalkParticle& p) {
  const Vec3 axis = p.mass.principal_axes.col(0);  // ascending moments: the smallest is the axial one
  double r = 0.0;
  for (std::size_t k = 0; k < p.shape.radii.size(); ++k) {
    const Vec3 d = p.shape.centres[k] - p.mass.centre;
    r = std::max(r, (d - d.dot(axis) * axis).norm() + p.shape.radii[k]);
  }
  return r;
}

}  // namespace

Settings read_settings(const config::Table& root) {
  Settings s;
  s.setup = read_stalk_on_steel(root);
  s.repeats = static_cast<int>(root.integer("repeats"));
  if (s.repeats < 1 || s.repeats > 100000)
    throw std::invalid_argument(root.where("repeats") + ": key 'repeats': expected 1 to 100000 per angle, got " +
                                std::to_string(s.repeats));
  const auto plane = root.table("plane");
  for (double a : plane.numbers("angles_deg")) {
    if (!(a > 0.5 && a < 89.5))
      throw std::invalid_argument(plane.where("angles_deg") +
                                  ": key 'plane.angles_deg': expected angles between 0.5 and 89.5 deg, got " +
                                  std::to_string(a));
    s.angles.push_back(a * degree);
  }
  if (s.angles.size() < 2)
    throw std::invalid_argument(plane.where("angles_deg") +
                                ": key 'plane.angles_deg': expected at least 2 angles for the straight-line fit");
  s.length = 1e-3 * plane.number_in("length_mm", 1.0, 1e5);
  s.orientation_jitter = plane.number_in("orientation_jitter_deg", 0.0, 45.0) * degree;
  const auto camera = root.table("camera");
  s.frame_rate = camera.number_in("frame_rate", 10.0, 1e7);
  const auto stop = root.table("stop");
  s.max_time = stop.number_in("max_time", 0.01, 1000.0);
  s.rest_speed = 1e-3 * stop.number_in("rest_speed_mm_per_s", 0.0, 1e4);
  s.rest_time = stop.number_in("rest_time", 0.001, 100.0);
  return s;
}

Trial run_trial(const Settings& s, double angle, std::uint64_t seed, int threads,
                const std::function<void(double)>& on_progress) {
  std::mt19937_64 rng(seed);
  Trial t;
  t.angle = angle;
  const auto particle = s.setup.draw_particle(rng);
  t.diameter_factor = particle.diameter_factor;
  t.length_factor = particle.length_factor;
  t.yaw = std::uniform_real_distribution<double>(-s.orientation_jitter, s.orientation_jitter)(rng);
  const double spin = std::uniform_real_distribution<double>(0.0, 2.0 * M_PI)(rng);

  dem::Simulation sim = s.setup.simulation();
  sim.set_threads(threads);
  // The plane through the origin, falling towards +x: normal (sin, 0, cos), down-slope
  // direction (cos, 0, -sin). Gravity stays vertical, so U is the real potential drop.
  const Vec3 normal(std::sin(angle), 0.0, std::cos(angle));
  const Vec3 down(std::cos(angle), 0.0, -std::sin(angle));
  dem::walls::Plane plane;
  plane.normal = normal;
  plane.u = down;
  dem::walls::Wall wall;
  wall.shape = plane;
  wall.material = 1;
  sim.add_wall(wall);
  // Axis across the slope (y), yawed about the normal, turned about itself at random.
  const Quaternion tilt(Eigen::AngleAxisd(angle, Vec3::UnitY()));
  const Quaternion orientation = tilt * Quaternion(Eigen::AngleAxisd(t.yaw, Vec3::UnitZ())) *
                                 Quaternion(Eigen::AngleAxisd(-M_PI / 2, Vec3::UnitX())) *
                                 Quaternion(Eigen::AngleAxisd(spin, Vec3::UnitZ()));
  place_on_plane(sim, particle, orientation, Vec3::Zero(), normal);
  sim.set_time_step(s.setup.time_step_fraction * sim.rayleigh_time());
  const double frame = 1.0 / s.frame_rate;
  const auto& body = sim.clumps();
  const Vec3 start = body.position[0];
  t.mass = body.mass[0];
  t.potential = t.mass * gravity * s.length * std::sin(angle);

  // Frames: time and the centroid as the camera sees it (looking along y: the x-z plane).
  std::deque<std::pair<double, Vec3>> frames{{0.0, start}};
  double previous_rotational = 0.0;  // at the frame before the last
  double resting_since = -1.0;
  std::size_t done_steps = 0;
  for (int k = 1;; ++k) {
    const auto target = static_cast<std::size_t>(std::llround(k * frame / sim.time_step()));
    sim.run(target - done_steps);
    done_steps = target;
    Vec3 x = body.position[0];
    x.y() = 0.0;
    const double rotational = rotational_energy(body, 0);
    frames.emplace_back(sim.time(), x);
    if (frames.size() > 3) frames.pop_front();
    const double travel = (body.position[0] - start).dot(down);
    t.travel = travel;
    t.time = sim.time();
    if (travel >= s.length) {
      // Speed at the bottom: the parabola through the last three frames, differentiated where its
      // along-slope coordinate crosses L (linear interpolation of the crossing time).
      const auto& [t0, x0] = frames[0];
      const auto& [t1, x1] = frames[1];
      const auto& [t2, x2] = frames[2];
      const double s1 = (x1 - start).dot(down), s2 = (x2 - start).dot(down);
      const double crossing = s2 > s1 ? t1 + (s.length - s1) / (s2 - s1) * (t2 - t1) : t2;
      const Vec3 velocity = x0 * ((2 * crossing - t1 - t2) / ((t0 - t1) * (t0 - t2))) +
                            x1 * ((2 * crossing - t0 - t2) / ((t1 - t0) * (t1 - t2))) +
                            x2 * ((2 * crossing - t0 - t1) / ((t2 - t0) * (t2 - t1)));
      t.speed = velocity.norm();
      // The rotational energy at the same instant, interpolated between the two frames.
      t.rotational = previous_rotational + (rotational - previous_rotational) * (crossing - t1) / (t2 - t1);
      t.reached = true;
      break;
    }
    previous_rotational = rotational;
    const double speed = body.velocity[0].norm();
    if (speed < s.rest_speed && sim.time() > s.rest_time) {
      if (resting_since < 0) resting_since = sim.time();
      if (sim.time() - resting_since > s.rest_time) break;
    } else {
      resting_since = -1.0;
    }
    if (sim.time() > s.max_time) break;
    if (on_progress) on_progress(std::clamp(travel / s.length, 0.0, 1.0));
  }
  t.kinetic = 0.5 * t.mass * t.speed * t.speed;
  if (!t.reached) t.rotational = rotational_energy(body, 0);
  t.loss_ratio = (t.potential - t.kinetic) / t.potential;  // eq. (9)
  t.loss_ratio_with_rotation = (t.potential - t.kinetic - t.rotational) / t.potential;
  const Vec3 axis = stalk_axis(sim, 0, particle);
  const double roll_speed = std::abs(body.angular_velocity(0).dot(axis)) * rolling_radius(particle);
  t.slip_ratio = roll_speed > 0 ? body.velocity[0].norm() / roll_speed - 1.0 : 0.0;
  return t;
}

LineFit fit_line(const std::vector<double>& x, const std::vector<double>& y) {
  if (x.size() != y.size() || x.size() < 3)
    throw std::invalid_argument("straight-line fit: expected at least 3 (x, y) points, got " +
                                std::to_string(std::min(x.size(), y.size())));
  LineFit f;
  f.n = x.size();
  double cov00, cov01, cov11, sumsq;
  if (gsl_fit_linear(x.data(), 1, y.data(), 1, x.size(), &f.intercept, &f.slope, &cov00, &cov01, &cov11, &sumsq) != 0 ||
      !std::isfinite(f.slope))
    throw std::invalid_argument("straight-line fit: the x values are all equal");
  f.intercept_standard_error = std::sqrt(cov00);
  f.slope_standard_error = std::sqrt(cov11);
  double mean = 0.0;
  for (double v : y) mean += v;
  mean /= static_cast<double>(y.size());
  double total = 0.0;
  for (double v : y) total += (v - mean) * (v - mean);
  f.r2 = total > 0 ? 1.0 - sumsq / total : 1.0;
  return f;
}

Prediction predict_smooth_roller(double mass, double axial_inertia, double radius, double rolling_friction,
                                 double torque_radius) {
  const double k = mass * radius * radius / (mass * radius * radius + axial_inertia);
  return {k * rolling_friction * torque_radius / radius, 1.0 - k, k};
}

namespace {

nlohmann::json fit_json(const LineFit& f) {
  return {{"slope", f.slope},
          {"slope_standard_error", f.slope_standard_error},
          {"intercept", f.intercept},
          {"intercept_standard_error", f.intercept_standard_error},
          {"r2", f.r2},
          {"n", f.n}};
}

LabResult run(const config::Table& config, RunContext& ctx) {
  const auto s = read_settings(config);
  ctx.config_read();

  Progress progress("rolling", ctx.show_progress);
  std::vector<Trial> trials;
  const std::size_t total = s.angles.size() * static_cast<std::size_t>(s.repeats);
  for (std::size_t a = 0; a < s.angles.size(); ++a) {
    for (int k = 0; k < s.repeats; ++k) {
      const std::size_t index = a * static_cast<std::size_t>(s.repeats) + static_cast<std::size_t>(k);
      const std::uint64_t seed = splitmix64(splitmix64(ctx.seed) + index);
      Trial t = run_trial(s, s.angles[a], seed, ctx.threads, [&](double f) {
        progress.update((static_cast<double>(index) + f) / static_cast<double>(total),
                        std::to_string(static_cast<int>(std::lround(s.angles[a] / degree))) + " deg, repeat " +
                            std::to_string(k + 1));
      });
      t.repeat = k;
      trials.push_back(t);
    }
  }
  progress.finish();

  // eq. (9): C_f against cot(theta), over the rolls that reached the bottom.
  std::vector<double> x, y, y_rotation;
  std::ostringstream csv;
  csv << "angle_deg,cot_angle,repeat,diameter_factor,length_factor,yaw_deg,reached,time_s,travel_mm,mass_kg,"
         "speed_m_per_s,potential_J,kinetic_J,rotational_J,loss_ratio,loss_ratio_with_rotation,slip_ratio\n";
  std::size_t stopped = 0;
  for (const auto& t : trials) {
    const double cot = 1.0 / std::tan(t.angle);
    csv << t.angle / degree << ',' << cot << ',' << t.repeat + 1 << ',' << t.diameter_factor << ',' << t.length_factor
        << ',' << t.yaw / degree << ',' << (t.reached ? 1 : 0) << ',' << t.time << ',' << 1e3 * t.travel << ','
        << t.mass << ',' << t.speed << ',' << t.potential << ',' << t.kinetic << ',' << t.rotational << ','
        << (t.reached ? t.loss_ratio : std::nan("")) << ','
        << (t.reached ? t.loss_ratio_with_rotation : std::nan("")) << ',' << t.slip_ratio << '\n';
    if (!t.reached) {
      ++stopped;
      continue;
    }
    x.push_back(cot);
    y.push_back(t.loss_ratio);
    y_rotation.push_back(t.loss_ratio_with_rotation);
  }
  ctx.write_artefact("rolling_trials.csv", csv.str());

  LabResult r;
  r.quantity = "rolling friction coefficient stalk-steel";
  r.symbol = "mu_r";
  r.equation = "eq. (9): slope of C_f = (U - E_k)/U against cot(theta)";
  r.input = s.setup.stalk_steel.rolling_friction;
  r.has_input = true;
  r.inputs = s.setup.inputs();
  std::vector<double> angles_deg;
  for (double a : s.angles) angles_deg.push_back(a / degree);
  r.inputs["plane"] = {{"angles_deg", angles_deg},
                       {"length_mm", 1e3 * s.length},
                       {"orientation_jitter_deg", s.orientation_jitter / degree}};
  r.inputs["repeats_per_angle"] = s.repeats;
  r.inputs["camera"] = {{"frame_rate", s.frame_rate}};
  r.details["stopped"] = stopped;
  r.details["reached"] = x.size();
  r.details["kinetic_energy"] = "translational only, E_k = m v_s^2 / 2, as eq. (9) and the text under it define it";

  // One sample per repeat index: the slope over the angles of that series (the pooled slope is
  // their mean when every roll reached the bottom), so sd and n describe repeat-to-repeat spread.
  for (int k = 0; k < s.repeats; ++k) {
    std::vector<double> xs, ys;
    for (const auto& t : trials)
      if (t.repeat == k && t.reached) {
        xs.push_back(1.0 / std::tan(t.angle));
        ys.push_back(t.loss_ratio);
      }
    if (xs.size() >= 3) r.samples.push_back(fit_line(xs, ys).slope);
  }
  if (x.size() >= 3) {
    const LineFit fit = fit_line(x, y);
    r.details["fit"] = fit_json(fit);
    r.details["fit_with_rotation"] = fit_json(fit_line(x, y_rotation));
    std::ostringstream gp;
    gp << "set datafile separator ','\n"
          "set title 'Rolling down a steel plane (section 2.3.5): C_f against cot(theta), eq. (9)'\n"
          "set xlabel 'cot(theta)'\nset ylabel 'C_f = (U - E_k) / U'\nset key top left\nset grid\n"
          "fit_line(x) = "
       << fit.intercept << " + " << fit.slope << " * x\n"
       << "input_line(x) = " << r.input << " * x\n"
       << "plot 'rolling_trials.csv' using 2:15 with points pt 7 ps 1 title 'C_f (eq. 9, translational E_k)', "
          "'' using 2:16 with points pt 6 ps 1 title 'with rotational energy', "
          "fit_line(x) with lines lw 2 title sprintf('fit: C_f = %.3f + %.3f cot(theta), R^2 = %.3f', "
       << fit.intercept << ", " << fit.slope << ", " << fit.r2
       << "), input_line(x) with lines dt 2 lw 2 title 'mu_r cot(theta), input mu_r'\n";
    ctx.plot("rolling_fit.png", gp.str());
  }
  // What a smooth solid cylinder would give (the paper's expectation with eq. (9)'s E_k).
  r.details["solid_cylinder_prediction"] = {
      {"slope", 2.0 / 3.0 * r.input},
      {"intercept", 1.0 / 3.0},
      {"note", "a smooth solid cylinder rolling without slip keeps 2/3 of its energy as translation: "
               "C_f = 1/3 + 2/3 mu_r cot(theta) with E_k = m v_s^2 / 2"}};
  // Which radius the law brakes with decides what eq. (9)'s slope gives back for a stalk of spheres.
  r.details["rolling_law_note"] =
      std::holds_alternative<dem::contact::rolling::EdemStandardRolling>(s.setup.law.rolling)
          ? "EDEM's standard law brakes each contact at the distance of the contact point from the stalk's centre "
            "of mass, which for a chain of spheres lying on the plane is sqrt(x_k^2 + r^2), larger than a sphere's "
            "radius r: the slope with rotation is mu_r R / r (R the contacts' mean distance), not mu_r"
          : "the law brakes each contact at a sphere's radius (or r*): the slope with rotation is mu_r for a smooth "
            "roller";
  return r;
}

}  // namespace

const LabTestRegistration registration{"rolling", "Rolling friction down an inclined steel plane (2.3.5, eq. 9)",
                                       "lab/rolling.toml", run};

}  // namespace calbench::lab::rolling
