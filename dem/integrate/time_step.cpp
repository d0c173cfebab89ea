#include "dem/integrate/time_step.hpp"

#include <cmath>
#include <sstream>

namespace calbench::dem::integrate {

double rayleigh_time(double radius, double density, double shear_modulus, double poisson_ratio) {
  return M_PI * radius * std::sqrt(density / shear_modulus) / (0.1631 * poisson_ratio + 0.8766);
}

double hertz_contact_time(double effective_mass, double effective_radius, double effective_youngs_modulus,
                          double impact_speed) {
  // t_c = 2 (delta_max / v) * integral_0^1 (1 - x^(5/2))^(-1/2) dx, the integral being
  // (2/5) B(2/5, 1/2) = 1.4716...; with delta_max below this is 2.868 (m*^2/(r* E*^2 v))^(1/5).
  const double k = (4.0 / 3.0) * effective_youngs_modulus * std::sqrt(effective_radius);
  const double max_overlap = std::pow(1.25 * effective_mass * impact_speed * impact_speed / k, 0.4);
  const double integral = 0.4 * std::tgamma(0.4) * std::tgamma(0.5) / std::tgamma(0.9);
  return 2.0 * max_overlap / impact_speed * integral;
}

double hertz_peak_force(double effective_mass, double effective_radius, double effective_youngs_modulus,
                        double impact_speed) {
  const double k = (4.0 / 3.0) * effective_youngs_modulus * std::sqrt(effective_radius);
  const double max_overlap = std::pow(1.25 * effective_mass * impact_speed * impact_speed / k, 0.4);
  return k * std::pow(max_overlap, 1.5);
}

StepCheck check_time_step(double time_step, double rayleigh, double contact_time, double minimum_steps_per_contact) {
  StepCheck check{true, time_step / rayleigh, contact_time / time_step, ""};
  std::ostringstream why;
  if (!(time_step > 0.0)) {
    why << "time step " << time_step << " s must be positive";
  } else if (check.rayleigh_fraction > 1.0) {
    why << "time step " << time_step << " s is " << 100.0 * check.rayleigh_fraction
        << "% of the Rayleigh time " << rayleigh << " s of the smallest sphere; above 100% waves cross a sphere "
        << "in less than one step and the run is unstable (EDEM advises 20-40%)";
  } else if (check.steps_per_contact < minimum_steps_per_contact) {
    why << "time step " << time_step << " s resolves the Hertz contact time " << contact_time << " s with only "
        << check.steps_per_contact << " steps (at least " << minimum_steps_per_contact
        << " are needed); reduce the step or the expected impact speed";
  }
  check.reason = why.str();
  check.stable = check.reason.empty();
  return check;
}

}  // namespace calbench::dem::integrate
