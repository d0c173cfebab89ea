#pragma once
// Walls: geometry in a reference pose plus a prescribed rigid motion. A contact is computed by
// taking the sphere centre into the wall's reference frame, finding the closest surface point
// there, and taking the normal back, so every shape moves the same way.
#include <array>
#include <limits>
#include <optional>
#include <variant>
#include <vector>

#include "dem/vector.hpp"

namespace calbench::dem::walls {

inline constexpr double infinite = std::numeric_limits<double>::infinity();

/// A plane through `point` with unit `normal` pointing to the particle side. Infinite planes are
/// one-sided (a sphere whose centre crossed it is still pushed back, nothing tunnels); a bounded
/// plane is a two-sided rectangle of half sizes along `u` and normal x u.
struct Plane {
  Vec3 point = Vec3::Zero();
  Vec3 normal = Vec3::UnitZ();
  Vec3 u = Vec3::UnitX();
  double half_length_u = infinite;  ///< [m]
  double half_length_v = infinite;  ///< [m]
};

/// A circular cylinder around the axis through `axis_point` along unit `axis`, between the axial
/// coordinates [axial_min, axial_max]; particles live inside (a container) or outside (a rod).
/// One-sided like an infinite plane: a sphere whose centre crossed the surface is still pushed
/// back to its side, so nothing tunnels out of a container.
/// `two_sided` makes it a thin shell instead (a tube lifted out of a pile, with particles inside
/// and outside it): a sphere is pushed away from the surface on the side its centre is, with the
/// plane's overlap radius - |rho - radius| beside the wall and the rim circle's distance beyond
/// an end; `particles_inside` is then ignored. The price of two sides is that a centre pushed
/// across the surface (overlap > radius) changes side, as for a bounded plane or a mesh.
struct Cylinder {
  Vec3 axis_point = Vec3::Zero();
  Vec3 axis = Vec3::UnitZ();
  double radius = 0.05;  ///< [m]
  double axial_min = -infinite, axial_max = infinite;  ///< [m]
  bool particles_inside = true;
  bool two_sided = false;
};

/// Triangles sharing vertices; two-sided. A sphere touches a mesh at one point, its deepest
/// triangle, so a sphere over a shared edge is not pushed twice; a concave corner inside one mesh
/// therefore gives one contact: build such apparatus from several meshes (one per face).
struct TriangleMesh {
  std::vector<Vec3> vertices;
  std::vector<std::array<int, 3>> triangles;
};

/// Prescribed rigid motion: translation at `velocity` and rotation at `angular_velocity` about
/// `rotation_centre` (which travels with the wall), active for start_time <= t < end_time.
/// A tilting table is a rotation about a horizontal axis that stops at end_time.
struct Motion {
  Vec3 velocity = Vec3::Zero();          ///< [m/s]
  Vec3 angular_velocity = Vec3::Zero();  ///< [rad/s]
  Vec3 rotation_centre = Vec3::Zero();   ///< [m] in the reference pose
  double start_time = 0.0;               ///< [s]
  double end_time = infinite;            ///< [s]
  bool active(double t) const { return t >= start_time && t < end_time; }
};

using Shape = std::variant<Plane, Cylinder, TriangleMesh>;

struct Wall {
  Shape shape;
  int material = 0;
  Motion motion;
  // Current pose: x = rotation (x_ref - c) + c + translation.
  Vec3 translation = Vec3::Zero();
  Quaternion rotation = Quaternion::Identity();

  /// False for the reference orientation exactly (most walls never turn): rotating by it is the
  /// identity to the last bit, so the contact search may skip it.
  bool rotated() const { return !rotation.vec().isZero(0.0); }
  Vec3 to_reference(const Vec3& x) const {
    const Vec3& c = motion.rotation_centre;
    if (!rotated()) return (x - c - translation) + c;  // the same numbers without the rotation's cost
    return rotation.conjugate() * (x - c - translation) + c;
  }
  Vec3 velocity_at(const Vec3& x, double t) const {
    if (!motion.active(t)) return Vec3::Zero();
    return motion.velocity + motion.angular_velocity.cross(x - motion.rotation_centre - translation);
  }
  Vec3 angular_velocity(double t) const { return motion.active(t) ? motion.angular_velocity : Vec3::Zero(); }
  /// Advances the pose from t to t + dt.
  void advance(double t, double dt);
};

/// Closest point of a wall element to a sphere centre, in the wall's current pose.
struct WallContact {
  double overlap;   ///< [m] radius minus distance
  Vec3 normal;      ///< unit, from the wall towards the sphere centre
  Vec3 point;       ///< [m] contact point on the wall surface
};

/// The contact of a sphere (centre, radius) with element `element` of the wall (0 for planes and
/// cylinders, a triangle index for meshes), or nothing when farther than radius + margin.
std::optional<WallContact> closest_contact(const Wall& wall, int element, const Vec3& centre, double radius,
                                           double margin = 0.0);

/// Number of contact elements: 1, or the triangle count of a mesh.
int element_count(const Wall& wall);

}  // namespace calbench::dem::walls
