#pragma once
// Rolling friction coefficient from rolling down an inclined plane (`calbench run rolling`),
// section 2.3.5 of the paper (Liu et al., cotton stalk DEM calibration, open access): a stalk,
// its axis across the slope, rolls from rest down a steel plane of length L inclined at theta;
// the camera gives its speed v_s at the bottom, and
//   C_f = W_fr / U = (U - E_k) / U = mu_r cot(theta),  U = m g L sin(theta),  E_k = m v_s^2 / 2   eq. (9)
// over 8 angles from 15 to 50 degrees, 10 repeats each; the slope of the straight line fitted to
// C_f against cot(theta) is mu_r.
//
// What eq. (9) assumes, and a rolling cylinder does not do: E_k is the translational energy only,
// so even a lossless solid cylinder (I = m R^2 / 2) has C_f = 1/3 at every angle, the rotational
// third of its energy. With a rolling moment M = mu_r N R_roll the loss is W_fr = mu_r m g cos(theta)
// L R_roll / R_rolling_radius, and for a body rolling on radius r with axial moment I:
//   C_f = 1 - k (1 - mu_r' cot(theta)),   k = m r^2 / (m r^2 + I),   mu_r' = mu_r R_i / r
// with R_i the arm the rolling law brakes with: the touching sphere's radius (cdt, and r* = r on a
// plane for rvd and liggghts_cdt) or, in EDEM's standard law (edem_standard, eq. 5), the distance of
// the contact point from the stalk's centre of mass, which is larger: slope k mu_r', intercept 1 - k. The test reports the paper's C_f and, beside it, C_f with the rotational energy
// included (which has slope mu_r' and intercept 0 for a smooth roller), so the two departures are
// told apart.
#include <cstdint>
#include <functional>
#include <vector>

#include "bench/lab/incline.hpp"

namespace calbench::lab::rolling {

/// The procedure (data/lab/rolling.toml).
struct Settings {
  StalkOnSteel setup;
  std::vector<double> angles;          ///< [rad] 2.3.5: 8 angles from 15 to 50 degrees
  int repeats = 10;                    ///< per angle, 2.3.5: 10
  double length = 0.1;                 ///< [m] L, travel of the centroid along the plane
  double orientation_jitter = 0.0;     ///< [rad] uniform +- yaw about the plane normal
  double frame_rate = 510.0;           ///< [1/s] camera
  double max_time = 5.0;               ///< [s] a repeat not at the bottom by then has stopped
  double rest_speed = 1e-4;            ///< [m/s] below this for rest_time (after rest_time) it has stopped
  double rest_time = 0.2;              ///< [s]
};

Settings read_settings(const config::Table& root);

/// One roll.
struct Trial {
  double angle = 0.0;                ///< [rad] theta
  int repeat = 0;                    ///< 0-based index within its angle
  double diameter_factor = 1.0, length_factor = 1.0;
  double yaw = 0.0;                  ///< [rad]
  bool reached = false;              ///< got to the bottom (else it stopped or ran out of time)
  double time = 0.0;                 ///< [s] at the bottom (or when given up)
  double travel = 0.0;               ///< [m] along the slope, at the end
  double mass = 0.0;                 ///< [kg]
  double speed = 0.0;                ///< [m/s] v_s from the tracked centroid (camera frames)
  double potential = 0.0;            ///< [J] U = m g L sin(theta)
  double kinetic = 0.0;              ///< [J] E_k = m v_s^2 / 2 (the paper's)
  double rotational = 0.0;           ///< [J] the body's rotational energy at the bottom (not in eq. 9)
  double loss_ratio = 0.0;           ///< [1] C_f = (U - E_k) / U, eq. (9)
  double loss_ratio_with_rotation = 0.0;  ///< [1] (U - E_k - E_rot) / U
  double slip_ratio = 0.0;           ///< [1] v / (|omega_axial| r_roll) - 1 at the bottom (0: pure rolling)
};

/// Rolls one stalk down the plane at `angle` (its size, yaw and which side faces down from `seed`).
Trial run_trial(const Settings& settings, double angle, std::uint64_t seed, int threads,
                const std::function<void(double)>& on_progress = {});

/// Least-squares straight line y = intercept + slope x with standard errors and R^2.
struct LineFit {
  double slope = 0.0, intercept = 0.0;
  double slope_standard_error = 0.0, intercept_standard_error = 0.0;
  double r2 = 0.0;
  std::size_t n = 0;
};
/// Throws std::invalid_argument with fewer than 3 points or without two distinct x.
LineFit fit_line(const std::vector<double>& x, const std::vector<double>& y);

/// The prediction above for a smooth roller: rolling radius r (the touching spheres'), axial
/// moment I, mass m, EDEM's R_i over r. {slope, intercept} of the paper's C_f against cot(theta).
struct Prediction {
  double slope, intercept, translational_share;  ///< translational_share = k
};
Prediction predict_smooth_roller(double mass, double axial_inertia, double rolling_radius, double rolling_friction,
                                 double torque_radius);

}  // namespace calbench::lab::rolling
