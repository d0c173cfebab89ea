#include "dem/walls/wall.hpp"

#include <algorithm>
#include <cmath>

namespace calbench::dem::walls {
namespace {

// Closest point on triangle abc to p [Ericson 2005, Real-Time Collision Detection, 5.1.5].
Vec3 closest_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + ab * (d1 / (d1 - d3));
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + ac * (d2 / (d2 - d6));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  const double denominator = 1.0 / (va + vb + vc);
  return a + ab * (vb * denominator) + ac * (vc * denominator);
}

std::optional<WallContact> from_point(const Vec3& centre_ref, const Vec3& surface_ref, double radius,
                                      double margin) {
  const Vec3 d = centre_ref - surface_ref;
  const double distance_sq = d.squaredNorm();
  if (distance_sq >= (radius + margin) * (radius + margin) || distance_sq == 0.0) return std::nullopt;
  const double distance = std::sqrt(distance_sq);
  return WallContact{radius - distance, d / distance, surface_ref};
}

}  // namespace

void Wall::advance(double t, double dt) {
  if (!motion.active(t)) return;
  translation += motion.velocity * dt;
  const double angle = motion.angular_velocity.norm() * dt;
  if (angle > 0.0) {
    const Quaternion turn(Eigen::AngleAxisd(angle, motion.angular_velocity.normalized()));
    rotation = (turn * rotation).normalized();
  }
}

int element_count(const Wall& wall) {
  if (const auto* mesh = std::get_if<TriangleMesh>(&wall.shape)) return static_cast<int>(mesh->triangles.size());
  return 1;
}

std::optional<WallContact> closest_contact(const Wall& wall, int element, const Vec3& centre, double radius,
                                           double margin) {
  const Vec3 p = wall.to_reference(centre);
  std::optional<WallContact> found;
  if (const auto* plane = std::get_if<Plane>(&wall.shape)) {
    const double height = (p - plane->point).dot(plane->normal);
    if (std::isinf(plane->half_length_u) && std::isinf(plane->half_length_v)) {
      if (height >= radius + margin) return std::nullopt;
      found = WallContact{radius - height, plane->normal, p - height * plane->normal};
    } else {
      const Vec3 v = plane->normal.cross(plane->u);
      const Vec3 rel = p - plane->point;
      const double cu = std::clamp(rel.dot(plane->u), -plane->half_length_u, plane->half_length_u);
      const double cv = std::clamp(rel.dot(v), -plane->half_length_v, plane->half_length_v);
      found = from_point(p, plane->point + cu * plane->u + cv * v, radius, margin);
    }
  } else if (const auto* cylinder = std::get_if<Cylinder>(&wall.shape)) {
    const Vec3 rel = p - cylinder->axis_point;
    const double axial = rel.dot(cylinder->axis);
    if (axial < cylinder->axial_min - radius - margin || axial > cylinder->axial_max + radius + margin)
      return std::nullopt;
    const Vec3 radial = rel - axial * cylinder->axis;
    const double rho = radial.norm();
    if (rho == 0.0) return std::nullopt;
    const double clamped_axial = std::clamp(axial, cylinder->axial_min, cylinder->axial_max);
    const bool beside = clamped_axial == axial;
    // Beside the wall: distance measured radially; one-sided like an infinite plane, or for a
    // two-sided shell from whichever side the centre is on. Most candidates of a sphere rain are
    // near the wall but not touching it: they leave here, before the surface point is made.
    const bool inside = cylinder->two_sided ? rho < cylinder->radius : cylinder->particles_inside;
    const double gap = inside ? cylinder->radius - rho : rho - cylinder->radius;
    if (beside && gap >= radius + margin) return std::nullopt;
    const Vec3 outward = radial / rho;
    const Vec3 surface = cylinder->axis_point + clamped_axial * cylinder->axis + cylinder->radius * outward;
    if (beside)
      found = WallContact{radius - gap, inside ? Vec3(-outward) : outward, surface};
    else
      found = from_point(p, surface, radius, margin);  // beyond an open end: the rim edge
  } else {
    const auto& mesh = std::get<TriangleMesh>(wall.shape);
    const auto& tri = mesh.triangles[element];
    found = from_point(p, closest_on_triangle(p, mesh.vertices[tri[0]], mesh.vertices[tri[1]], mesh.vertices[tri[2]]),
                       radius, margin);
  }
  if (!found) return std::nullopt;
  const Vec3& c = wall.motion.rotation_centre;
  if (!wall.rotated()) {
    found->point = (found->point - c) + c + wall.translation;
    return found;
  }
  found->normal = wall.rotation * found->normal;
  found->point = wall.rotation * (found->point - c) + c + wall.translation;
  return found;
}

}  // namespace calbench::dem::walls
