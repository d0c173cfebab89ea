#pragma once
// Static friction coefficient by the inclined plane (`calbench run incline`), section 2.3.4 of
// the paper (Liu et al., cotton stalk DEM calibration, open access): a stalk lies on a steel
// plate that tilts slowly; the plate angle gamma at which the stalk starts to move relative to
// the plate gives mu_s = tan(gamma), eq. (8). Across the slope a cylinder rolls before it
// slides: such a repeat is reported as rolling (with the stalk's spin about its own axis), not
// as a friction measurement.
//
// Also here: the single stalk on a steel plate as both plate tests (this one and the rolling
// test, bench/lab/rolling.hpp) read it from their configs.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench/config/strict_toml.hpp"
#include "dem/particle/stalk.hpp"
#include "dem/simulation.hpp"

namespace calbench::lab {

/// One stalk particle, the steel plate and their contact, read from the config tables (the same
/// keys as the restitution test's, so one override file serves all plate tests):
///   [particle]  template (file or embedded name), level, random_size; size_min_factor,
///               size_max_factor (the template's size law unless set)
///   [material]  particle_density, particle_youngs_modulus, particle_poisson_ratio, plate_density,
///               plate_youngs_modulus, plate_poisson_ratio: Table 1 unless set; youngs_modulus_factor
///               (multiplies the stalk's E: the time-scale knob)
///   [contact]   restitution, sliding_friction, rolling_friction (stalk-steel, Table 1 unless set);
///               normal, damping, tangential, rolling, cohesion (model names, dem/contact/; cohesion
///               "none" unless set); surface_energy (JKR gamma of the stalk-steel pair, 0 unless set);
///               time_step_fraction (of the Rayleigh time of the smallest sphere)
/// Material 0 is the stalk, material 1 the steel.
struct StalkOnSteel {
  dem::particle::StalkTemplate stalk;
  dem::particle::Level level;
  dem::particle::StalkParticle unit;  ///< the level built at size factor 1 (scaled for each repeat)
  dem::material::Material stalk_material, steel;
  dem::material::PairParameters stalk_steel;
  dem::contact::ContactLaw law;
  double youngs_modulus_factor = 1.0;  ///< [1] already applied to stalk_material
  double time_step_fraction = 0.2;     ///< [1] of the Rayleigh time
  bool random_size = true;             ///< size factors from the template's size law, else 1

  /// A Simulation with the two materials and the law, no bodies yet.
  dem::Simulation simulation() const;
  /// The particle of one repeat: size factors drawn from the size law (one factor: `unit` scaled;
  /// independent factors: built anew, which for the layered levels takes a second or more).
  dem::particle::StalkParticle draw_particle(std::mt19937_64& rng) const;
  /// What went in, for result.json.
  nlohmann::json inputs() const;
};

StalkOnSteel read_stalk_on_steel(const config::Table& root);

/// Adds `particle` as a clump turned by `orientation` (cylinder frame -> space), resting with its
/// lowest sphere touching the plane through `plane_point` with unit normal `plane_normal`, its
/// centre of mass above `plane_point`. Returns the clump index.
std::size_t place_on_plane(dem::Simulation& sim, const dem::particle::StalkParticle& particle,
                           const dem::Quaternion& orientation, const dem::Vec3& plane_point,
                           const dem::Vec3& plane_normal);

/// The cylinder axis of clump `c` in space, for a clump added from `particle`.
dem::Vec3 stalk_axis(const dem::Simulation& sim, std::size_t c, const dem::particle::StalkParticle& particle);

/// Rotation angle about unit `axis` of the rotation `q` (its twist component), in (-pi, pi].
double twist_about(const dem::Quaternion& q, const dem::Vec3& axis);

namespace incline {

/// The procedure (data/lab/incline.toml).
struct Settings {
  StalkOnSteel setup;
  int repeats = 10;                     ///< 2.3.4: 10
  std::string orientation = "along";    ///< stalk axis "along" the slope (slides) or "across" it (rolls)
  double orientation_jitter = 0.0;      ///< [rad] uniform +- yaw about the plate normal
  double approach_angle = 0.0;          ///< [rad] reached at approach_rate, then tilt_rate
  double approach_rate = 0.0;           ///< [rad/s] from level (where the stalk settles)
  double tilt_rate = 0.0;               ///< [rad/s] the measuring rate
  double max_angle = 0.0;               ///< [rad] a repeat that has not moved by then is "none"
  double settle_time = 0.0;             ///< [s] at least, on the level plate, then until at rest
  double frame_rate = 510.0;            ///< [1/s] how often the camera and goniometer are read
  double slip_threshold = 1e-4;         ///< [m] displacement relative to the plate that is onset
  double classify_distance = 2e-3;      ///< [m] travel after which slip/roll is decided
  double classify_time = 0.5;           ///< [s] or this long after onset, whichever first
  double roll_fraction = 0.5;           ///< [1] rolled distance / travel above which it is "roll"
};

Settings read_settings(const config::Table& root);

/// One repeat.
struct Trial {
  double diameter_factor = 1.0, length_factor = 1.0;
  double yaw = 0.0;                  ///< [rad] jitter drawn
  std::string motion = "none";       ///< "slip", "roll" or "none" (nothing moved up to max_angle)
  double onset_angle = 0.0;          ///< [rad] plate angle at onset
  double friction = 0.0;             ///< [1] tan(onset_angle), eq. (8)
  double rolled_fraction = 0.0;      ///< [1] R |twist about the axis| / travel, at classification
  double max_axial_spin = 0.0;       ///< [rad/s] largest |omega . axis| up to classification
  double settle_displacement = 0.0;  ///< [m] how far it moved on the plate while settling
  double simulated_time = 0.0;       ///< [s]
};

/// Runs one repeat: its particle, jitter and placement from `seed`. `on_progress` gets the
/// fraction of the tilt range covered.
Trial run_trial(const Settings& settings, std::uint64_t seed, int threads,
                const std::function<void(double)>& on_progress = {});

}  // namespace incline
}  // namespace calbench::lab
