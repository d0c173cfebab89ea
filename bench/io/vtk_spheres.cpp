#include "bench/io/vtk_spheres.hpp"

#include <algorithm>
#include <cctype>
#include <sstream>
#include <stdexcept>

namespace calbench::io {
namespace {

void check_field(const std::string& name, std::size_t size, std::size_t spheres) {
  const bool valid = !name.empty() && std::all_of(name.begin(), name.end(), [](unsigned char c) {
    return std::isalnum(c) || c == '_';
  });
  if (!valid) throw std::invalid_argument("VTK field name '" + name + "': expected letters, digits and '_' only");
  if (size != spheres)
    throw std::invalid_argument("VTK field '" + name + "': " + std::to_string(size) + " values, expected one per sphere (" +
                                std::to_string(spheres) + ")");
}

}  // namespace

std::string spheres_vtk(const std::vector<dem::Vec3>& centres, const std::vector<double>& radii,
                        const std::vector<SphereScalarField>& fields, const std::string& title) {
  const std::size_t n = centres.size();
  check_field("radius", radii.size(), n);
  for (const auto& f : fields) check_field(f.name, f.values.size(), n);
  std::string header = title;  // the title is one line of at most 255 characters
  std::replace(header.begin(), header.end(), '\n', ' ');
  header.resize(std::min<std::size_t>(header.size(), 255));
  std::ostringstream out;
  out.precision(12);
  out << "# vtk DataFile Version 3.0\n" << header << "\nASCII\nDATASET POLYDATA\nPOINTS " << n << " double\n";
  for (const auto& x : centres) out << x.x() << ' ' << x.y() << ' ' << x.z() << '\n';
  out << "VERTICES " << n << ' ' << 2 * n << '\n';
  for (std::size_t i = 0; i < n; ++i) out << "1 " << i << '\n';
  out << "POINT_DATA " << n << '\n';
  auto write = [&](const std::string& name, const std::vector<double>& values) {
    out << "SCALARS " << name << " double 1\nLOOKUP_TABLE default\n";
    for (double v : values) out << v << '\n';
  };
  write("radius", radii);
  for (const auto& f : fields) write(f.name, f.values);
  return out.str();
}

}  // namespace calbench::io
