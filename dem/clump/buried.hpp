#pragma once
// Spheres of a clump that no other body can touch: those buried inside the union of the clump's
// other spheres by more than any overlap the contacts reach. They add mass and inertia (taken
// from the whole union, clump::mass_properties) but never a contact, so a simulation can leave
// them out and move, search and sum only the surface spheres.
#include <vector>

#include "dem/clump/mass_properties.hpp"

namespace calbench::dem::clump {

/// Which spheres are buried with margin `margin` [m]: every point of sphere k's surface lies at
/// least `margin` deep inside another kept (not buried) sphere of the shape. Then a sphere of
/// another body, or a wall, can overlap k only while it overlaps a kept sphere by at least
/// `margin` (the depth max_j (r_j - |p - c_j|) is 1-Lipschitz in p, and a ball around a point of k
/// at that depth lies inside j): with overlaps below `margin`, k never touches anything.
///
/// Proved on a grid, not guessed: sphere k's surface is the radial projection of a cube's faces,
/// each cut into `cells` x `cells` squares; the projection from outside the unit ball onto the
/// unit sphere is 1-Lipschitz, so every surface point is within r_k sqrt(2) / cells of a grid
/// node, and k is buried when every node's depth is at least margin + r_k sqrt(2) / cells, counted
/// over the kept spheres only: spheres are buried one at a time, in index order, each only if it and
/// every sphere buried before that it helped to cover stay covered (so no buried sphere leans on
/// another; the set is maximal for that order, not necessarily the largest).
std::vector<char> buried_spheres(const ClumpShape& shape, double margin, int cells = 32);

/// The shape without the flagged spheres (the same frame; its mass properties must still be
/// those of the whole shape).
ClumpShape without(const ClumpShape& shape, const std::vector<char>& drop);

}  // namespace calbench::dem::clump
