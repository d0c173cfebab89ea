#pragma once
// Spheres as legacy VTK (ASCII POLYDATA: one vertex per sphere), with any number of named
// per-sphere scalar fields, for ParaView (Glyph filter, sphere glyph, scale by "radius"). Not tied
// to a Simulation, so templates, insertion plans and probes can all be written the same way.
#include <string>
#include <utility>
#include <vector>

#include "dem/vector.hpp"

namespace calbench::io {

struct SphereScalarField {
  std::string name;            ///< VTK array name: letters, digits and '_' only
  std::vector<double> values;  ///< one per sphere
};

/// The VTK text. `radii` is written as the scalar field "radius", then `fields` in order.
/// Throws std::invalid_argument if a field's length differs from the number of spheres or its
/// name is not a valid VTK array name.
std::string spheres_vtk(const std::vector<dem::Vec3>& centres, const std::vector<double>& radii,
                        const std::vector<SphereScalarField>& fields = {}, const std::string& title = "calbench spheres");

}  // namespace calbench::io
