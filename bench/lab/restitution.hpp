#pragma once
// The restitution drop test of the paper (Liu et al., cotton stalk DEM calibration, open access),
// section 2.3.3: a stalk dropped onto a steel plate, filmed by a high-speed camera (510 fps at
// 500 mm, section 2.3.2), its centroid tracked in the frames; the approach velocity V_0 and the
// rebound velocity V_i give the coefficient of restitution by the paper's eq. (7),
//
//     e = sqrt(sum E_k,o / sum E_k,i) = sqrt(V_i^2 (57 + l^2 / r^2) / (48 V_0^2)),
//
// l the particle's length and r its radius. Eq. (7) is an energy balance: the bracket counts, on top
// of the rebound's translational energy m V_i^2 / 2, a rotational energy m V_i^2 (9 + l^2/r^2) / 96
// tied to V_i by a fixed kinematic assumption, so it returns the contact's e only for a particle
// that rebounds turning exactly that way. For a particle that does not turn (a sphere, a stalk
// dropped flat) it returns sqrt((57 + l^2/r^2) / 48) V_i / V_0: 1.127 x for l = 2 r, 1.233 x for the
// stalk's l = 4 r. So the test reports, per drop and over drops, side by side:
//  - e by eq. (7) from the camera (the paper's procedure: the result's samples);
//  - the velocity ratio V_i / V_0 from the camera (the textbook e that eq. (7) starts from);
//  - the same two from the simulation's true centroid velocities (no camera): the camera's error;
//  - sqrt(E_out / E_in) from the simulation's true kinetic energy including rotation (the left
//    side of eq. 7 computed exactly), and the share of the rebound energy that is rotation.
// The camera, the tracker (imaging/track/) and the fits know nothing of the simulation, so they
// would work unchanged on real footage.
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "bench/config/strict_toml.hpp"
#include "bench/lab/lab_test.hpp"
#include "dem/material/material.hpp"
#include "dem/particle/stalk.hpp"
#include "imaging/render/orthographic.hpp"
#include "imaging/track/centroid.hpp"
#include "imaging/track/flight.hpp"

namespace calbench::lab::restitution {

/// The drop test's resolved settings (data/lab/restitution.toml says where each default comes from).
struct Settings {
  int repeats = 20;
  // particle
  std::string shape = "stalk";          ///< "stalk" (a clump of the template's level) or "sphere"
  dem::particle::StalkTemplate stalk;   ///< from the template file
  std::string level = "medium";
  std::string orientation = "random";   ///< "random" (uniform rotation), "flat" (axis horizontal, in the picture plane), "upright"
  bool random_size = true;              ///< size factor from the template's size law; false: 1
  double sphere_radius = 5e-3;          ///< [m] for shape = "sphere"
  // materials (Table 1)
  dem::material::Material particle_material{"stalk", 326.0, 4.34e9, 0.35};
  dem::material::Material plate_material{"steel", 7850.0, 2.06e11, 0.30};
  double youngs_modulus_factor = 0.01;  ///< [1] every material's E (PairTable::scale_moduli, the time-scale knob)
  dem::material::PairParameters pair{0.56, 0.62, 0.16, 0.0, 0.0};
  std::string normal = "hertz", damping = "hertz_mindlin", tangential = "mindlin", rolling = "edem_standard";
  dem::ClumpContactMass clump_mass = dem::ClumpContactMass::body;  ///< contact.clump_mass
  double time_step_fraction = 0.2;      ///< [1] of the Rayleigh time (paper 2.4.2)
  // procedure
  double drop_height = 0.3;             ///< [m] of the particle's lowest point above the plate at release
  double record_after_impact = 0.08;    ///< [s] filmed after the first contact
  // camera
  double frame_rate = 510.0;            ///< [1/s]
  double camera_distance = 0.5;         ///< [m] from the drop plane, for the perspective
  bool perspective = true;              ///< pinhole scale d / (d + depth) per sphere; false: orthographic
  int width_px = 640, height_px = 512;
  double field_width = 0.128;           ///< [m] at the drop plane
  double optical_axis_height = 0.03;    ///< [m] above the plate: the centre of the picture
  int supersampling = 2;
  double noise_gray = 2.0;              ///< [gray] sd of Gaussian sensor noise
  // tracking and fits
  imaging::track::CentroidOptions centroid{};
  imaging::track::FlightOptions flight{};
  std::string velocity = "speed";       ///< "speed" (in the picture plane) or "vertical"
  double axis_min_elongation = 1.3;     ///< [1] least blob elongation for its axis angle to count
};

/// Reads the config (strictly; every key of data/lab/restitution.toml).
Settings read_settings(const config::Table& config);

/// The camera of the settings: side view along +y (picture right = +x), centred on the optical axis.
imaging::render::Camera camera_of(const Settings& s);

/// Spheres as the camera sees them: with `perspective`, each sphere's offset from the optical
/// axis and its radius are scaled by d / (d + y) (a pinhole at distance d in front of the drop
/// plane y = 0, exact for a sphere's centre, within r^2/d^2 for its outline), so an orthographic
/// render of the result is the pinhole picture calibrated at the drop plane.
std::vector<imaging::render::Sphere> as_seen(const std::vector<imaging::render::Sphere>& spheres, const Settings& s);

/// The rebound's angular velocity about the camera axis as a camera sees it: the least-squares
/// slope of the unwrapped axis angle theta(t) (mod pi; each frame moved by a multiple of pi to lie
/// within pi/2 of the one before) over the frames whose elongation is at least `min_elongation`
/// (below it the axis points at the camera and the angle is noise). NaN with fewer than 3 frames.
/// Aliasing: a turn of more than pi/2 between frames (800 rad/s at 510 fps) is read backwards.
double angular_velocity(const std::vector<double>& times, const std::vector<double>& angles,
                        const std::vector<double>& elongation, double min_elongation, int* frames_used = nullptr);

/// Eq. (7): e from the rebound and approach velocities and the particle's length and radius.
double equation7(double rebound_velocity, double approach_velocity, double length, double radius);

/// One drop, measured by the camera and by the simulation itself.
struct Drop {
  double length = 0, radius = 0;        ///< [m] l and r of eq. (7) (sphere: l = 2 r)
  double size_factor = 1.0;
  double axis_tilt_deg = 0.0;           ///< [deg] of the particle axis from the horizontal at release
  double frame_phase = 0.0;             ///< [1] of a frame interval, random per drop
  // camera
  double camera_approach = 0, camera_rebound = 0;  ///< [m/s] V_0, V_i by `velocity`
  double camera_ratio = 0, camera_e7 = 0;
  double camera_impact_time = 0;                   ///< [s] touch, where V_0 is taken
  double camera_release_time = 0;                  ///< [s] release, where V_i is taken
  bool timed_by_plate = false;
  double true_release_time = 0;                    ///< [s] last release of the impact
  double camera_g_approach = 0, camera_g_rebound = 0;  ///< [m/s^2] fitted accelerations
  double camera_rms_px = 0;                        ///< rms fit residual of the height, both sides
  int frames_tracked = 0, frames_excluded = 0, contact_stencils = 0;
  bool fits_meet = true;
  // truth
  double true_approach = 0, true_rebound = 0;      ///< [m/s] V_0, V_i by `velocity`, 3D speeds
  double true_ratio = 0, true_e7 = 0;
  double true_ratio_in_plane = 0;                  ///< as the camera could see it: |(v_x, v_z)| ratio
  double true_energy_e = 0;                        ///< sqrt(E_out / E_in), rotation included
  double rotation_share = 0;                       ///< [1] of the rebound's kinetic energy
  double true_impact_time = 0;                     ///< [s] first contact
  double impact_duration = 0;                      ///< [s] first contact to last release of the cluster
  int contact_events = 0;                          ///< separate touch-downs in the cluster
  int max_sphere_contacts = 0;                     ///< most spheres on the plate at once
  std::size_t steps = 0;
  double time_step = 0;
  // rotation after the rebound, about the camera's axis (stalks only; NaN when not measured)
  double camera_angular_velocity = NAN;            ///< [rad/s] |d theta/dt| of the blob's major axis
  double true_angular_velocity_in_plane = NAN;     ///< [rad/s] the same fit on the true projected axis
  double true_angular_velocity_y = NAN;            ///< [rad/s] |omega_y| at the last release (camera axis)
  double true_angular_velocity = NAN;              ///< [rad/s] |omega| at the last release
  int angle_frames = 0;                            ///< rebound frames whose blob was elongated enough
  // the film (kept when asked for)
  std::vector<double> frame_times;                 ///< [s] of tracked frames
  std::vector<imaging::track::TrackedPoint> track; ///< camera, metres
  std::vector<double> true_x, true_z;              ///< [m] centre of mass at those frames
  std::vector<double> camera_axis_angle;           ///< [rad] blob major axis at those frames (Blob::orientation_rad)
  std::vector<double> camera_elongation;           ///< [1] Blob::elongation at those frames
  std::vector<double> true_axis_angle;             ///< [rad] the stalk axis projected on the picture, same convention
  imaging::track::Bounce bounce;
};

/// Frames kept for artefacts: every frame's spheres, to re-render chosen ones.
struct Film {
  std::vector<double> times;
  std::vector<std::vector<imaging::render::Sphere>> frames;
};

/// A drop the camera could not measure (no free flight on one side of the impact, no rebound):
/// an experimenter would discard the clip and drop again.
struct Unmeasured : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Simulates and films one drop with its own seed (size, orientation and frame phase are drawn from
/// it). `film` non-null keeps the frames' spheres. `threads` for the DEM. Throws
/// Unmeasured when the camera cannot measure the bounce, std::invalid_argument for
/// settings that cannot work (a time step that does not resolve the impact).
Drop run_drop(const Settings& settings, std::uint64_t seed, int threads = 1, Film* film = nullptr);

/// The whole test (the registration's runner): repeats, artefacts and the result record.
LabResult run(const config::Table& config, RunContext& context);

}  // namespace calbench::lab::restitution
