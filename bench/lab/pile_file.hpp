#pragma once
// Piles of spheres written by any DEM code, read into the repose test's frame so that its
// instrument (repose::measure_pile: the +X/+Y photographs through the image pipeline of section
// 2.4.1 and the sector angle from positions) measures them as it measures its own piles.
// `calbench pile measure` (bench/cli/cmd_pile.cpp) is the command.
//
// The frame is the repose test's: z up, the steel plate at z = 0, the lifted cylinder's axis at
// x = y = 0. Three formats:
//
// - calbench: spheres*.csv as `calbench run repose` writes it (repose::read_spheres_csv): columns
//   x_m, y_m, z_m, radius_m, chassis (0 or 1; optional), and the comment `# base_z_m = Z`.
// - liggghts: a LIGGGHTS 3.8 (LAMMPS) text dump of `dump custom`: snapshots of "ITEM: TIMESTEP",
//   "ITEM: NUMBER OF ATOMS", "ITEM: BOX BOUNDS" and "ITEM: ATOMS <columns>", the columns named in
//   that header; x, y, z and radius are required, type when chassis types are given, any others are
//   ignored. Only the last snapshot of the file is used (every one is checked). A multisphere
//   body is dumped as its spheres, which is all the instrument needs.
// - edem-csv: one row per particle (an EDEM export of particle queries), rebuilt as calbench stalks.
//   A header names the columns; case, blanks, '_' and '-' do not matter ("Position X" = position_x):
//   x | position_x | pos_x, and y, z alike: the particle's centre of mass;
//   q0 | qw | orientation_w, q1 | qx | orientation_x, q2 | qy | orientation_y, q3 | qz | orientation_z:
//     the unit quaternion (q0 the scalar part) that turns the template's frame (the stalk's axis
//     along z, dem/particle/stalk.hpp) into the file's;
//   scale | scale_factor (optional, 1 without): the particle's size factor, diameter and length
//     together (dem::particle::scaled);
//   type | particle_type (optional): matched against the chassis types;
//   time (optional): only the rows of the latest time are used.
//   Each particle becomes the template's level, scaled, without the spheres buried so deep that
//   the repose test leaves them out of its contacts (repose::contact_spheres at the test's
//   particles.buried_margin default): the spheres calbench's own pile of those stalks would hold.
//
// Lengths in the file are metres times `length_unit` (1e-3 for millimetres; calbench's own files
// are metres). Errors are std::invalid_argument naming the file, its line and what was expected.
#include <filesystem>
#include <string>
#include <vector>

#include "bench/lab/repose.hpp"

namespace calbench::lab::pile {

enum class Format { calbench, liggghts, edem_csv };

/// "calbench" | "liggghts" | "edem-csv"; anything else is an std::invalid_argument naming them.
Format parse_format(const std::string& name);
std::string to_string(Format format);

struct ReadOptions {
  Format format = Format::calbench;
  double length_unit = 1.0;                ///< [m] per length unit of the file (liggghts, edem-csv)
  std::vector<std::string> chassis_types;  ///< liggghts, edem-csv: the types that are chassis (fixed, on the plate)
  std::string stalk_template;              ///< edem-csv: template file or embedded path (data/particles/)
  std::string level = "coarse";            ///< edem-csv: level of the template
  double buried_margin = repose::default_buried_margin;  ///< edem-csv: as the repose test's particles.buried_margin
};

struct PileFile {
  std::vector<repose::PileSphere> spheres;  ///< in the repose test's frame, metres
  /// [m] the height the position profiles start from, as the file records it (calbench's
  /// `# base_z_m` line); NaN when it records none.
  double base_z;
  std::size_t particles = 0, chassis_particles = 0;  ///< edem-csv: the rows rebuilt (0 for the other formats)
  std::size_t spheres_per_particle = 0;              ///< edem-csv: of the template level, at any scale
  std::string snapshot;                              ///< liggghts: which snapshot, e.g. "timestep 2000 (line 4610)"
  std::vector<std::string> unmatched_chassis_types;  ///< chassis types no sphere or particle has
};

PileFile read_pile(const std::filesystem::path& file, const ReadOptions& options);

/// The base of a pile whose file records none: the mean top (z + r) of the chassis spheres, which
/// for lying stalks whose spheres all reach one height (the coarse level, a chain of equal spheres
/// along the axis) is the repose test's chassis top, the stalks' mean top, up to rounding; without
/// chassis spheres the plate, z = 0. `rule` says which.
double base_from_spheres(const std::vector<repose::PileSphere>& spheres, std::string& rule);

}  // namespace calbench::lab::pile
