#include "dem/clump/mass_properties.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace calbench::dem::clump {
namespace {

bool any_overlap(const ClumpShape& s) {
  for (std::size_t a = 0; a < s.radii.size(); ++a)
    for (std::size_t b = a + 1; b < s.radii.size(); ++b)
      if ((s.centres[a] - s.centres[b]).norm() < s.radii[a] + s.radii[b]) return true;
  return false;
}

MassProperties finish(double volume, double mass, const Vec3& centre, const Mat3& inertia) {
  MassProperties p{volume, mass, centre, inertia, Vec3::Zero(), Mat3::Identity()};
  Eigen::SelfAdjointEigenSolver<Mat3> solver(inertia);
  p.principal_moments = solver.eigenvalues();
  p.principal_axes = solver.eigenvectors();
  if (p.principal_axes.determinant() < 0) p.principal_axes.col(2) *= -1.0;
  return p;
}

}  // namespace

double two_sphere_union_volume(double r1, double r2, double d) {
  const double sphere1 = 4.0 / 3.0 * M_PI * r1 * r1 * r1, sphere2 = 4.0 / 3.0 * M_PI * r2 * r2 * r2;
  if (d >= r1 + r2) return sphere1 + sphere2;
  if (d <= std::abs(r1 - r2)) return std::max(sphere1, sphere2);
  const double lens = M_PI * (r1 + r2 - d) * (r1 + r2 - d) *
                      (d * d + 2 * d * r2 - 3 * r2 * r2 + 2 * d * r1 + 6 * r1 * r2 - 3 * r1 * r1) / (12 * d);
  return sphere1 + sphere2 - lens;
}

MassProperties mass_properties(const ClumpShape& shape, double density, int cells_per_diameter) {
  if (shape.centres.empty() || shape.centres.size() != shape.radii.size())
    throw std::invalid_argument("clump shape: needs as many centres as radii, and at least one sphere");
  for (double r : shape.radii)
    if (!(r > 0)) throw std::invalid_argument("clump shape: radius " + std::to_string(r) + " m must be positive");
  if (!any_overlap(shape)) {
    double volume = 0.0;
    Vec3 moment = Vec3::Zero();
    for (std::size_t k = 0; k < shape.radii.size(); ++k) {
      const double v = 4.0 / 3.0 * M_PI * std::pow(shape.radii[k], 3);
      volume += v;
      moment += v * shape.centres[k];
    }
    const Vec3 centre = moment / volume;
    Mat3 inertia = Mat3::Zero();
    for (std::size_t k = 0; k < shape.radii.size(); ++k) {
      const double m = density * 4.0 / 3.0 * M_PI * std::pow(shape.radii[k], 3);
      const Vec3 d = shape.centres[k] - centre;
      inertia += 0.4 * m * shape.radii[k] * shape.radii[k] * Mat3::Identity();
      inertia += m * (d.squaredNorm() * Mat3::Identity() - d * d.transpose());  // parallel axes
    }
    return finish(volume, density * volume, centre, inertia);
  }

  // Columns along z on an (x, y) grid: in each column the union of the spheres' chords is an
  // exact union of intervals, integrated exactly in z; only x and y use the midpoint rule.
  Vec3 lo = shape.centres[0], hi = shape.centres[0];
  double smallest = shape.radii[0];
  for (std::size_t k = 0; k < shape.radii.size(); ++k) {
    lo = lo.cwiseMin(shape.centres[k] - Vec3::Constant(shape.radii[k]));
    hi = hi.cwiseMax(shape.centres[k] + Vec3::Constant(shape.radii[k]));
    smallest = std::min(smallest, shape.radii[k]);
  }
  const double h = 2.0 * smallest / cells_per_diameter;
  const int nx = static_cast<int>(std::ceil((hi.x() - lo.x()) / h));
  const int ny = static_cast<int>(std::ceil((hi.y() - lo.y()) / h));
  const double area = h * h;
  double volume = 0.0;
  Vec3 first = Vec3::Zero();
  Mat3 second = Mat3::Zero();  // integral of x x^T
  std::vector<std::pair<double, double>> chords;
  for (int iy = 0; iy < ny; ++iy) {
    for (int ix = 0; ix < nx; ++ix) {
      const double x = lo.x() + h * (ix + 0.5), y = lo.y() + h * (iy + 0.5);
      chords.clear();
      for (std::size_t k = 0; k < shape.radii.size(); ++k) {
        const double dx = x - shape.centres[k].x(), dy = y - shape.centres[k].y();
        const double half_sq = shape.radii[k] * shape.radii[k] - dx * dx - dy * dy;
        if (half_sq <= 0.0) continue;
        const double half = std::sqrt(half_sq);
        chords.emplace_back(shape.centres[k].z() - half, shape.centres[k].z() + half);
      }
      if (chords.empty()) continue;
      std::sort(chords.begin(), chords.end());
      double length = 0.0, z1 = 0.0, z2 = 0.0;  // integrals of 1, z, z^2 over the union
      auto close = [&](double a, double b) {
        length += b - a;
        z1 += 0.5 * (b * b - a * a);
        z2 += (b * b * b - a * a * a) / 3.0;
      };
      double a = chords[0].first, b = chords[0].second;
      for (std::size_t k = 1; k < chords.size(); ++k) {
        if (chords[k].first > b) {
          close(a, b);
          a = chords[k].first;
          b = chords[k].second;
        } else {
          b = std::max(b, chords[k].second);
        }
      }
      close(a, b);
      const double cell_spread = h * h / 12.0;  // integral of (x - x_c)^2 over the cell, per area
      volume += area * length;
      first += area * Vec3(x * length, y * length, z1);
      second(0, 0) += area * (x * x + cell_spread) * length;
      second(1, 1) += area * (y * y + cell_spread) * length;
      second(2, 2) += area * z2;
      second(0, 1) += area * x * y * length;
      second(0, 2) += area * x * z1;
      second(1, 2) += area * y * z1;
    }
  }
  second(1, 0) = second(0, 1);
  second(2, 0) = second(0, 2);
  second(2, 1) = second(1, 2);
  const Vec3 centre = first / volume;
  const Mat3 central_second = second - volume * centre * centre.transpose();
  const Mat3 inertia = density * (central_second.trace() * Mat3::Identity() - central_second);
  return finish(volume, density * volume, centre, inertia);
}

}  // namespace calbench::dem::clump
