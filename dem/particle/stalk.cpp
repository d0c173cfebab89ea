#include "dem/particle/stalk.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace calbench::dem::particle {
namespace {

[[noreturn]] void fail(const std::string& where, const std::string& what, double value, const std::string& expected) {
  std::ostringstream s;
  s << where << ": " << what << " = " << value << ", expected " << expected;
  throw std::invalid_argument(s.str());
}

void require_positive(const std::string& where, const std::string& what, double value) {
  if (!(value > 0.0) || !std::isfinite(value)) fail(where, what, value, "a positive number");
}

// Heights evenly spread over [-half, half] with no step above `target` (one height at 0 when
// half is zero).
std::vector<double> spread(double half, double target) {
  if (half <= 0.0) return {0.0};
  const int intervals = std::max(1, static_cast<int>(std::ceil(2.0 * half / target - 1e-9)));
  std::vector<double> z(intervals + 1);
  for (int k = 0; k <= intervals; ++k) z[k] = -half + 2.0 * half * k / intervals;
  return z;
}

void add(StalkParticle& p, const Vec3& c, double r, Tissue t) {
  p.shape.centres.push_back(c);
  p.shape.radii.push_back(r);
  p.tissue.push_back(t);
}

void ring(StalkParticle& p, double rho, double z, int count, double phase, double r, Tissue t) {
  if (rho <= 0.0 || count <= 1) {
    add(p, Vec3(0, 0, z), r, t);
    return;
  }
  for (int k = 0; k < count; ++k) {
    const double a = phase + 2.0 * M_PI * k / count;
    add(p, Vec3(rho * std::cos(a), rho * std::sin(a), z), r, t);
  }
}

void build_shell_and_core(StalkParticle& p, const ShellAndCore& m, double scale, const std::string& where) {
  const double R = 0.5 * p.diameter, L = p.length;
  const double re = m.epidermis_radius * scale, se = m.epidermis_spacing * scale;
  const double ri = m.inner_radius * scale, ai = m.inner_grid_spacing * scale, sz = m.inner_layer_spacing * scale;
  if (2.0 * re >= R) fail(where, "epidermis_radius", re, "below a quarter of the diameter");
  if (2.0 * re >= L) fail(where, "epidermis_radius", re, "below half the length");
  if (se >= std::sqrt(2.0) * re)
    fail(where, "epidermis_spacing", se, "below sqrt(2) epidermis_radius, so the shell is closed");
  if (ri >= R || 2.0 * ri > L) fail(where, "inner_radius", ri, "below the radius and half the length");

  const double rho = R - re;
  const double z_end = 0.5 * L - re;
  const int per_ring = static_cast<int>(std::ceil(2.0 * M_PI * rho / se - 1e-9));
  const auto heights = spread(z_end, se);
  for (std::size_t k = 0; k < heights.size(); ++k)
    ring(p, rho, heights[k], per_ring, (k % 2) * M_PI / per_ring, re, Tissue::epidermis);
  const int disc_rings = static_cast<int>(std::ceil(rho / se - 1e-9));
  for (double z : {-z_end, z_end})
    for (int k = 0; k < disc_rings; ++k) {
      const double r_k = rho * k / disc_rings;
      ring(p, r_k, z, static_cast<int>(std::ceil(2.0 * M_PI * r_k / se - 1e-9)), 0.0, re, Tissue::epidermis);
    }

  const double inner_reach = R - ri;
  const int half_cells = static_cast<int>(std::floor(inner_reach / ai + 1e-9));
  for (double z : spread(0.5 * L - ri, sz))
    for (int i = -half_cells; i <= half_cells; ++i)
      for (int j = -half_cells; j <= half_cells; ++j) {
        const double x = i * ai, y = j * ai;
        if (std::hypot(x, y) <= inner_reach + 1e-12 * R) add(p, Vec3(x, y, z), ri, Tissue::inner);
      }
}

// Layers over |z| <= half (half < 0: the end spheres touch the flat ends, half = L/2 - r).
void place_layered_rings(StalkParticle& p, const LayeredRings& m, double r, double half) {
  p.shape.centres.clear();
  p.shape.radii.clear();
  p.tissue.clear();
  const double R = 0.5 * p.diameter;
  if (half < 0.0) half = std::max(0.0, 0.5 * p.length - r);
  for (int k = 0; k < m.layers; ++k) {
    const double z = m.layers == 1 ? 0.0 : -half + 2.0 * half * k / (m.layers - 1);
    if (m.axial) add(p, Vec3(0, 0, z), r, Tissue::inner);
    if (m.ring_spheres > 0)
      ring(p, m.ring_radius_fraction * R, z, m.ring_spheres, (k % 2) * M_PI / m.ring_spheres, r, Tissue::inner);
  }
}

// The sphere radius whose union has the cylinder's volume, layers over |z| <= half (see
// place_layered_rings); leaves the particle built with it.
double solve_radius(StalkParticle& p, const LayeredRings& m, double half, double density, const std::string& where) {
  const double R = 0.5 * p.diameter, L = p.length;
  const double target = M_PI * R * R * L;
  // Coarse columns suffice for the root; the final properties use the default resolution.
  auto volume = [&](double r) {
    place_layered_rings(p, m, r, half);
    return clump::mass_properties(p.shape, density, 80).volume - target;
  };
  // Upper end: the ends stay inside the length (r <= L/2); lower end: a tenth of the radius.
  double lo = 0.1 * R, hi = 0.5 * L;
  double f_lo = volume(lo), f_hi = volume(hi);
  if (f_lo > 0.0 || f_hi < 0.0) {
    std::ostringstream s;
    s << where << ": no sphere radius in [" << lo << ", " << hi << "] m gives the cylinder's volume " << target
      << " m^3 (union volume from " << f_lo + target << " to " << f_hi + target
      << " m^3); use more layers or ring spheres";
    throw std::invalid_argument(s.str());
  }
  for (int it = 0; it < 50 && hi - lo > 1e-7 * R; ++it) {
    const double mid = 0.5 * (lo + hi);
    (volume(mid) < 0.0 ? lo : hi) = mid;
  }
  const double r = 0.5 * (lo + hi);
  place_layered_rings(p, m, r, half);
  return r;
}

void build_layered_rings(StalkParticle& p, const LayeredRings& m, double density, const std::string& where) {
  if (m.layers < 1) fail(where, "layers", m.layers, "at least 1");
  if (m.ring_spheres < 0) fail(where, "ring_spheres", m.ring_spheres, "0 or more");
  if (!m.axial && m.ring_spheres == 0) fail(where, "ring_spheres", 0, "at least 1 when axial = false");
  if (m.ring_spheres > 0 && !(m.ring_radius_fraction > 0.0 && m.ring_radius_fraction < 1.0))
    fail(where, "ring_radius_fraction", m.ring_radius_fraction, "in (0, 1)");
  const double r = solve_radius(p, m, -1.0, density, where);
  if (!m.match_transverse_inertia) return;
  if (m.layers < 2) fail(where, "layers", m.layers, "at least 2 to match the transverse inertia");
  const double R = 0.5 * p.diameter, L = p.length;
  auto excess = [&](double half) {
    solve_radius(p, m, half, density, where);
    const auto mp = clump::mass_properties(p.shape, density, 80);
    // The shape is symmetric about z, so x and y through the centre are transverse principal axes.
    return 0.5 * (mp.inertia(0, 0) + mp.inertia(1, 1)) - mp.mass * (3.0 * R * R + L * L) / 12.0;
  };
  // From the ends touching the flat faces out to the end centres on the faces.
  double lo = std::max(0.0, 0.5 * L - r), hi = 0.5 * L;
  if (excess(lo) >= 0.0) return;  // already at or above the cylinder's: moving the ends out only adds
  if (excess(hi) < 0.0) {
    std::ostringstream s;
    s << where << ": match_transverse_inertia: even with the end spheres centred on the flat ends the transverse "
      << "moment stays below the cylinder's; use more layers";
    throw std::invalid_argument(s.str());
  }
  for (int it = 0; it < 40 && hi - lo > 1e-6 * L; ++it) {
    const double mid = 0.5 * (lo + hi);
    (excess(mid) < 0.0 ? lo : hi) = mid;
  }
  solve_radius(p, m, 0.5 * (lo + hi), density, where);
}

}  // namespace

const Level& StalkTemplate::level(const std::string& wanted) const {
  for (const auto& l : levels)
    if (l.name == wanted) return l;
  std::string names;
  for (const auto& l : levels) names += (names.empty() ? "" : ", ") + l.name;
  throw std::invalid_argument("particle template '" + name + "': no level '" + wanted + "' (it has: " + names + ")");
}

std::size_t StalkParticle::count(Tissue t) const { return static_cast<std::size_t>(std::count(tissue.begin(), tissue.end(), t)); }

StalkParticle build_stalk(const StalkTemplate& stalk, const Level& level, double diameter_factor, double length_factor) {
  const std::string where = "particle template '" + stalk.name + "', level '" + level.name + "'";
  require_positive(where, "length", stalk.length);
  require_positive(where, "diameter", stalk.diameter);
  require_positive(where, "density", stalk.density);
  require_positive(where, "diameter factor", diameter_factor);
  require_positive(where, "length factor", length_factor);
  StalkParticle p;
  p.length = stalk.length * length_factor;
  p.diameter = stalk.diameter * diameter_factor;
  p.diameter_factor = diameter_factor;
  p.length_factor = length_factor;
  if (level.kind == "shell_and_core") {
    const auto& m = level.shell_and_core;
    require_positive(where, "epidermis_radius", m.epidermis_radius);
    require_positive(where, "epidermis_spacing", m.epidermis_spacing);
    require_positive(where, "inner_radius", m.inner_radius);
    require_positive(where, "inner_grid_spacing", m.inner_grid_spacing);
    require_positive(where, "inner_layer_spacing", m.inner_layer_spacing);
    build_shell_and_core(p, m, diameter_factor, where);
  } else if (level.kind == "layered_rings") {
    build_layered_rings(p, level.layered_rings, stalk.density, where);
  } else {
    throw std::invalid_argument(where + ": kind = '" + level.kind + "', expected shell_and_core or layered_rings");
  }
  p.mass = clump::mass_properties(p.shape, stalk.density);
  return p;
}

StalkParticle scaled(const StalkParticle& particle, double s) {
  if (!(s > 0.0)) throw std::invalid_argument("stalk scale " + std::to_string(s) + ": expected > 0");
  StalkParticle p = particle;
  for (auto& c : p.shape.centres) c *= s;
  for (auto& r : p.shape.radii) r *= s;
  p.length *= s;
  p.diameter *= s;
  p.diameter_factor *= s;
  p.length_factor *= s;
  const double s3 = s * s * s, s5 = s3 * s * s;
  p.mass.volume *= s3;
  p.mass.mass *= s3;
  p.mass.centre *= s;
  p.mass.inertia *= s5;
  p.mass.principal_moments *= s5;
  return p;
}

SizeFactors draw_size(const SizeLaw& law, std::mt19937_64& rng) {
  if (!(law.min_factor > 0.0 && law.min_factor <= law.max_factor))
    fail("size law", "min_factor", law.min_factor, "in (0, max_factor]");
  std::uniform_real_distribution<double> u(law.min_factor, law.max_factor);
  const double d = u(rng);
  return {d, law.independent ? u(rng) : d};
}

ShapeError shape_error(const StalkParticle& p, int points_per_sphere) {
  const double R = 0.5 * p.diameter, L = p.length, H = 0.5 * L;
  const double cylinder_volume = M_PI * R * R * L;
  const double m = p.mass.mass;
  ShapeError e{};
  e.volume_relative = p.mass.volume / cylinder_volume - 1.0;
  // The cylinder's axis is the principal axis closest to z.
  int axis = 0;
  for (int k = 1; k < 3; ++k)
    if (std::abs(p.mass.principal_axes(2, k)) > std::abs(p.mass.principal_axes(2, axis))) axis = k;
  const double axial = 0.5 * m * R * R, transverse = m * (3.0 * R * R + L * L) / 12.0;
  double transverse_sum = 0.0;
  for (int k = 0; k < 3; ++k)
    if (k != axis) transverse_sum += p.mass.principal_moments[k];
  e.axial_inertia_relative = p.mass.principal_moments[axis] / axial - 1.0;
  e.transverse_inertia_relative = 0.5 * transverse_sum / transverse - 1.0;

  const auto& c = p.shape.centres;
  const auto& r = p.shape.radii;
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  double sum2 = 0.0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < c.size(); ++i)
    for (int k = 0; k < points_per_sphere; ++k) {
      const double zk = 1.0 - (2.0 * k + 1.0) / points_per_sphere;
      const double s = std::sqrt(1.0 - zk * zk);
      const Vec3 x = c[i] + r[i] * Vec3(s * std::cos(golden * k), s * std::sin(golden * k), zk);
      bool buried = false;
      for (std::size_t j = 0; j < c.size() && !buried; ++j)
        buried = j != i && (x - c[j]).squaredNorm() < r[j] * r[j] * (1.0 - 1e-12);
      if (buried) continue;
      // Signed distance of x to the solid cylinder's surface.
      const double radial = std::hypot(x.x(), x.y()) - R, axial_out = std::abs(x.z()) - H;
      double d;
      if (radial <= 0.0 && axial_out <= 0.0) d = std::max(radial, axial_out);
      else d = std::hypot(std::max(radial, 0.0), std::max(axial_out, 0.0));
      e.outline_protrusion_max = std::max(e.outline_protrusion_max, d);
      e.outline_indent_max = std::max(e.outline_indent_max, -d);
      sum2 += d * d;
      ++n;
    }
  e.outline_rms = n ? std::sqrt(sum2 / n) : 0.0;
  return e;
}

double epidermis_gap(const StalkParticle& p, double samples_per_mm2) {
  std::vector<Vec3> centres;
  double re = 0.0;
  for (std::size_t i = 0; i < p.tissue.size(); ++i)
    if (p.tissue[i] == Tissue::epidermis) {
      centres.push_back(p.shape.centres[i]);
      re = p.shape.radii[i];
    }
  if (centres.empty()) throw std::invalid_argument("epidermis_gap: the particle has no epidermis spheres");
  const double rho = 0.5 * p.diameter - re, z_end = 0.5 * p.length - re;
  const double step = 1e-3 / std::sqrt(samples_per_mm2);
  double worst = -1e300;
  auto probe = [&](const Vec3& x) {
    double nearest = 1e300;
    for (const auto& ci : centres) nearest = std::min(nearest, (x - ci).norm());
    worst = std::max(worst, nearest - re);
  };
  const int around = static_cast<int>(std::ceil(2.0 * M_PI * rho / step));
  const int along = static_cast<int>(std::ceil(2.0 * z_end / step));
  for (int a = 0; a < around; ++a)
    for (int k = 0; k <= along; ++k) {
      const double phi = 2.0 * M_PI * a / around;
      probe(Vec3(rho * std::cos(phi), rho * std::sin(phi), -z_end + 2.0 * z_end * k / along));
    }
  const int across = static_cast<int>(std::ceil(2.0 * rho / step));
  for (double z : {-z_end, z_end})
    for (int i = 0; i <= across; ++i)
      for (int j = 0; j <= across; ++j) {
        const double x = -rho + 2.0 * rho * i / across, y = -rho + 2.0 * rho * j / across;
        if (std::hypot(x, y) <= rho) probe(Vec3(x, y, z));
      }
  return worst;
}

}  // namespace calbench::dem::particle
