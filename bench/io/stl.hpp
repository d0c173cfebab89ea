#pragma once
// STL (ASCII and binary) into a dem triangle mesh. The only file that knows STL.
#include <string>

#include "dem/walls/wall.hpp"

namespace calbench::io {

/// Reads an STL file, scaling its coordinates by `scale` (e.g. 1e-3 for a CAD file in mm) and
/// merging vertices that coincide exactly. Throws std::invalid_argument naming the file and what
/// is wrong (missing, truncated, no triangles).
dem::walls::TriangleMesh read_stl(const std::string& path, double scale = 1.0);

/// Parses STL from memory; `source` names it in errors.
dem::walls::TriangleMesh parse_stl(const std::string& bytes, const std::string& source, double scale = 1.0);

}  // namespace calbench::io
