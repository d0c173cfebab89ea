#include "bench/lab/restitution.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <sstream>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

#include "bench/paper/paper_data.hpp"
#include "bench/particle/stalk_template.hpp"
#include "dem/contact/contact_law.hpp"
#include "dem/integrate/time_step.hpp"
#include "dem/particles/insertion.hpp"
#include "dem/simulation.hpp"
#include "imaging/image_file.hpp"
#include "imaging/line_fit.hpp"
#include "imaging/preprocess.hpp"
#include "common/number_text.hpp"

namespace calbench::lab::restitution {
namespace {

using dem::Quaternion;
using dem::Vec3;
using imaging::render::Sphere;

constexpr double gravity = 9.81;  // [m/s^2] the simulation's and the experimenter's g

std::string format(const char* fmt, double a) { return common::printf_text(fmt, a); }

// The spheres of clump 0 as the renderer wants them, taken back by `behind` seconds along their
// velocities: the step that crosses a frame's time overshoots it by up to one time step, which at
// 2.4 m/s and a 10 us step is 0.1 px, enough to spoil the curvature of a 10-frame fit.
std::vector<Sphere> spheres_of(const dem::Simulation& sim, double behind) {
  const auto& c = sim.clumps();
  const auto& s = sim.spheres();
  std::vector<Sphere> out;
  for (std::size_t i = c.first_sphere[0]; i < c.first_sphere[0] + c.sphere_count[0]; ++i) {
    const Vec3 x = s.position[i] - behind * s.velocity[i];
    out.push_back({{x.x(), x.y(), x.z()}, s.radius[i]});
  }
  return out;
}

double rotational_energy(const dem::ClumpStore& c) {
  const Vec3& l = c.body_angular_momentum[0];
  return 0.5 * l.cwiseProduct(l).cwiseQuotient(c.principal_inertia[0]).sum();
}

// A monochrome frame, as a high-speed camera delivers it: rendered, to luminance, sensor noise.
cv::Mat shoot(const std::vector<Sphere>& spheres, const Settings& s, const imaging::render::Camera& camera,
              cv::RNG& noise) {
  cv::Mat gray = imaging::to_grayscale(imaging::render::render(as_seen(spheres, s), camera));
  if (s.noise_gray > 0) {
    cv::Mat n(gray.size(), CV_16S);
    noise.fill(n, cv::RNG::NORMAL, 0.0, s.noise_gray);
    cv::Mat sum;
    gray.convertTo(sum, CV_16S);
    sum += n;
    sum.convertTo(gray, CV_8U);  // saturating
  }
  return gray;
}

bool in_view(const std::vector<Sphere>& spheres, const Settings& s, const imaging::render::Camera& camera) {
  for (const auto& sphere : as_seen(spheres, s)) {
    const cv::Point2d p = imaging::render::project(sphere.centre, camera);
    const double r = sphere.radius * camera.width_px / camera.field_width;
    if (p.x + r >= 0 && p.x - r <= camera.width_px && p.y + r >= 0 && p.y - r <= camera.height_px) return true;
  }
  return false;
}

}  // namespace

Settings read_settings(const config::Table& config) {
  Settings s;
  const auto paper = paper::load_paper_data();
  const auto& t1 = paper.table1;
  s.repeats = static_cast<int>(config.integer("repeats"));
  if (s.repeats < 1 || s.repeats > 100000)
    throw std::invalid_argument(config.where("repeats") + ": key 'repeats': expected 1 to 100000 drops, got " +
                                std::to_string(s.repeats));

  const auto particle = config.table("particle");
  s.shape = particle.choice("shape", {"stalk", "sphere"}, "stalk");
  s.stalk = calbench::particle::load_stalk_template(particle.string("template"));
  s.level = particle.string("level");
  s.stalk.level(s.level);  // throws naming the level
  // L/d times this factor at the same volume (L x f^(2/3), d x f^(-1/3)): the aspect-ratio effect
  // of the gap diagnosis; 1 keeps the template's 20 x 10 mm (section 2.2.2).
  const double aspect = particle.number_in("aspect_ratio_factor", 0.25, 4.0, 1.0);
  s.stalk.length *= std::pow(aspect, 2.0 / 3.0);
  s.stalk.diameter *= std::pow(aspect, -1.0 / 3.0);
  s.orientation = particle.choice("orientation", {"random", "flat", "upright"}, "random");
  s.random_size = particle.boolean("random_size", true);
  s.sphere_radius = 1e-3 * particle.number_in("sphere_radius_mm", 0.1, 100.0);

  const auto material = config.table("material");
  s.particle_material = {"stalk", material.number_in("particle_density", 1.0, 1e5, t1.stalk_density),
                         material.number_in("particle_youngs_modulus", 1e3, 1e13, t1.stalk_youngs_modulus),
                         material.number_in("particle_poisson_ratio", 0.0, 0.49, t1.stalk_poisson_ratio)};
  s.plate_material = {"steel", material.number_in("plate_density", 1.0, 1e5, t1.steel_density),
                      material.number_in("plate_youngs_modulus", 1e3, 1e13, t1.steel_youngs_modulus),
                      material.number_in("plate_poisson_ratio", 0.0, 0.49, t1.steel_poisson_ratio)};
  s.youngs_modulus_factor = material.number_in("youngs_modulus_factor", 1e-6, 1.0);

  const auto contact = config.table("contact");
  s.pair.restitution = contact.number_in("restitution", 0.01, 1.0, t1.stalk_steel_restitution);
  s.pair.sliding_friction = contact.number_in("sliding_friction", 0.0, 10.0, t1.stalk_steel_static_friction);
  s.pair.rolling_friction = contact.number_in("rolling_friction", 0.0, 1.0, t1.stalk_steel_rolling_friction);
  s.normal = contact.string("normal", "hertz");
  s.damping = contact.string("damping", "hertz_mindlin");
  s.tangential = contact.string("tangential", "mindlin");
  s.rolling = contact.string("rolling", "edem_standard");
  s.clump_mass = read_clump_mass(contact);
  {
    dem::contact::ContactLaw probe;  // unknown model names fail here, before any simulation
    try {
      dem::contact::select_model(probe, "normal", s.normal);
      dem::contact::select_model(probe, "damping", s.damping);
      dem::contact::select_model(probe, "tangential", s.tangential);
      dem::contact::select_model(probe, "rolling", s.rolling);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(contact.where() + ": [contact]: " + e.what());
    }
  }
  s.time_step_fraction = contact.number_in("time_step_fraction", 1e-3, 1.0);

  const auto drop = config.table("drop");
  s.drop_height = 1e-3 * drop.number_in("height_mm", 1.0, 10000.0);
  s.record_after_impact = drop.number_in("record_after_impact", 0.005, 10.0);

  const auto camera = config.table("camera");
  s.frame_rate = camera.number_in("frame_rate", 1.0, 1e7);
  s.camera_distance = 1e-3 * camera.number_in("distance_mm", 10.0, 1e5);
  s.perspective = camera.boolean("perspective", true);
  s.width_px = static_cast<int>(camera.number_in("width_px", 16, 20000));
  s.height_px = static_cast<int>(camera.number_in("height_px", 16, 20000));
  s.field_width = 1e-3 * camera.number_in("field_width_mm", 1.0, 1e5);
  s.optical_axis_height = 1e-3 * camera.number_in("optical_axis_height_mm", -1e4, 1e4);
  s.supersampling = static_cast<int>(camera.number_in("supersampling", 1, 8));
  s.noise_gray = camera.number_in("noise_gray", 0.0, 50.0);

  const auto tracking = config.table("tracking");
  s.centroid.threshold = imaging::Threshold::parse(tracking.string("threshold", "otsu"), tracking.where("threshold"));
  s.centroid.min_area_px = tracking.number_in("min_area_px", imaging::track::min_area_spec.minimum,
                                              imaging::track::min_area_spec.maximum);
  s.flight.gravity = gravity;
  s.flight.acceleration_tolerance =
      tracking.number_in("acceleration_tolerance", imaging::track::acceleration_tolerance_spec.minimum,
                         imaging::track::acceleration_tolerance_spec.maximum);
  s.flight.fit_frames = static_cast<int>(tracking.integer("fit_frames"));
  s.flight.settle_frames = static_cast<int>(tracking.integer("settle_frames"));
  s.flight.min_fit_frames = std::min(4, s.flight.fit_frames);
  s.flight.fit_gravity = tracking.boolean("fit_gravity", true);
  s.flight.plate_height = 0.0;  // the plate's surface line is in the picture: the calibration's z = 0
  s.flight.validate(tracking.where());
  s.velocity = tracking.choice("velocity", {"speed", "vertical"}, "speed");
  s.axis_min_elongation = tracking.number_in("axis_min_elongation", 1.0, 10.0, 1.3);
  return s;
}

imaging::render::Camera camera_of(const Settings& s) {
  imaging::render::Camera c;
  c.direction = {0.0, 1.0, 0.0};
  c.field_width = s.field_width;
  c.width_px = s.width_px;
  c.height_px = s.height_px;
  c.supersampling = s.supersampling;
  c.look_at = {0.0, 0.0, s.optical_axis_height};
  return c;
}

std::vector<Sphere> as_seen(const std::vector<Sphere>& spheres, const Settings& s) {
  if (!s.perspective) return spheres;
  const auto axis = camera_of(s).look_at;
  std::vector<Sphere> out;
  out.reserve(spheres.size());
  for (const auto& sphere : spheres) {
    const double depth = sphere.centre[1] - axis[1];
    const double scale = s.camera_distance / (s.camera_distance + depth);
    out.push_back({{axis[0] + (sphere.centre[0] - axis[0]) * scale, sphere.centre[1],
                    axis[2] + (sphere.centre[2] - axis[2]) * scale},
                   sphere.radius * scale});
  }
  return out;
}

double angular_velocity(const std::vector<double>& times, const std::vector<double>& angles,
                        const std::vector<double>& elongation, double min_elongation, int* frames_used) {
  std::vector<double> t, theta;
  for (std::size_t i = 0; i < times.size(); ++i) {
    if (!(elongation[i] >= min_elongation)) continue;
    double a = angles[i];
    if (!theta.empty()) a += M_PI * std::round((theta.back() - a) / M_PI);
    t.push_back(times[i]);
    theta.push_back(a);
  }
  if (frames_used) *frames_used = static_cast<int>(t.size());
  if (t.size() < 3) return NAN;
  return imaging::fit_line(t, theta).slope;
}

double equation7(double rebound_velocity, double approach_velocity, double length, double radius) {
  const double aspect = length / radius;
  return std::sqrt(rebound_velocity * rebound_velocity * (57.0 + aspect * aspect) /
                   (48.0 * approach_velocity * approach_velocity));
}

Drop run_drop(const Settings& s, std::uint64_t seed, int threads, Film* film) {
  std::mt19937_64 rng(seed);
  Drop d;
  dem::clump::ClumpShape shape;
  dem::clump::MassProperties mass;
  if (s.shape == "sphere") {
    shape.centres = {Vec3::Zero()};
    shape.radii = {s.sphere_radius};
    mass = dem::clump::mass_properties(shape, s.particle_material.density);
    d.radius = s.sphere_radius;
    d.length = 2.0 * s.sphere_radius;
  } else {
    dem::particle::SizeFactors f{1.0, 1.0};
    if (s.random_size) f = dem::particle::draw_size(s.stalk.size_law, rng);
    const auto p = dem::particle::build_stalk(s.stalk, s.stalk.level(s.level), f.diameter, f.length);
    shape = p.shape;
    // build_stalk weighs the union at the template's density; mass and moments scale with it.
    mass = p.mass;
    const double k = s.particle_material.density / s.stalk.density;
    mass.mass *= k;
    mass.inertia *= k;
    mass.principal_moments *= k;
    d.size_factor = f.diameter;
    d.length = p.length;
    d.radius = 0.5 * p.diameter;
  }
  // The spheres at the two ends of the stalk's axis (shape z): the true axis the camera should see.
  std::size_t axis_low = 0, axis_high = 0;
  for (std::size_t k = 0; k < shape.centres.size(); ++k) {
    if (shape.centres[k].z() < shape.centres[axis_low].z()) axis_low = k;
    if (shape.centres[k].z() > shape.centres[axis_high].z()) axis_high = k;
  }
  const bool has_axis = s.shape == "stalk" && axis_low != axis_high;
  Quaternion orientation = Quaternion::Identity();  // shape frame z (the stalk's axis) vertical
  if (s.orientation == "random") orientation = dem::particles::random_orientation(rng);
  if (s.orientation == "flat") orientation = Quaternion(Eigen::AngleAxisd(0.5 * M_PI, Vec3::UnitY()));
  const Vec3 axis = orientation * Vec3::UnitZ();
  d.axis_tilt_deg = std::asin(std::min(1.0, std::abs(axis.z()))) * 180.0 / M_PI;
  d.frame_phase = std::uniform_real_distribution<double>(0.0, 1.0)(rng);

  dem::material::PairTable table;
  table.add_material(s.particle_material);
  table.add_material(s.plate_material);
  for (const auto& [a, b] : {std::pair{"stalk", "steel"}, {"stalk", "stalk"}, {"steel", "steel"}})
    table.set_pair(a, b, s.pair);
  table.scale_moduli(s.youngs_modulus_factor);
  dem::contact::ContactLaw law;
  dem::contact::select_model(law, "normal", s.normal);
  dem::contact::select_model(law, "damping", s.damping);
  dem::contact::select_model(law, "tangential", s.tangential);
  dem::contact::select_model(law, "rolling", s.rolling);
  dem::Simulation sim(table, law);
  sim.set_threads(threads);
  sim.set_clump_contact_mass(s.clump_mass);
  dem::walls::Wall plate;
  plate.shape = dem::walls::Plane{};
  plate.material = 1;
  sim.add_wall(plate);
  double lowest = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < shape.radii.size(); ++i)
    lowest = std::min(lowest, (orientation * (shape.centres[i] - mass.centre)).z() - shape.radii[i]);
  sim.add_clump(shape, mass, 0, Vec3(0.0, 0.0, s.drop_height - lowest), orientation, Vec3::Zero(), Vec3::Zero());

  // Time step: the paper's fraction of the Rayleigh time, refused if it cannot resolve the impact
  // of the smallest sphere alone (shorter than the whole particle's, so on the safe side).
  const double rayleigh = sim.rayleigh_time();
  sim.set_time_step(s.time_step_fraction * rayleigh);
  {
    const double r = *std::min_element(shape.radii.begin(), shape.radii.end());
    const auto& mixed = sim.pair_table().pair(0, 1);
    const double m = s.particle_material.density * 4.0 / 3.0 * M_PI * r * r * r;
    const double t_c = dem::integrate::hertz_contact_time(m, r, mixed.effective_youngs_modulus,
                                                          std::sqrt(2.0 * gravity * s.drop_height));
    const auto check = dem::integrate::check_time_step(sim.time_step(), rayleigh, t_c);
    if (!check.stable)
      throw std::invalid_argument("restitution: contact.time_step_fraction = " + std::to_string(s.time_step_fraction) +
                                  " is unusable: " + check.reason);
  }
  d.time_step = sim.time_step();

  const auto camera = camera_of(s);
  const double pixel = s.field_width / s.width_px;
  cv::RNG noise(splitmix64(seed ^ 0x5eed));
  // Contacts are one impact if the flight between them is too short for the camera to see
  // settle_frames free-flight stencils (each spans two frame intervals).
  const double frame_interval = 1.0 / s.frame_rate, settle = (s.flight.settle_frames + 2) * frame_interval;
  double next_frame = d.frame_phase * frame_interval;
  const double fall_time = std::sqrt(2.0 * s.drop_height / gravity);
  double end_time = 2.0 * fall_time + 1.0;  // until the first contact says otherwise

  // Truth: the state just before the first contact and at each release of the impact cluster
  // (contacts that start within `settle` of the previous release, as the camera groups them).
  bool touching = false, cluster_closed = false;
  double first_contact = -1.0, last_release = -1.0;
  Vec3 v_before = Vec3::Zero(), v_after = Vec3::Zero();
  double energy_before = 0.0, energy_after = 0.0, rotation_after = 0.0;
  const auto& c = sim.clumps();
  const double m = c.mass[0];
  Vec3 omega_after = Vec3::Zero();
  while (sim.time() < end_time) {
    const Vec3 v_previous = c.velocity[0];
    const double rotation_previous = rotational_energy(c);
    sim.step();
    ++d.steps;
    const int contacts = static_cast<int>(sim.wall_contact_count());
    if (contacts > 0 && !touching) {
      if (first_contact < 0) {
        first_contact = sim.time() - sim.time_step();
        v_before = v_previous;
        energy_before = 0.5 * m * v_previous.squaredNorm() + rotation_previous;
        end_time = first_contact + s.record_after_impact;
      } else if (sim.time() - last_release > settle) {
        cluster_closed = true;  // a second bounce, not part of this impact
      }
      if (!cluster_closed) ++d.contact_events;
    }
    if (contacts > 0 && !cluster_closed) d.max_sphere_contacts = std::max(d.max_sphere_contacts, contacts);
    if (contacts == 0 && touching && !cluster_closed) {
      last_release = sim.time();
      v_after = c.velocity[0];
      rotation_after = rotational_energy(c);
      omega_after = c.angular_velocity(0);
      energy_after = 0.5 * m * v_after.squaredNorm() + rotation_after;
    }
    touching = contacts > 0;

    if (sim.time() + 0.5 * sim.time_step() >= next_frame) {
      const double behind = sim.time() - next_frame;
      const auto spheres = spheres_of(sim, behind);
      if (film) {
        film->times.push_back(next_frame);
        film->frames.push_back(spheres);
      }
      if (in_view(spheres, s, camera)) {
        const auto blob = imaging::track::find_centroid(shoot(spheres, s, camera, noise), s.centroid);
        if (blob.found && !blob.touches_edge) {
          // The known scale at the drop plane: pixel size and the plate's row (the camera's calibration).
          const double x = camera.look_at[0] + (blob.centroid.x - 0.5 * s.width_px) * pixel;
          const double z = camera.look_at[2] - (blob.centroid.y - 0.5 * s.height_px) * pixel;
          // The lower edge of the lowest object row: where the particle meets the plate line.
          const double bottom = camera.look_at[2] - (blob.box.y + blob.box.height - 0.5 * s.height_px) * pixel;
          d.track.push_back({next_frame, x, z, bottom});
          d.frame_times.push_back(next_frame);
          d.true_x.push_back(c.position[0].x() - behind * c.velocity[0].x());
          d.true_z.push_back(c.position[0].z() - behind * c.velocity[0].z());
          d.camera_axis_angle.push_back(blob.orientation_rad);
          d.camera_elongation.push_back(blob.elongation);
          const auto& lo = spheres[axis_low].centre;
          const auto& hi = spheres[axis_high].centre;
          double phi = std::atan2(hi[2] - lo[2], hi[0] - lo[0]);  // picture right = +x, up = +z
          phi -= M_PI * std::round(phi / M_PI);                  // an axis: mod pi, into [-pi/2, pi/2]
          d.true_axis_angle.push_back(phi);
        }
      }
      next_frame += frame_interval;
    }
  }
  if (first_contact < 0)
    throw std::runtime_error("restitution: the particle never reached the plate within " + format("%.3g", end_time) +
                             " s");
  if (last_release < 0)
    throw Unmeasured("restitution: the particle was still on the plate " +
                             format("%.3g", s.record_after_impact) + " s after the impact (no rebound to measure)");
  d.true_impact_time = first_contact;
  d.impact_duration = last_release - first_contact;
  d.rotation_share = energy_after > 0 ? rotation_after / energy_after : 0.0;
  d.true_energy_e = std::sqrt(energy_after / energy_before);
  if (s.velocity == "speed") {
    d.true_approach = v_before.norm();
    d.true_rebound = v_after.norm();
  } else {
    d.true_approach = std::abs(v_before.z());
    d.true_rebound = std::abs(v_after.z());
  }
  d.true_ratio = d.true_rebound / d.true_approach;
  d.true_ratio_in_plane = std::hypot(v_after.x(), v_after.z()) / std::hypot(v_before.x(), v_before.z());
  d.true_e7 = equation7(d.true_rebound, d.true_approach, d.length, d.radius);

  d.frames_tracked = static_cast<int>(d.track.size());
  try {
    d.bounce = imaging::track::analyse_bounce(d.track, s.flight, "drop with seed " + std::to_string(seed));
  } catch (const std::invalid_argument& e) {
    throw Unmeasured(e.what());
  }
  const auto& b = d.bounce;
  d.frames_excluded = static_cast<int>(b.impact_last - b.impact_first + 1);
  d.contact_stencils = static_cast<int>(b.contact_stencils);
  d.fits_meet = b.fits_meet;
  d.timed_by_plate = b.timed_by_plate;
  d.camera_impact_time = b.touch_time;
  d.camera_release_time = b.release_time;
  d.true_release_time = last_release;
  d.camera_g_approach = -b.approach.acceleration();
  d.camera_g_rebound = -b.rebound.acceleration();
  d.camera_rms_px = std::hypot(b.approach.rms_z, b.rebound.rms_z) / std::sqrt(2.0) / pixel;
  if (s.velocity == "speed") {
    d.camera_approach = b.approach_speed();
    d.camera_rebound = b.rebound_speed();
  } else {
    d.camera_approach = std::abs(b.approach_vz);
    d.camera_rebound = std::abs(b.rebound_vz);
  }
  d.camera_ratio = d.camera_rebound / d.camera_approach;
  d.camera_e7 = equation7(d.camera_rebound, d.camera_approach, d.length, d.radius);
  if (has_axis) {
    // The rebound's fitted frames: free flight after the impact, where the rotation is steady.
    const std::size_t first = b.rebound.first, last = b.rebound.first + b.rebound.count;
    const auto slice = [&](const std::vector<double>& v) {
      return std::vector<double>(v.begin() + static_cast<long>(first), v.begin() + static_cast<long>(last));
    };
    const auto times = slice(d.frame_times), elongation = slice(d.camera_elongation);
    d.camera_angular_velocity = std::abs(
        angular_velocity(times, slice(d.camera_axis_angle), elongation, s.axis_min_elongation, &d.angle_frames));
    d.true_angular_velocity_in_plane =
        std::abs(angular_velocity(times, slice(d.true_axis_angle), elongation, s.axis_min_elongation));
    d.true_angular_velocity_y = std::abs(omega_after.y());
    d.true_angular_velocity = omega_after.norm();
  }
  return d;
}

namespace {

nlohmann::json summary_of(const std::vector<Drop>& drops, double Drop::*field) {
  std::vector<double> v;
  for (const auto& d : drops) v.push_back(d.*field);
  return summarise(v);
}

// Over the drops whose value is finite (a sphere, or a stalk seen end-on all through the rebound,
// has no axis angle).
nlohmann::json finite_summary(const std::vector<Drop>& drops, double Drop::*field) {
  std::vector<double> v;
  for (const auto& d : drops)
    if (std::isfinite(d.*field)) v.push_back(d.*field);
  return summarise(v);
}

nlohmann::json values_of(const std::vector<Drop>& drops, double Drop::*field) {
  std::vector<double> v;
  for (const auto& d : drops) v.push_back(d.*field);
  return v;
}

// Per drop, null where not measured (JSON has no NaN).
nlohmann::json finite_values(const std::vector<Drop>& drops, double Drop::*field) {
  nlohmann::json v = nlohmann::json::array();
  for (const auto& d : drops) v.push_back(std::isfinite(d.*field) ? nlohmann::json(d.*field) : nlohmann::json(nullptr));
  return v;
}

std::string drops_csv(const std::vector<Drop>& drops, const std::vector<std::uint64_t>& seeds) {
  std::ostringstream o;
  o.precision(8);
  o << "seed,size_factor,length_m,radius_m,axis_tilt_deg,frame_phase,camera_approach_m_s,camera_rebound_m_s,"
       "camera_ratio,camera_e7,true_approach_m_s,true_rebound_m_s,true_ratio,true_ratio_in_plane,true_e7,"
       "true_energy_e,rotation_share,contact_events,max_sphere_contacts,impact_duration_s,camera_impact_time_s,"
       "true_impact_time_s,camera_release_time_s,true_release_time_s,camera_g_approach,camera_g_rebound,"
       "camera_rms_px,frames_tracked,frames_excluded,fits_meet,timed_by_plate,camera_angular_velocity_rad_s,"
       "true_angular_velocity_in_plane_rad_s,true_angular_velocity_y_rad_s,true_angular_velocity_rad_s,angle_frames\n";
  for (std::size_t i = 0; i < drops.size(); ++i) {
    const auto& d = drops[i];
    o << seeds[i] << ',' << d.size_factor << ',' << d.length << ',' << d.radius << ',' << d.axis_tilt_deg << ','
      << d.frame_phase << ',' << d.camera_approach << ',' << d.camera_rebound << ',' << d.camera_ratio << ','
      << d.camera_e7 << ',' << d.true_approach << ',' << d.true_rebound << ',' << d.true_ratio << ','
      << d.true_ratio_in_plane << ',' << d.true_e7 << ',' << d.true_energy_e << ',' << d.rotation_share << ','
      << d.contact_events << ',' << d.max_sphere_contacts << ',' << d.impact_duration << ',' << d.camera_impact_time
      << ',' << d.true_impact_time << ',' << d.camera_release_time << ',' << d.true_release_time << ','
      << d.camera_g_approach << ',' << d.camera_g_rebound << ','
      << d.camera_rms_px << ',' << d.frames_tracked << ',' << d.frames_excluded << ',' << (d.fits_meet ? 1 : 0)
      << ',' << (d.timed_by_plate ? 1 : 0) << ',' << d.camera_angular_velocity << ','
      << d.true_angular_velocity_in_plane << ',' << d.true_angular_velocity_y << ',' << d.true_angular_velocity << ','
      << d.angle_frames << '\n';
  }
  return o.str();
}

// The filmed drop: camera points (with the part each played), true centre, for the trajectory plot.
void trajectory_rows(std::ostringstream& o, const Drop& d, const std::string& lead) {
  const auto& b = d.bounce;
  for (std::size_t i = 0; i < d.track.size(); ++i) {
    const char* part = "unused";
    if (i >= b.approach.first && i < b.approach.first + b.approach.count) part = "approach";
    else if (i >= b.rebound.first && i < b.rebound.first + b.rebound.count) part = "rebound";
    else if (i >= b.impact_first && i <= b.impact_last) part = "impact";
    o << lead << d.track[i].time << ',' << d.track[i].x << ',' << d.track[i].z << ',' << d.true_x[i] << ','
      << d.true_z[i] << ',' << part << '\n';
  }
}

std::string trajectory_csv(const Drop& d) {
  std::ostringstream o;
  o.precision(9);
  o << "time_s,camera_x_m,camera_z_m,true_x_m,true_z_m,part\n";
  trajectory_rows(o, d, "");
  return o.str();
}

// Every drop's tracked centroid beside the true centre of mass, one row per tracked frame.
std::string tracks_csv(const std::vector<Drop>& drops) {
  std::ostringstream o;
  o.precision(9);
  o << "drop,time_s,camera_x_m,camera_z_m,true_x_m,true_z_m,part\n";
  for (std::size_t k = 0; k < drops.size(); ++k) trajectory_rows(o, drops[k], std::to_string(k) + ",");
  return o.str();
}

std::string quadratic_gnuplot(const char* name, const imaging::track::Quadratic& q) {
  std::ostringstream o;
  o.precision(12);
  // t in ms, height in mm
  o << name << "(t) = 1e3 * (" << q.c0 << " + (t/1e3 - " << q.t_mid << ") * (" << q.c1 << " + " << q.c2 << " * (t/1e3 - "
    << q.t_mid << ")))\n";
  return o.str();
}

std::string trajectory_plot(const Drop& d) {
  const auto& b = d.bounce;
  std::ostringstream o;
  o.precision(9);
  const double t_first = d.track[b.approach.first].time * 1e3, t_last = d.track[b.rebound.first + b.rebound.count - 1].time * 1e3;
  const double tc = b.touch_time * 1e3, tr = b.release_time * 1e3;
  o << "set datafile separator ','\nset key top right\nset grid\n"
    << "set title 'Filmed drop: centroid height, free-flight fits, touch (dashed) and release (dotted)'\n"
    << "set xlabel 'time after release [ms]'\nset ylabel 'centroid height above the plate [mm]'\n"
    << quadratic_gnuplot("pre", b.approach.z) << quadratic_gnuplot("post", b.rebound.z)
    << "set arrow from " << tc << ", graph 0 to " << tc << ", graph 1 nohead dt 2 lc rgb 'gray40'\n"
    << "set arrow from " << tr << ", graph 0 to " << tr << ", graph 1 nohead dt 3 lc rgb 'gray40'\n"
    << "set xrange [" << t_first - 10 << ":" << t_last + 10 << "]\n"
    << "plot 'trajectory.csv' skip 1 using ($1*1e3):($5*1e3) with lines lw 1 lc rgb 'gray60' title 'true centre of mass',"
    << " '' skip 1 using ($1*1e3):(strcol(6) eq 'approach' ? $3*1e3 : NaN) with points pt 7 ps 0.8 lc rgb '#1f77b4' title 'camera: approach frames',"
    << " '' skip 1 using ($1*1e3):(strcol(6) eq 'rebound' ? $3*1e3 : NaN) with points pt 7 ps 0.8 lc rgb '#d62728' title 'camera: rebound frames',"
    << " '' skip 1 using ($1*1e3):(strcol(6) eq 'impact' || strcol(6) eq 'unused' ? $3*1e3 : NaN) with points pt 6 ps 0.8 lc rgb 'black' title 'camera: not fitted',"
    << " [" << t_first << ":" << tc << "] pre(x) lw 2 lc rgb '#1f77b4' title sprintf('approach fit, V_0 = %.3f m/s', "
    << d.camera_approach << "),"
    << " [" << tr << ":" << t_last << "] post(x) lw 2 lc rgb '#d62728' title sprintf('rebound fit, V_i = %.3f m/s', "
    << d.camera_rebound << ")\n";
  return o.str();
}

std::string restitution_plot(double input) {
  std::ostringstream o;
  o << "set datafile separator ','\nset key outside bottom center horizontal maxrows 2\nset grid\n"
    << "set title 'Restitution per drop against the stalk axis tilt at release'\n"
    << "set xlabel 'axis tilt from the horizontal at release [deg]'\nset ylabel 'e'\n"
    << "set xrange [-2:92]\n"
    << "plot 'drops.csv' skip 1 using 5:10 with points pt 7 lc rgb '#1f77b4' title 'eq. (7), camera',"
    << " '' skip 1 using 5:15 with points pt 6 ps 1.5 lc rgb '#1f77b4' title 'eq. (7), true velocities',"
    << " '' skip 1 using 5:9 with points pt 5 lc rgb '#2ca02c' title 'V_i/V_0, camera',"
    << " '' skip 1 using 5:13 with points pt 4 ps 1.5 lc rgb '#2ca02c' title 'V_i/V_0, true',"
    << " '' skip 1 using 5:16 with points pt 9 lc rgb '#d62728' title 'sqrt(E_{out}/E_{in}), true',"
    << " " << input << " with lines dt 2 lc rgb 'black' title 'contact input e'\n";
  return o.str();
}

// Crops of the frames around the impact side by side, and a stroboscopic picture (the darkest value
// of every frame at each pixel, i.e. the particle at every frame) of the whole filmed flight.
void write_frames(const Settings& s, const Drop& d, const Film& film, RunContext& ctx) {
  const auto camera = camera_of(s);
  cv::RNG noise(12345);
  const double pixel = s.field_width / s.width_px;
  auto frame_at = [&](double t) -> const std::vector<Sphere>* {
    for (std::size_t i = 0; i < film.times.size(); ++i)
      if (std::abs(film.times[i] - t) < 1e-9) return &film.frames[i];
    return nullptr;
  };
  auto to_px = [&](const imaging::track::TrackedPoint& p) {
    return cv::Point(static_cast<int>(0.5 * s.width_px + (p.x - camera.look_at[0]) / pixel),
                     static_cast<int>(0.5 * s.height_px - (p.z - camera.look_at[2]) / pixel));
  };
  const auto& b = d.bounce;
  const int half = std::max(40, static_cast<int>(2.0 * d.length / pixel));
  const cv::Rect frame_rect(0, 0, s.width_px, s.height_px);
  std::vector<cv::Mat> tiles;
  const long first = std::max<long>(0, static_cast<long>(b.impact_first) - 4);
  const long last = std::min<long>(static_cast<long>(d.track.size()) - 1, static_cast<long>(b.impact_last) + 4);
  for (long i = first; i <= last; ++i) {
    const auto* spheres = frame_at(d.track[static_cast<std::size_t>(i)].time);
    if (!spheres) continue;
    const cv::Mat frame = shoot(*spheres, s, camera, noise);
    const cv::Point c = to_px(d.track[static_cast<std::size_t>(i)]);
    cv::Rect window(c.x - half, c.y - half, 2 * half, 2 * half);
    window &= frame_rect;
    cv::Mat tile(2 * half, 2 * half, CV_8U, cv::Scalar(255));
    frame(window).copyTo(tile(cv::Rect(0, 0, window.width, window.height)));
    cv::cvtColor(tile, tile, cv::COLOR_GRAY2BGR);
    cv::putText(tile, format("%.1f ms", 1e3 * d.track[static_cast<std::size_t>(i)].time), {4, 2 * half - 6},
                cv::FONT_HERSHEY_SIMPLEX, 0.4, {0, 0, 200}, 1, cv::LINE_AA);
    cv::rectangle(tile, {0, 0, 2 * half, 2 * half}, {128, 128, 128});
    tiles.push_back(tile);
    if (i == static_cast<long>(b.impact_first)) {
      imaging::write_image_atomically(ctx.out / "frame_impact.png", frame);
      ctx.artefacts.push_back("frame_impact.png");
    }
  }
  if (!tiles.empty()) {
    cv::Mat montage;
    cv::hconcat(tiles, montage);
    imaging::write_image_atomically(ctx.out / "montage.png", montage);
    ctx.artefacts.push_back("montage.png");
  }
  cv::Mat strobe(s.height_px, s.width_px, CV_8U, cv::Scalar(255));
  cv::Rect region;
  for (const auto& p : d.track) {
    const auto* spheres = frame_at(p.time);
    if (!spheres) continue;
    cv::min(strobe, shoot(*spheres, s, camera, noise), strobe);
    const cv::Point c = to_px(p);
    const cv::Rect r(c.x - half, c.y - half, 2 * half, 2 * half);
    region = region.area() == 0 ? r : (region | r);
  }
  region &= frame_rect;
  if (region.area() > 0) {
    imaging::write_image_atomically(ctx.out / "strobe.png", strobe(region).clone());
    ctx.artefacts.push_back("strobe.png");
  }
}

}  // namespace

LabResult run(const config::Table& config, RunContext& ctx) {
  const Settings s = read_settings(config);
  ctx.config_read();

  Progress progress("restitution", ctx.show_progress);
  std::vector<Drop> drops;
  std::vector<std::uint64_t> seeds;
  std::vector<std::string> unmeasured;
  Film film;
  bool filmed = false;
  std::size_t filmed_index = 0;
  for (int k = 0; k < s.repeats; ++k) {
    const std::uint64_t seed = splitmix64(splitmix64(ctx.seed) + static_cast<std::uint64_t>(k));
    Film attempt;
    try {
      drops.push_back(run_drop(s, seed, ctx.threads, filmed ? nullptr : &attempt));
      seeds.push_back(seed);
      if (!filmed) {
        film = std::move(attempt);
        filmed = true;
        filmed_index = drops.size() - 1;
      }
    } catch (const Unmeasured& e) {
      unmeasured.push_back(e.what());
    }
    progress.update(static_cast<double>(k + 1) / s.repeats,
                    drops.empty() ? std::string() : "last e(7) = " + format("%.3f", drops.back().camera_e7));
  }
  progress.finish();
  if (drops.empty())
    throw std::runtime_error("restitution: none of the " + std::to_string(s.repeats) +
                             " drops could be measured; the first: " + unmeasured.front());

  ctx.write_artefact("drops.csv", drops_csv(drops, seeds));
  ctx.write_artefact("tracks.csv", tracks_csv(drops));
  ctx.plot("restitution.png", restitution_plot(s.pair.restitution));
  const Drop& shown = drops[filmed_index];
  ctx.write_artefact("trajectory.csv", trajectory_csv(shown));
  ctx.plot("trajectory.png", trajectory_plot(shown));
  write_frames(s, shown, film, ctx);

  LabResult r;
  r.quantity = "coefficient of restitution, stalk on steel (eq. 7 from the filmed drop)";
  r.symbol = "e";
  r.unit = "";
  r.equation = "eq. (7)";
  for (const auto& d : drops) r.samples.push_back(d.camera_e7);
  r.input = s.pair.restitution;
  r.has_input = true;

  const double aspect = shown.length / shown.radius;
  r.inputs = {
      {"particle",
       {{"shape", s.shape}, {"template", s.stalk.name}, {"level", s.level}, {"orientation", s.orientation},
        {"random_size", s.random_size}, {"sphere_radius", s.sphere_radius}}},
      {"particle_material",
       {{"density", s.particle_material.density}, {"youngs_modulus", s.particle_material.youngs_modulus},
        {"poisson_ratio", s.particle_material.poisson_ratio}}},
      {"plate_material",
       {{"density", s.plate_material.density}, {"youngs_modulus", s.plate_material.youngs_modulus},
        {"poisson_ratio", s.plate_material.poisson_ratio}}},
      {"youngs_modulus_factor", s.youngs_modulus_factor},
      {"simulated_youngs_moduli", {s.particle_material.youngs_modulus * s.youngs_modulus_factor,
                                   s.plate_material.youngs_modulus * s.youngs_modulus_factor}},
      {"contact",
       {{"restitution", s.pair.restitution}, {"sliding_friction", s.pair.sliding_friction},
        {"rolling_friction", s.pair.rolling_friction}, {"normal", s.normal}, {"damping", s.damping},
        {"tangential", s.tangential}, {"rolling", s.rolling},
        {"clump_mass", clump_mass_name(s.clump_mass)}, {"time_step_fraction", s.time_step_fraction}}},
      {"drop_height", s.drop_height},
      {"camera",
       {{"frame_rate", s.frame_rate}, {"distance", s.camera_distance}, {"perspective", s.perspective},
        {"width_px", s.width_px}, {"height_px", s.height_px}, {"pixel_size", s.field_width / s.width_px},
        {"supersampling", s.supersampling}, {"noise_gray", s.noise_gray}}},
      {"tracking",
       {{"threshold", s.centroid.threshold.to_string()}, {"acceleration_tolerance", s.flight.acceleration_tolerance},
        {"fit_frames", s.flight.fit_frames}, {"settle_frames", s.flight.settle_frames},
        {"fit_gravity", s.flight.fit_gravity}, {"velocity", s.velocity},
        {"axis_min_elongation", s.axis_min_elongation}}}};

  std::vector<double> error7, error_ratio, error_in_plane, steps;
  for (const auto& d : drops) {
    error7.push_back(d.camera_e7 - d.true_e7);
    error_ratio.push_back(d.camera_ratio - d.true_ratio);
    error_in_plane.push_back(d.camera_ratio - d.true_ratio_in_plane);
    steps.push_back(static_cast<double>(d.steps));
  }
  const double factor = std::sqrt((57.0 + aspect * aspect) / 48.0);
  auto& det = r.details;
  det["drops_measured"] = drops.size();
  det["drops_unmeasured"] = unmeasured.size();
  det["unmeasured_reasons"] = unmeasured;
  det["camera_velocity_ratio"] = summary_of(drops, &Drop::camera_ratio);
  det["true_velocity_ratio"] = summary_of(drops, &Drop::true_ratio);
  det["true_velocity_ratio_in_plane"] = summary_of(drops, &Drop::true_ratio_in_plane);
  det["true_equation7"] = summary_of(drops, &Drop::true_e7);
  det["true_energy_restitution"] = summary_of(drops, &Drop::true_energy_e);
  det["rotation_share_of_rebound_energy"] = summary_of(drops, &Drop::rotation_share);
  det["camera_error_equation7"] = summarise(error7);
  det["camera_error_velocity_ratio"] = summarise(error_ratio);
  // Against what one camera can see at best (the true velocity's picture-plane components): the
  // error of the tracking, the fits and the perspective alone, without the unseen depth component.
  if (s.velocity == "speed") det["camera_error_velocity_ratio_in_plane"] = summarise(error_in_plane);
  det["camera_rebound_angular_velocity"] = finite_summary(drops, &Drop::camera_angular_velocity);
  det["camera_rebound_angular_velocity"]["note"] =
      "[rad/s] |slope| of the unwrapped major-axis angle of the blob (second image moments) over the rebound's fitted "
      "frames, frames with elongation >= tracking.axis_min_elongation only; n: drops with at least 3 such frames";
  det["true_rebound_angular_velocity_in_plane"] = finite_summary(drops, &Drop::true_angular_velocity_in_plane);
  det["true_rebound_angular_velocity_y"] = finite_summary(drops, &Drop::true_angular_velocity_y);
  det["true_rebound_angular_velocity"] = finite_summary(drops, &Drop::true_angular_velocity);
  {
    std::vector<double> error;
    for (const auto& d : drops)
      if (std::isfinite(d.camera_angular_velocity) && std::isfinite(d.true_angular_velocity_in_plane))
        error.push_back(d.camera_angular_velocity - d.true_angular_velocity_in_plane);
    det["camera_error_rebound_angular_velocity"] = summarise(error);
  }
  det["camera_fitted_gravity_approach"] = summary_of(drops, &Drop::camera_g_approach);
  det["camera_fitted_gravity_rebound"] = summary_of(drops, &Drop::camera_g_rebound);
  det["camera_rms_residual_px"] = summary_of(drops, &Drop::camera_rms_px);
  det["impact_duration_s"] = summary_of(drops, &Drop::impact_duration);
  {
    std::vector<double> events, spheres;
    for (const auto& d : drops) {
      events.push_back(d.contact_events);
      spheres.push_back(d.max_sphere_contacts);
    }
    det["contact_events"] = summarise(events);
    det["max_sphere_contacts"] = summarise(spheres);
  }
  det["equation7_factor"] = factor;
  det["equation7_factor_note"] =
      "eq. (7) = sqrt((57 + l^2/r^2) / 48) x V_i/V_0; l/r = " + format("%.3g", aspect) + " gives " +
      format("%.4f", factor) + ": a particle that rebounds without turning is reported " +
      format("%.1f", 100.0 * (factor - 1.0)) + "% above its velocity ratio";
  det["time_step"] = shown.time_step;
  det["steps_per_drop"] = summarise(steps);
  det["per_drop"] = {{"camera_e7", values_of(drops, &Drop::camera_e7)},
                     {"camera_ratio", values_of(drops, &Drop::camera_ratio)},
                     {"true_e7", values_of(drops, &Drop::true_e7)},
                     {"true_ratio", values_of(drops, &Drop::true_ratio)},
                     {"true_energy_e", values_of(drops, &Drop::true_energy_e)},
                     {"rotation_share", values_of(drops, &Drop::rotation_share)},
                     {"axis_tilt_deg", values_of(drops, &Drop::axis_tilt_deg)},
                     {"size_factor", values_of(drops, &Drop::size_factor)},
                     {"camera_angular_velocity", finite_values(drops, &Drop::camera_angular_velocity)},
                     {"true_angular_velocity_in_plane", finite_values(drops, &Drop::true_angular_velocity_in_plane)}};
  return r;
}

const LabTestRegistration registration{"restitution",
                                       "Stalk-steel restitution by a filmed drop, eq. (7) (2.3.3)",
                                       "lab/restitution.toml", run};

}  // namespace calbench::lab::restitution
