#pragma once
// Legacy VTK (ASCII POLYDATA) of the spheres, which ParaView opens directly: points with
// radius, velocity, angular velocity, id, material and body as point data (use the Glyph filter,
// scale by radius). Clump constituents appear as spheres with their clump in `body`.
#include <string>

#include "dem/simulation.hpp"

namespace calbench::io {

std::string spheres_vtk(const dem::Simulation& simulation);

}  // namespace calbench::io
