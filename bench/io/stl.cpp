#include "bench/io/stl.hpp"

#include <array>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <tuple>

namespace calbench::io {
namespace {

struct MeshBuilder {
  dem::walls::TriangleMesh mesh;
  std::map<std::tuple<double, double, double>, int> index;
  double scale;
  int vertex(double x, double y, double z) {
    const auto key = std::make_tuple(x, y, z);
    auto it = index.find(key);
    if (it != index.end()) return it->second;
    mesh.vertices.emplace_back(scale * x, scale * y, scale * z);
    return index[key] = static_cast<int>(mesh.vertices.size() - 1);
  }
};

bool looks_binary(const std::string& bytes) {
  if (bytes.size() < 84) return false;
  std::uint32_t count = 0;
  std::memcpy(&count, bytes.data() + 80, 4);
  // Some binary files also start with "solid"; the size decides.
  return bytes.size() == 84 + 50ull * count;
}

}  // namespace

dem::walls::TriangleMesh parse_stl(const std::string& bytes, const std::string& source, double scale) {
  MeshBuilder b{{}, {}, scale};
  if (looks_binary(bytes)) {
    std::uint32_t count = 0;
    std::memcpy(&count, bytes.data() + 80, 4);
    for (std::uint32_t t = 0; t < count; ++t) {
      const char* record = bytes.data() + 84 + 50ull * t;
      float v[9];
      std::memcpy(v, record + 12, sizeof v);  // skip the normal: it is recomputed from the vertices
      b.mesh.triangles.push_back({b.vertex(v[0], v[1], v[2]), b.vertex(v[3], v[4], v[5]), b.vertex(v[6], v[7], v[8])});
    }
  } else {
    if (bytes.compare(0, 5, "solid") != 0)
      throw std::invalid_argument(source + ": not an STL file (neither 'solid' text nor a binary of 84 + 50 n bytes)");
    std::istringstream in(bytes);
    std::string word;
    int line_vertices = 0;
    std::array<int, 3> triangle{};
    while (in >> word) {
      if (word == "vertex") {
        double x, y, z;
        if (!(in >> x >> y >> z)) throw std::invalid_argument(source + ": a 'vertex' without three numbers");
        if (line_vertices == 3) throw std::invalid_argument(source + ": a facet with more than three vertices");
        triangle[line_vertices++] = b.vertex(x, y, z);
      } else if (word == "endloop") {
        if (line_vertices != 3) throw std::invalid_argument(source + ": a facet with " + std::to_string(line_vertices) + " vertices, expected 3");
        b.mesh.triangles.push_back(triangle);
        line_vertices = 0;
      }
    }
  }
  if (b.mesh.triangles.empty()) throw std::invalid_argument(source + ": the STL file has no triangles");
  return b.mesh;
}

dem::walls::TriangleMesh read_stl(const std::string& path, double scale) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw std::invalid_argument(path + ": cannot open the STL file");
  std::ostringstream contents;
  contents << file.rdbuf();
  return parse_stl(contents.str(), path, scale);
}

}  // namespace calbench::io
