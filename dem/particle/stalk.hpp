#pragma once
// The chopped cotton-stalk particle as a rigid clump of overlapping spheres: a cylinder with
// flat ends, built at several resolutions with the same envelope, and scaled at random.
// Geometry only; the recipe is read from data/particles/*.toml in bench/particle/.
//
// Paper: [Zhang2023] section 2.2.2, Figure 3: a cylinder 20 mm long, 10 mm in diameter; an
// epidermis of 1 mm-radius spheres and an inner tissue (xylem and pith, one model) of 2 mm-radius
// spheres, placed by a "single distribution" (regular) method; 494 + 108 spheres, which the
// paper calls 612 (494 + 108 = 602). The counts here follow from the spacings below and are
// reported by every build, not forced to the paper's.
//
// Frame: the cylinder axis is z, the centre of the cylinder is the origin; |z| <= length / 2.
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "dem/clump/mass_properties.hpp"
#include "dem/vector.hpp"

namespace calbench::dem::particle {

/// The paper's two-tissue model (`kind = "shell_and_core"`).
///
/// Epidermis: spheres of radius r_e whose outer tangent envelope is the cylinder. Mantle: rings
/// of n_ring = ceil(2 pi (R - r_e) / s_e) spheres with centres on radius R - r_e, at
/// n_z = ceil((L - 2 r_e) / s_e) + 1 heights evenly spread over |z| <= L/2 - r_e, odd rings
/// turned by half a step (a staggered, nearly hexagonal net). Each flat end: a disc of
/// concentric rings at z = +-(L/2 - r_e), radii (R - r_e) k / m for k = 0..m-1,
/// m = ceil((R - r_e) / s_e), with ceil(2 pi rho / s_e) spheres each (one on the axis).
/// With s_e < sqrt(2) r_e every point of the shell's mid-surface (the cylinder of radius
/// R - r_e and the two end discs) lies inside a sphere, so the shell is closed to any particle,
/// however small; tests/dem/test_stalk.cpp measures the largest uncovered gap (none).
///
/// Inner tissue: spheres of radius r_i on a square grid of pitch a_i across (the grid points
/// within radius R - r_i of the axis, so no inner sphere crosses the mantle) in
/// ceil((L - 2 r_i) / s_z) + 1 evenly spread layers over |z| <= L/2 - r_i.
struct ShellAndCore {
  double epidermis_radius;         ///< [m] r_e, paper 1 mm
  double epidermis_spacing;        ///< [m] s_e, target centre-to-centre distance on the shell
  double inner_radius;             ///< [m] r_i, paper 2 mm
  double inner_grid_spacing;       ///< [m] a_i, transverse pitch of the inner grid
  double inner_layer_spacing;      ///< [m] s_z, target axial distance of the inner layers
};

/// A coarser model (`kind = "layered_rings"`): `layers` layers along the axis, evenly spread over
/// |z| <= L/2 - r so that the end spheres touch the flat ends; each layer is one sphere on the
/// axis (if `axial`) and `ring_spheres` spheres on a ring of radius ring_radius_fraction * R.
/// All spheres have one radius r, solved (bisection on the union volume of
/// clump::mass_properties) so that the union's volume equals the cylinder's, pi R^2 L: the
/// mass and volume are then right, and what is left is the inertia and outline error, which
/// every build reports. `ring_spheres = 0` is a chain of overlapping spheres along the axis.
///
/// With `match_transverse_inertia` the span of the layers is a second unknown: the end layers
/// move out from L/2 - r (their spheres then stick out of the flat ends) until the transverse
/// principal moment of the union equals the solid cylinder's, m (3 R^2 + L^2) / 12, with r
/// re-solved for the volume at each span. Inertia is bought with outline error; which matters
/// more (e.g. for tumbling in a heap) is a modelling choice, so it is a parameter.
struct LayeredRings {
  int layers;
  int ring_spheres;
  bool axial;
  double ring_radius_fraction;  ///< [1] of the cylinder radius (unused without ring spheres)
  bool match_transverse_inertia = false;
};

struct Level {
  std::string name;            ///< e.g. "paper", "medium", "coarse"
  std::string kind;            ///< "shell_and_core" or "layered_rings"
  ShellAndCore shell_and_core{};
  LayeredRings layered_rings{};
};

/// Random size: each particle's diameter and length are the basic ones times factors drawn
/// uniformly in [min_factor, max_factor] (paper: "generated at random from 0.5 to 1 times");
/// `independent` = false draws one factor for both (the default: the paper does not say, and
/// one factor keeps the aspect ratio of Figure 3), true draws diameter and length separately.
struct SizeLaw {
  double min_factor = 0.5;  ///< [1]
  double max_factor = 1.0;  ///< [1]
  bool independent = false;
};

/// Everything that defines a crop's stalk particle (data/particles/<crop>.toml).
struct StalkTemplate {
  std::string name;
  double length;      ///< [m] L of the basic particle
  double diameter;    ///< [m] 2 R of the basic particle
  double density;     ///< [kg/m^3] solid density, applied to the union of the spheres
  std::vector<Level> levels;
  SizeLaw size_law;
  std::string provenance;  ///< free text: where the numbers come from

  const Level& level(const std::string& name) const;  ///< throws std::invalid_argument
};

/// Which tissue a sphere models. The layered levels do not separate the tissues (one material,
/// as the paper uses for the whole stalk): all their spheres are `inner`.
enum class Tissue : int { epidermis = 0, inner = 1 };

/// One built particle: the spheres (centres in the cylinder frame, centred on the cylinder,
/// NOT on the centre of mass), which tissue each belongs to, and its union mass properties.
struct StalkParticle {
  clump::ClumpShape shape;
  std::vector<Tissue> tissue;
  double length;            ///< [m] of this particle's cylinder
  double diameter;          ///< [m]
  double diameter_factor;   ///< [1] relative to the template
  double length_factor;     ///< [1]
  clump::MassProperties mass;

  std::size_t count(Tissue t) const;
};

/// Builds `level` of `stalk` with the diameter and the length scaled by the given factors
/// (sphere radii and spacings follow the diameter factor; the counts of rings along the axis
/// are recomputed for the new length, so a uniform scale keeps the counts and scales the shape
/// exactly). Throws std::invalid_argument naming the level and the bad value.
StalkParticle build_stalk(const StalkTemplate& stalk, const Level& level, double diameter_factor = 1.0,
                          double length_factor = 1.0);

/// `particle` (built at some factors) scaled by `s` in every length: what build_stalk gives at
/// factors x s for both, without its cost (build_stalk keeps the counts under a uniform scale and
/// scales the shape exactly: lengths x s, volume and mass x s^3, inertia x s^5; the mass
/// integration and the layered levels' radius and span solving are not redone).
StalkParticle scaled(const StalkParticle& particle, double s);

/// Draws the size factors of one particle from the template's size law. Randomness is an
/// argument: the same generator state gives the same particle.
struct SizeFactors {
  double diameter, length;
};
SizeFactors draw_size(const SizeLaw& law, std::mt19937_64& rng);

/// How far a particle is from the cylinder it stands for.
///
/// Outline: points are sampled on every sphere (a Fibonacci lattice of `points_per_sphere`); those
/// inside no other sphere lie on the union's surface, and their signed distance to the cylinder
/// surface (positive outside) gives the largest protrusion, the deepest indent (including the
/// walls of any closed cavity) and the RMS distance. Inertia: principal moments against the solid
/// cylinder of the same mass, I_axis = m R^2 / 2, I_transverse = m (3 R^2 + L^2) / 12.
struct ShapeError {
  double volume_relative;          ///< [1] (V_union - V_cylinder) / V_cylinder
  double axial_inertia_relative;   ///< [1] against m_union R^2 / 2
  double transverse_inertia_relative;  ///< [1] mean of the two transverse moments
  double outline_protrusion_max;   ///< [m] >= 0
  double outline_indent_max;       ///< [m] >= 0
  double outline_rms;              ///< [m]
};
ShapeError shape_error(const StalkParticle& particle, int points_per_sphere = 200);

/// The largest distance from a point of the epidermis mid-surface (cylinder of radius R - r_e
/// over |z| <= L/2 - r_e and the two end discs) to the nearest epidermis sphere surface, sampled
/// on a grid of `samples` points per mm^2 of that surface: negative when every sampled point is
/// inside an epidermis sphere (the shell is closed), positive = the half-width of the widest gap.
double epidermis_gap(const StalkParticle& particle, double samples_per_mm2 = 20.0);

}  // namespace calbench::dem::particle
