#include "bench/io/vtk.hpp"

#include <cstdio>
#include <sstream>

namespace calbench::io {

std::string spheres_vtk(const dem::Simulation& simulation) {
  const auto& s = simulation.spheres();
  const std::size_t n = s.size();
  std::ostringstream out;
  out.precision(9);
  out << "# vtk DataFile Version 3.0\ncalbench spheres t = " << simulation.time() << " s\nASCII\nDATASET POLYDATA\n";
  out << "POINTS " << n << " double\n";
  for (const auto& x : s.position) out << x.x() << ' ' << x.y() << ' ' << x.z() << '\n';
  out << "VERTICES " << n << ' ' << 2 * n << '\n';
  for (std::size_t i = 0; i < n; ++i) out << "1 " << i << '\n';
  out << "POINT_DATA " << n << "\nSCALARS radius double 1\nLOOKUP_TABLE default\n";
  for (double r : s.radius) out << r << '\n';
  out << "SCALARS id unsigned_long 1\nLOOKUP_TABLE default\n";
  for (auto id : s.id) out << id << '\n';
  out << "SCALARS material int 1\nLOOKUP_TABLE default\n";
  for (int m : s.material) out << m << '\n';
  out << "SCALARS body int 1\nLOOKUP_TABLE default\n";
  for (int b : s.body) out << b << '\n';
  out << "VECTORS velocity double\n";
  for (const auto& v : s.velocity) out << v.x() << ' ' << v.y() << ' ' << v.z() << '\n';
  out << "VECTORS angular_velocity double\n";
  for (const auto& w : s.angular_velocity) out << w.x() << ' ' << w.y() << ' ' << w.z() << '\n';
  return out.str();
}

}  // namespace calbench::io
