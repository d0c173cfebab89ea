#pragma once
// The repose scenario of bench/lab/repose.hpp written as a LIGGGHTS 3.8 input, so that the same
// cylinder-lifting test [Liu et al., cotton stalk DEM calibration, open access, sections 2.4.1-2.4.2,
// Table 1] can be run by another DEM code from calbench's own config (`calbench peer export
// liggghts`). One function writes the whole input from the repose Setup: the materials and the pair
// table (Table 1, X1-X3), the stalk at a few size classes as multisphere templates, the steel floor,
// the cylinder as an STL tube lifted after the settling, the factory at the top of the cylinder, the
// time step calbench computes, and a final dump that `calbench pile measure --format liggghts` reads.
#include <cstdint>
#include <string>
#include <vector>

#include "bench/lab/repose.hpp"

namespace calbench::peers::liggghts {

struct ReposeExportOptions {
  int size_classes = 5;       ///< K multisphere templates spanning the size law uniformly (K >= 1)
  std::uint64_t seed = 1;     ///< calbench's seed; the LIGGGHTS seeds (primes > 10000) follow from it
  std::string provenance;     ///< how the config was made (e.g. "--quick --set ..."), for the header
};

/// One file of the export, named relative to the export folder.
struct ExportedFile {
  std::string name, contents;
};

struct ReposeExport {
  std::vector<ExportedFile> files;  ///< in.repose first, then the cylinder's STL
  double rayleigh_time = 0.0;       ///< [s] of the smallest sphere any stalk can have
  double time_step = 0.0;           ///< [s] time_step_fraction x rayleigh_time, as calbench's simulate()
  std::vector<double> size_factors; ///< [1] the K classes' scale factors, smallest first
  std::vector<double> class_smallest_radius;  ///< [m] per class
  int spheres_per_stalk = 0;
  long long batch_steps = 0, batches = 0, settle_steps = 0, lift_steps = 0;
  std::vector<std::uint32_t> seeds;  ///< every LIGGGHTS seed written, all distinct primes
};

/// The smallest prime >= n (n < 2^31).
std::uint32_t next_prime(std::uint32_t n);

/// The LIGGGHTS input of `setup`'s repose test. Throws std::invalid_argument naming the config key
/// for what the input cannot express (cohesion, independent diameter and length factors, a re-measured
/// run's piles_from) or a bad option.
ReposeExport export_repose(const lab::repose::Setup& setup, const ReposeExportOptions& options);

}  // namespace calbench::peers::liggghts
