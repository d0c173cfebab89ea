#pragma once
// The virtual uniaxial compression test of section 2.3.2 of the cotton-stalk paper (Liu et al.,
// "Calibration and Test of Contact Parameters between Chopped Cotton Stalks Using Response
// Surface Methodology", open access): a stalk cylinder 20 mm long and 10 mm across stands on its
// end between two steel plates; the upper plate comes down at constant speed; eq. (6) gives
//   E = F l0 / (S dl),   nu = |eps_2 / eps_1| = dd l0 / (dl d0),
// with S = pi d0^2 / 4 the initial cross-section. Here the stalk is the bonded form of
// dem/particle/stalk.hpp, and the test serves to calibrate the bond stiffness: the k_n whose
// virtual test returns the Young's modulus of Table 1, 4.34e9 Pa.
//
// What is measured, and how:
//  - F: the mean of the two plates' axial forces (they differ by the stalk's inertia only).
//  - dl two ways: the plate displacement (the testing machine's crosshead, as eq. (6) is used
//    in the paper) and the stalk's own shortening, the change of distance between the mean
//    centres of the spheres touching each plate (what the paper's high-speed camera saw).
//    The two differ by the Hertz compliance of the end spheres' contacts with the plates.
//  - E by eq. (6) on increments: the slope dF/d(dl) of a least-squares line over the upper part
//    of the loading (`fit_from` to 1 of the final strain), because the first Hertz contacts
//    seat with zero stiffness; the secant F l0 / (S dl) at the end is reported beside it.
//  - dd: twice the change of the mean radial position of the outermost spheres in the middle
//    half of the length (away from the plates, whose friction holds the ends back), fitted
//    against dl over the same window; nu is NaN for a level with no sphere off the axis.
//  - Quasi-statics: the kinetic energy of the stalk over the work the plates did, at the end.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "bench/config/strict_toml.hpp"

#include "calibration/rsm/polynomial.hpp"
#include "dem/bond/parallel_bond.hpp"
#include "dem/material/material.hpp"
#include "dem/particle/stalk.hpp"
#include "dem/vector.hpp"

namespace calbench::lab {

struct CompressionTest {
  dem::particle::StalkParticle stalk;  ///< built at the template's density (any level)
  /// Table 1: stalk 326 kg/m^3, 4.34e9 Pa, 0.35 (used for its contacts with the plates; its
  /// bulk stiffness is the bonds'), steel 7850 kg/m^3, 2.06e11 Pa, 0.30.
  dem::material::Material stalk_material{"stalk", 326.0, 4.34e9, 0.35};
  dem::material::Material plate_material{"steel", 7850.0, 2.06e11, 0.30};
  /// Table 1, stalk-steel: restitution 0.56, static friction 0.62, rolling friction 0.16.
  dem::material::PairParameters stalk_plate{0.56, 0.62, 0.16, 0.0, 0.0};
  dem::bond::BondParameters bond;
  double strain = 2e-3;             ///< [1] final plate displacement over l0 (small: elastic)
  /// [1] loading time in transits l0 / sqrt(E / rho) of a wave: 30 leave a kinetic energy of
  /// about 1e-4 of the work (100: 2e-5, at four times the cost).
  double loading_transits = 30.0;
  /// [1] of BondStore::stable_time_step (and at most 0.2 T_Rayleigh); that estimate is
  /// conservative (the calibrated paper-level stalk, damping 0.1, stayed stable for 5000 steps
  /// from a random kick at 4.8 times the step this fraction gives).
  double time_step_fraction = 0.5;
  double fit_from = 0.5;            ///< [1] the slope is fitted from this fraction of the strain
  double fit_to = 1.0;              ///< [1] ... to this one (below 1: the initial part of a long loading)
  /// The stalk turned by this (cylinder frame -> space) before the plates are put to its lowest
  /// and highest points: a tilted axis stands for end faces cut out of parallel. The end and rim
  /// sphere sets are chosen in the cylinder frame, and dd is measured there.
  dem::Quaternion orientation = dem::Quaternion::Identity();
  int records = 200;                ///< samples of the loading curve
  int threads = 1;
};

struct CompressionPoint {
  double plate_displacement;     ///< [m]
  double specimen_shortening;    ///< [m]
  double diameter_change;        ///< [m] > 0 when the stalk bulges
  double force;                  ///< [N] mean of the two plates
  double kinetic_energy;         ///< [J] of the stalk
  double work;                   ///< [J] done by the plates so far (trapezoidal F d(dl))
};

struct CompressionResult {
  double youngs_modulus;           ///< [Pa] eq. (6), slope against the plate displacement
  double youngs_modulus_secant;    ///< [Pa] eq. (6), F l0 / (S dl) at the end, plate displacement
  double specimen_youngs_modulus;  ///< [Pa] eq. (6), slope against the stalk's own shortening
  double poisson_ratio;            ///< [1] eq. (6), against the stalk's own shortening; NaN if none
  double final_force;              ///< [N]
  double peak_force;               ///< [N] largest recorded
  double initial_length;           ///< [m] l0, plate to plate
  double gauge_length;             ///< [m] between the end spheres' mean centres
  double kinetic_energy_ratio;     ///< [1] kinetic energy over the plates' work, at the end
  double time_step;                ///< [s]
  double rayleigh_time;            ///< [s] of the smallest sphere (EDEM's bound)
  std::size_t steps;
  std::size_t bonds, broken_bonds;
  double wall_seconds;             ///< [s] of this run
  std::vector<CompressionPoint> curve;
};

/// Runs one virtual compression. Throws std::invalid_argument for a strain outside (0, 0.5),
/// non-positive transits or time-step fraction, or a fit window with fewer than 3 records.
CompressionResult run_compression(const CompressionTest& test);

/// The bond stiffness that gives a target Young's modulus: the test is run at each k_n of
/// `normal_stiffnesses` (k_s = shear_ratio k_n), log10 E is fitted by least squares
/// (calibration/rsm) as a polynomial in x = log10 k_n (a line for 2 points, a quadratic for 3
/// or more), the fit is solved for the target within the tried range, and the test is run once
/// more at the solution to see what it actually gives. Done twice on the same runs: for E from
/// the plate displacement (eq. (6) as the brief of the paper's test reads) and for E from the
/// stalk's own shortening.
struct StiffnessSolution {
  calibration::PolynomialModel fit;   ///< log10 E as a function of log10 k_n
  bool found = false;                 ///< false: the target lies outside what the tried k_n give
  std::string why_not;                ///< when not found: the range the runs spanned
  double normal_stiffness = NAN;      ///< [Pa/m] the solution
  CompressionResult check{};          ///< the run at the solution
};
struct StiffnessCalibration {
  std::vector<double> normal_stiffness;  ///< [Pa/m] tried
  double shear_ratio;                    ///< k_s / k_n
  std::vector<CompressionResult> runs;
  double target;                         ///< [Pa]
  StiffnessSolution plate, specimen;
};

/// A coarse level may have no solution on the plate displacement: the Hertz compliance of its few
/// large end spheres against the plates caps the plate-based E (medium: 1.7e9 Pa, coarse: 0.42e9
/// Pa, however stiff the bonds). Throws std::invalid_argument when fewer than 2 stiffnesses are
/// given, or when neither measure has a solution in the tried range (naming the ranges).
StiffnessCalibration calibrate_bond_stiffness(const CompressionTest& base, double target_youngs_modulus,
                                              const std::vector<double>& normal_stiffnesses, double shear_ratio);

/// The `[bond]` table of a stalk template (data/particles/<crop>.toml): the bond of the bonded
/// form and what its calibration found. The template reader (bench/particle/) leaves the table to
/// this one. Bond keys: normal_stiffness, shear_stiffness [Pa/m], radius_multiplier,
/// critical_normal_stress, critical_shear_stress [Pa] (absent: unbreakable), damping_ratio;
/// record keys: level, youngs_modulus_reached [Pa], youngs_modulus_specimen [Pa],
/// poisson_ratio_measured, time_step [s], compression_steps, method (text).
struct BondRecord {
  dem::bond::BondParameters bond;
  std::string level;
  double youngs_modulus_reached = NAN, youngs_modulus_specimen = NAN, poisson_ratio_measured = NAN;
  double time_step = NAN;
  long long compression_steps = 0;
  std::string method;
};
/// Reads the `[bond]` table of a file path or an embedded path ("particles/cotton_stalk.toml"),
/// strictly; throws std::invalid_argument naming the file line of a bad or unknown key, or when
/// there is no such table.
BondRecord load_bond_record(const std::string& path_or_embedded);

/// `calbench run compression` (bench/lab/compression_test.cpp, config data/lab/compression.toml):
/// the test above over repeats, at a plate speed scaled up from the paper's 5 mm/min, with a
/// sweep of plate speeds to show that the result no longer depends on it.
namespace compression {

struct Settings {
  CompressionTest base;            ///< the specimen at its level, the bond, the scaled materials
  BondRecord record;               ///< what the template's [bond] table says (before overrides)
  std::string template_name, level;
  int repeats = 20;                ///< 2.3.2: 20
  double tilt_max = 0.0;           ///< [rad] axis tilted uniformly within this cone, rolled at random
  double youngs_modulus_factor = 1.0;  ///< [1] bonds and every material's E times this
  double displacement = 4e-3;      ///< [m] of the upper plate (2.3.2: 4 mm)
  double plate_speed = 1.0;        ///< [m/s] (2.3.2: 5 mm/min)
  double fit_from_strain = 0.0, fit_to_strain = 0.0;  ///< [1] window of the slope, eq. (6)
  std::vector<double> sweep_speeds;  ///< [m/s] rate sweep, run to the end of the fit window
};

/// Reads data/lab/compression.toml's keys; throws std::invalid_argument naming the key.
Settings read_settings(const config::Table& root);

/// The axis tilt and roll of a repeat, drawn from `seed`.
struct Pose {
  double tilt = 0.0, roll = 0.0;  ///< [rad]
  dem::Quaternion orientation() const;
};
Pose draw_pose(const Settings& settings, std::uint64_t seed);

/// One run of the test at `pose`: plate `speed` [m/s] down by `displacement` [m], E fitted over the
/// settings' window. Its E and forces are those of the scaled model (divide by the factor).
CompressionResult run_at(const Settings& settings, const Pose& pose, double speed, double displacement,
                         int threads);

}  // namespace compression
}  // namespace calbench::lab
