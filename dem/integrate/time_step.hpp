#pragma once
// The time step as EDEM users know it: a fraction of the Rayleigh time, checked against the
// Hertz contact duration.
#include <string>

namespace calbench::dem::integrate {

/// Rayleigh time T_R = pi R sqrt(rho/G) / (0.1631 nu + 0.8766) [EDEM user guide; Li et al. 2005]:
/// the time a Rayleigh surface wave takes to cross a sphere of radius R.
double rayleigh_time(double radius, double density, double shear_modulus, double poisson_ratio);

/// Duration of a head-on elastic Hertz impact [Johnson 1985, sec. 11.4]:
///   t_c = 2.868 (m*^2 / (r* E*^2 v))^(1/5)   at impact speed v.
double hertz_contact_time(double effective_mass, double effective_radius, double effective_youngs_modulus,
                          double impact_speed);

/// Peak force of a head-on elastic Hertz impact: F_max = 4/3 E* sqrt(r*) delta_max^1.5,
/// delta_max = (15 m* v^2 / (16 E* sqrt(r*)))^(2/5) [Johnson 1985].
double hertz_peak_force(double effective_mass, double effective_radius, double effective_youngs_modulus,
                        double impact_speed);

struct StepCheck {
  bool stable;
  double rayleigh_fraction;    ///< dt / T_R
  double steps_per_contact;    ///< t_c / dt at the given impact speed
  std::string reason;          ///< why it was refused; empty when stable
};

/// Refuses a step above the Rayleigh time (EDEM's upper bound) or one that resolves a Hertz
/// contact with fewer than `minimum_steps_per_contact` steps (the explicit integration of the
/// contact oscillation becomes inaccurate well before it becomes unstable at ~pi/2 steps).
StepCheck check_time_step(double time_step, double rayleigh, double contact_time,
                          double minimum_steps_per_contact = 10.0);

}  // namespace calbench::dem::integrate
