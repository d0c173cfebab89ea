#pragma once
// A DEM scenario file (TOML) read strictly into a ready dem::Simulation plus what the run needs
// (duration, outputs). Unknown keys, out-of-range values, missing pair parameters and an
// unstable time step are errors naming the file line, the key and what was expected.
//
//   [simulation]  duration, time_step | time_step_fraction (of Rayleigh, default 0.2),
//                 impact_speed (for the Hertz check), gravity, threads, skin, spatial_sorting
//   [contact]     normal, damping, tangential, rolling, cohesion (+ [contact.<axis>_parameters])
//   [[material]]  name, density, youngs_modulus, poisson_ratio
//   [[pair]]      materials = [a, b], restitution, sliding_friction, rolling_friction, ...
//   [[wall]]      type = plane | cylinder | mesh, material, geometry keys, [wall.motion]
//   [[insert]]    material, count, radius, min_scale, max_scale, seed, region = {lo, hi,
//                 cylinder_radius, axis_point}
//   [delete]      lo, hi: spheres outside the box are removed at every output
//   [output]      interval, vtk
#include <memory>
#include <optional>
#include <string>

#include "dem/simulation.hpp"

namespace calbench::scenario {

struct Scenario {
  std::unique_ptr<dem::Simulation> simulation;
  double duration;                      ///< [s]
  double output_interval;               ///< [s]
  bool vtk;
  std::optional<dem::Box> delete_outside;
  double rayleigh_time;                 ///< [s] of the smallest sphere
  double hertz_contact_time;            ///< [s] at impact_speed, for the smallest sphere pair
  std::string description;              ///< resolved settings, one per line, for the manifest
};

/// Reads `text` (named `source` in errors).
Scenario parse(const std::string& text, const std::string& source);
Scenario load(const std::string& path);

}  // namespace calbench::scenario
