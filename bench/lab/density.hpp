#pragma once
// Density of the stalk particle by liquid immersion (`calbench run density`), section 2.3.1 of the
// paper (Liu et al., cotton stalk DEM calibration, open access), which follows ASTM D854-10: the
// balance gives the mass m of a particle, the liquid it displaces its volume V, rho = m / V, over
// many random particles (size 0.5-1x, section 2.2.2). Beside it, the bulk density of stalks poured
// into a container (not in the paper; a second density a DEM calibration needs): the mass inside the container over
// its volume, after the pour has settled.
//
// The displaced volume is measured apart from the mass calculation (which integrates the union
// of the spheres column by column, dem/clump/mass_properties.hpp): a grid of cubic cells with one
// random point each (a jittered grid, so the count is an unbiased estimate) says which cells are
// solid; "liquid" then floods in from outside through the cells that are not, so a cavity closed
// off inside the clump displaces liquid as the solid does. V_displaced = V_solid + V_cavities,
// and rho = m / V_displaced is lower than the material density by the closed cavities.
#include <cstdint>
#include <functional>
#include <random>
#include <vector>

#include "bench/lab/incline.hpp"
#include "dem/clump/mass_properties.hpp"

namespace calbench::lab::density {

/// The volume of a union of spheres, as a liquid sees it.
struct Immersion {
  double solid = 0.0;            ///< [m^3] cells whose point lies in a sphere
  double displaced = 0.0;        ///< [m^3] solid plus the cells the liquid cannot reach
  double solid_error = 0.0;      ///< [m^3] standard error of `solid` (see immersion_volume)
  double displaced_error = 0.0;  ///< [m^3] standard error of `displaced`
  double cell = 0.0;             ///< [m] side of a grid cell
  std::size_t cells = 0;         ///< cells in the grid
};

/// Grid of cells of side `cell` over the spheres' bounding box (plus a layer of liquid all
/// round), one uniform random point per cell from `rng`. The liquid floods 6-connected from the
/// outer layer. A cell cut by the surface counts 1 with probability p (its solid share) and 0
/// otherwise, so the count is unbiased and its variance is the sum of p (1 - p) over the cut
/// cells; the error given is sqrt(N_b / 4) cell^3 with N_b the cells with a neighbour of the other
/// kind, an estimate that errs on the large side (p (1 - p) <= 1/4, and N_b counts both sides of
/// the surface).
Immersion immersion_volume(const dem::clump::ClumpShape& shape, double cell, std::mt19937_64& rng);

/// Volume of the union of `shape`'s spheres inside the vertical cylinder of `radius` around the z
/// axis through (0, 0) between z = 0 and `height`, by one random point per cell of side `cell`.
double union_volume_in_cylinder(const dem::clump::ClumpShape& shape, double radius, double height, double cell,
                                std::mt19937_64& rng);

/// The procedure (data/lab/density.toml).
struct Settings {
  StalkOnSteel setup;              ///< [particle] (the immersed particles), [material], [contact]
  int samples = 20;                ///< particles immersed
  int cells_per_diameter = 100;    ///< grid cells across the particle's diameter

  bool bulk = true;                ///< pour a container as well
  std::string bulk_level = "coarse";
  int pours = 1;
  double container_diameter = 0.1;   ///< [m]
  double container_height = 0.1;     ///< [m]
  double fill_height = 0.5;          ///< [m] insertion column above the floor (the guide tube is this tall)
  int stalks = 400;                  ///< inserted per pour
  dem::material::PairParameters stalk_stalk;  ///< section 3.2's calibrated optimum
  double settle_kinetic_ratio = 1e-6;  ///< settled when KE / (N m_mean g D) falls below this
  double min_time = 0.3, max_time = 3.0;  ///< [s]
  double sample_cell = 1e-3;           ///< [m] grid for the volume of stalk inside the container
};

Settings read_settings(const config::Table& root);

/// One immersed particle.
struct Particle {
  double diameter_factor = 1.0, length_factor = 1.0;
  double mass = 0.0;         ///< [kg] the balance: the clump's mass
  Immersion volume;
  double density = 0.0;      ///< [kg/m^3] m / V_displaced
  double solid_density = 0.0;  ///< [kg/m^3] m / V_solid (the material's density, if mass and grid agree)
  double cylinder_volume = 0.0;   ///< [m^3] pi (d/2)^2 l of the stalk the clump stands for
  double envelope_density = 0.0;  ///< [kg/m^3] m / cylinder_volume: what calipers and a balance would say
};
Particle immerse(const Settings& settings, std::uint64_t seed);

/// One poured container.
struct Pour {
  std::size_t inserted = 0, inside = 0;  ///< stalks inserted; stalks with their centre below the rim
  double mass_inside = 0.0;              ///< [kg] stalk mass inside the container volume (sampled)
  double mass_by_centres = 0.0;          ///< [kg] mass of the stalks whose centre is inside
  double bulk_density = 0.0;             ///< [kg/m^3] mass_inside / container volume
  double bulk_density_by_centres = 0.0;  ///< [kg/m^3]
  double solid_fraction = 0.0;           ///< [1] bulk / particle density
  double kinetic_ratio = 0.0;            ///< KE / (N m_mean g D) at the end
  double fill_level = 0.0;               ///< [m] highest stalk point after settling
  double simulated_time = 0.0;           ///< [s]
  double time_step = 0.0;                ///< [s]
  /// The insertion ended before every stalk was in because the column stood up to the factory (no
  /// stalk could be placed for 0.5 s): the container below is overfilled, which is what the pour is
  /// for. Larger stalks fill the tube sooner (size_min_factor near 1).
  bool column_reached_factory = false;
  std::vector<double> size_factors;      ///< [1] of the stalks inserted, in order (one factor for d and L)
};
Pour pour(const Settings& settings, std::uint64_t seed, int threads, const std::function<void(double)>& on_progress = {});

}  // namespace calbench::lab::density
