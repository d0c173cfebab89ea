#pragma once
// The cylinder-lifting angle-of-repose test, virtual half [Liu et al., cotton stalk DEM calibration,
// open access, sections 2.4.1-2.4.2]: stalks generated at the top of a 100 mm x 200 mm steel cylinder
// standing on a chassis paved with fixed stalks, settled (1.8 s with the generation), the cylinder
// lifted at 50 mm/s so that they flow out from its bottom into a pile, run until the pile is at rest
// or 5 s. The pile is photographed along +X and +Y (imaging/render/orthographic.hpp) and measured by
// the same image pipeline as a photograph (imaging/repose_image.hpp); the mean of the views is the
// angle, as in the paper. Beside it, the angle from particle positions: the outer surface of each
// azimuthal sector, fitted with the same apex and toe rule (imaging/line_fit.hpp). measure_pile
// does all of this for a standing pile, the test's own or one read from another code's file
// (bench/lab/pile_file.hpp, `calbench pile measure`).
//
// Config: data/lab/repose.toml. `calbench run repose` registers it (repose.cpp).
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench/config/strict_toml.hpp"
#include "dem/clump/mass_properties.hpp"
#include "dem/material/material.hpp"
#include "dem/particle/stalk.hpp"
#include "dem/simulation.hpp"
#include "imaging/line_fit.hpp"
#include "imaging/repose_image.hpp"
#include "imaging/render/orthographic.hpp"
#include "imaging/threshold.hpp"

namespace calbench::lab::repose {

/// The instrument: the cameras of [views] and the rules of [measurement] (data/lab/repose.toml),
/// everything that photographs and measures a pile once it stands. `calbench pile measure` reads
/// these alone and measures a pile made by any code with them.
struct Observation {
  std::vector<std::string> views;
  /// [deg] the cameras pitched down by this angle (negative: up) instead of looking level: a tilt
  /// error of the photographs. The pixel scale stays the level camera's (field_width / width_px).
  double view_tilt_deg = 0.0;
  imaging::Threshold threshold;  ///< binarisation of the views (imaging/threshold.hpp)
  double field_width = 0.3;
  int width_px = 1500, height_px = 500, supersampling = 2;
  std::string save_stages;
  imaging::SideBand band;
  int sectors = 8;
  double bin_width = 0.002;
};

/// Reads [views] and [measurement] of a repose config (all but measurement.piles_from, which
/// belongs to the simulation), strictly: ranges named in errors.
Observation read_observation(const config::Table& config);

/// particles.buried_margin unless the config sets it (see Setup::buried_margin).
inline constexpr double default_buried_margin = 0.25;

/// Everything the test reads from its config, in SI units: the instrument and the simulation.
struct Setup : Observation {
  // contact
  std::string rolling_model = "edem_standard";
  dem::ClumpContactMass clump_mass = dem::ClumpContactMass::body;  ///< contact.clump_mass
  /// contact.rolling_arm_factor: every rolling torque's arm times this (for the constant-torque laws
  /// the same as mu_r times it). Under edem_element, 1 mm / 5.165 mm gives the coarse stalk's spheres
  /// the torque the paper stalk's 1 mm epidermis spheres get (section 2.2.2, Figure 3).
  double rolling_arm_factor = 1.0;
  /// A pair as the simulation uses it: its rolling friction times rolling_arm_factor.
  dem::material::PairParameters in_contact(dem::material::PairParameters p) const {
    p.rolling_friction *= rolling_arm_factor;
    return p;
  }
  /// "none" (the paper's Hertz-Mindlin, no cohesion) | "jkr": the simplified JKR pull-off
  /// 3/2 pi gamma r* of dem/contact/cohesion/jkr.hpp, gamma the pairs' surface_energy (moisture).
  std::string cohesion = "none";
  dem::material::PairParameters stalk_stalk, stalk_steel;
  // materials (Table 1) and the time-scale knob
  dem::material::Material stalk, steel;
  double table1_stalk_youngs_modulus = 0.0;  ///< [Pa] what Table 1 prints, for the report
  // particles
  dem::particle::StalkTemplate stalk_template;
  std::string level;
  int count = 0;
  /// particles.buried_margin: spheres buried deeper than this fraction of the stalk's smallest
  /// sphere radius are left out of the contacts (their mass stays); negative keeps all.
  double buried_margin = default_buried_margin;
  // apparatus
  double cylinder_diameter = 0.1, cylinder_height = 0.2, lift_speed = 0.05;
  std::string lifted_cylinder = "two_sided";  ///< "two_sided" exact shell | "mesh" of cylinder_sectors meshes
  int cylinder_facets = 96, cylinder_sectors = 12;
  std::string chassis = "paved";
  double chassis_diameter = 0.34;
  int chassis_attempts = 40000;
  // procedure
  double time_step_fraction = 0.2, settle_time = 1.8, total_time = 5.0;
  double insertion_interval = 0.1, insertion_depth = 0.08;
  double rest_speed = 0.005, sample_interval = 0.01, skin = 0.0015;
  bool rest_ends_phases = true;
  /// procedure.size_delivery: "as_drawn" (sizes drawn from the law up front, inserted in that
  /// order: the pile holds the declared law) | "fill_gaps" (each batch draws afresh and keeps what
  /// fits: small stalks favoured).
  std::string size_delivery = "as_drawn";
  int repeats = 1;
  /// measurement.piles_from: the folder of an earlier repose run whose piles are photographed and
  /// measured again instead of simulated ("" simulates). That run must have simulated exactly what
  /// this config asks for (its seed, fidelity, config files and every --set outside [views] and
  /// [measurement] the same; repose_run.cpp checks): only the cameras and the image rule may
  /// differ. The observation effects of the gap diagnosis (bench/gap/) probe this way.
  std::string piles_from;
  std::string piles_from_where;  ///< where the key was set, for errors
};

/// Reads the whole config (strictly: ranges named in errors); materials from Table 1 of the paper.
Setup read_setup(const config::Table& config);

/// One sphere of the final state, and whether it belongs to the pile or to the fixed chassis.
struct PileSphere {
  imaging::render::Sphere sphere;
  bool chassis = false;
};

/// The spheres of a stalk that take part in contacts: `shape` without those buried deeper than
/// `buried_margin` times its smallest sphere radius (dem/clump/buried.hpp); a negative margin
/// keeps every sphere.
dem::clump::ClumpShape contact_spheres(const dem::clump::ClumpShape& shape, double buried_margin);

/// The spheres of a pile as spheres<suffix>.csv holds them (columns x_m, y_m, z_m, radius_m and
/// chassis, 0 or 1; 17 digits, so that a pile read back renders exactly as it was) and the comment
/// line `# base_z_m = Z`, the height the profiles from positions are measured from (the chassis
/// stalks' mean top).
std::string spheres_csv(const std::vector<PileSphere>& spheres, double base_z);
/// Reads such a file: every row a sphere (chassis optional, 0 by default; a radius must be positive).
/// `base_z` gets the comment line's value, NaN without one. Throws std::invalid_argument naming the
/// file, line and column.
std::vector<PileSphere> read_spheres_csv(const std::filesystem::path& file, double& base_z);

/// One row of the kinetic-energy series.
struct Sample {
  double time;            ///< [s]
  std::string phase;      ///< "fill", "settle", "lift", "rest"
  std::size_t stalks;     ///< free (pile) stalks in the simulation
  double kinetic_energy;  ///< [J] of the free stalks, translational + rotational
  double rms_speed;       ///< [m/s] sqrt(2 KE / M)
  double lift;            ///< [m] cylinder travel
};

struct SimulationOutcome {
  std::vector<PileSphere> spheres;   ///< final state
  std::vector<Sample> series;
  std::size_t stalks_inserted = 0, stalks_removed = 0, chassis_stalks = 0;
  /// [1] the size factors of the stalks the factory inserted, in insertion order.
  std::vector<double> diameter_factors, length_factors;
  std::size_t spheres_per_stalk_max = 0, pile_spheres = 0, chassis_spheres = 0;
  std::size_t buried_per_stalk = 0;  ///< spheres of the full-size stalk left out of the contacts
  double chassis_coverage = 0.0;     ///< [1] fraction of the chassis disc covered by stalk footprints
  double chassis_top = 0.0;          ///< [m] mean height of the chassis stalks' tops (base of the pile)
  double time_step = 0.0, rayleigh_time = 0.0;  ///< [s]
  double settle_end = 0.0;           ///< [s] when the lift began
  double cleared_time = -1.0;        ///< [s] when the cylinder's bottom passed the top of the stalks (-1: never)
  double end_time = 0.0;             ///< [s]
  bool at_rest = false;              ///< ended by the rest criterion (not by total_time)
  double final_rms_speed = 0.0;      ///< [m/s]
  std::uint64_t steps = 0;
  std::size_t neighbour_list_builds = 0;
  double wall_seconds = 0.0;
};

/// The final state of repeat `repeat` (its entry of details.repeats) of an earlier run in `folder`,
/// as simulate() gave it: the spheres from spheres<suffix>.csv (written with 17 digits, so a
/// re-measured pile renders exactly as the original), the series from series<suffix>.csv and the
/// counts and times from the entry. Throws std::invalid_argument naming the file for a missing or
/// malformed one.
SimulationOutcome load_outcome(const std::filesystem::path& folder, const std::string& suffix,
                               const nlohmann::json& repeat);

/// Runs one repeat. `progress(fraction, detail)` is called now and then.
SimulationOutcome simulate(const Setup& setup, std::uint64_t seed, int threads,
                           const std::function<void(double, const std::string&)>& progress = {});

/// The angle from particle positions [our cross-check of the paper's image route]: the pile's
/// spheres are split into `sectors` azimuthal sectors around the pile's centre (mass-weighted
/// centroid in x, y); in each, the outer surface height over radial bins of `bin_width` is the
/// highest sphere top above the bin, z_i + sqrt(r_i^2 - (r - rho_i)^2), measured from `base_z`.
/// Opposite sectors form one profile (x = -r, +r) fitted by imaging::fit_profile_sides with `band`.
struct SectorFit {
  double azimuth_deg;   ///< [deg] direction of the first sector of the pair
  imaging::ProfileFit fit;
};
struct GeometricAngle {
  std::vector<SectorFit> pairs;
  double angle_deg = 0.0;  ///< mean over all sides of all pairs
  double sd_deg = 0.0;     ///< sd of the one-sided angles
  /// The azimuthal mean of the sectors' outer surface: per radial bin (centre radius [m]) that
  /// every sector reaches, the mean height above base_z [m] over the sectors and its sd [m].
  std::vector<double> profile_radius, profile_height, profile_sd;
};
GeometricAngle geometric_angle(const std::vector<imaging::render::Sphere>& pile, double base_z, int sectors,
                               double bin_width, const imaging::SideBand& band);

/// The silhouette a camera along `direction` ("+X", "+Y", "-X", "-Y") sees, computed from the
/// spheres (the highest sphere top over each horizontal bin of `bin_width`, over all depths), fitted
/// the same way: what the image pipeline should give back for the same view.
imaging::ProfileFit silhouette_angle(const std::vector<imaging::render::Sphere>& pile, const std::string& direction,
                                     double base_z, double bin_width, const imaging::SideBand& band);

/// What one view's image says of the pile in metres, through the camera's calibration
/// `metres_per_px` (the level camera's field_width / width_px; the views are orthographic, so one
/// scale serves both picture axes).
struct ViewGeometry {
  double pile_height = 0.0;  ///< [m] apex above the base line
  /// [m] half the distance between the toes of the two fitted boundary lines, where h = a + b x
  /// meets h = 0: the base of the cone the fit describes (steadier than the last pile column,
  /// which a stalk lying on the chassis moves by a stalk length).
  double base_radius = 0.0;
  double centre_px = 0.0;    ///< [px] midway between the toes: the axis the profile's radius is taken from
  /// The silhouette's surface against the distance from `centre_px`, each side on its own: per bin
  /// of `bin_width` (key: the bin's index, radius (k + 1/2) bin_width), the mean height [m] of the
  /// picture columns in it.
  std::map<long, double> left_profile, right_profile;
};
ViewGeometry view_geometry(const imaging::ReposeImageResult& measured, double metres_per_px, double bin_width);

/// One profile from several (each side of each view): per bin that all of them reach, the mean
/// height [m] and the sd between them [m] (0 for one); radius (k + 1/2) bin_width.
struct Profile {
  std::vector<double> radius, height, sd;
};
Profile combine_profiles(const std::vector<std::map<long, double>>& sides, double bin_width);
/// "radius_m,height_m,sd_m" CSV text (the curve format of bench/gap/measurements.hpp).
std::string profile_csv(const Profile& profile);

/// The camera of a view ("+X" looks along +X ...), centred on the cylinder axis, its picture's
/// bottom edge just below the steel plate; pitched down by view_tilt_deg about the same centre
/// point, so a level camera (0) is the paper's view of 2.4.1.
imaging::render::Camera view_camera(const Observation& observation, const std::string& direction);

/// The file stem of a view's picture: "+X" -> "view_plus_x".
std::string view_stem(const std::string& direction);

/// One view of a pile, as the test photographs and measures it.
struct ViewMeasurement {
  std::string direction;
  cv::Mat image;                       ///< the rendered view
  imaging::ReposeImageResult measured; ///< the image pipeline's result
  imaging::ReposeImageStages stages;   ///< the pipeline's stage pictures, if they were asked for
  bool has_stages = false;
  ViewGeometry geometry;               ///< through the level camera's field_width / width_px
  /// The outline the same camera sees, computed from the pile's positions (silhouette_angle); empty
  /// with `silhouette_error` when it cannot be fitted: the cross-check must not cost the measurement.
  std::optional<imaging::ProfileFit> silhouette;
  std::string silhouette_error;
};

/// What the instrument says of one pile.
struct PileMeasurement {
  std::vector<ViewMeasurement> views;  ///< in the order of Observation::views
  double angle_deg = 0.0;              ///< [deg] the mean of the views' image angles (the paper's angle)
  double pile_height = 0.0;            ///< [m] the mean of the views' pile heights
  double base_radius = 0.0;            ///< [m] the mean of the views' base radii
  Profile profile;                     ///< both sides of every view (combine_profiles)
  /// The sector angle from positions (geometric_angle); empty with `geometric_error` when it cannot be fitted.
  std::optional<GeometricAngle> geometric;
  std::string geometric_error;
};

/// A view the image pipeline could not measure, and why (the pipeline's own message).
struct ViewUnmeasurable : std::runtime_error {
  ViewUnmeasurable(std::string view, std::string why)
      : std::runtime_error("the image pipeline could not measure view " + view + ": " + why),
        direction(std::move(view)), reason(std::move(why)) {}
  std::string direction, reason;
};

/// Called while measure_pile goes: `rendered` with each view's picture before the pipeline
/// measures it (so that a picture it cannot measure can still be looked at), `measured` after.
struct PileObserver {
  std::function<void(const std::string& direction, const cv::Mat& image)> rendered;
  std::function<void(const ViewMeasurement& view)> measured;
};

/// The repose test's measurement of a pile standing in its frame (z up, the steel plate at z = 0,
/// the cylinder's axis at x = y = 0): every sphere, chassis included, rendered along each of
/// `observation.views` and measured by the image pipeline (dark pile, observation.threshold and
/// .band, section 2.4.1); the pile's spheres (not the chassis) give the silhouettes and the sector
/// angle from positions, heights measured from `base_z`. The stages of the view named by
/// observation.save_stages are kept when `keep_stages`. Throws std::invalid_argument for a pile
/// without a sphere off the chassis, ViewUnmeasurable for a view the pipeline cannot measure.
PileMeasurement measure_pile(const std::vector<PileSphere>& spheres, double base_z, const Observation& observation,
                             bool keep_stages, const PileObserver& observer = {});

}  // namespace calbench::lab::repose
