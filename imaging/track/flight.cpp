#include "imaging/track/flight.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Dense>

namespace calbench::imaging::track {
namespace {

enum class Stencil { flight, contact, broken };

std::string prefix(std::string_view where) { return std::string(where) + ": "; }

// Least squares over points[first, first + count): z quadratic (or with fixed curvature), x linear.
FlightFit fit_side(std::span<const TrackedPoint> points, std::size_t first, std::size_t count,
                   const FlightOptions& options) {
  FlightFit fit;
  fit.first = first;
  fit.count = count;
  double t_mid = 0.0;
  for (std::size_t i = first; i < first + count; ++i) t_mid += points[i].time;
  t_mid /= static_cast<double>(count);
  const int columns = options.fit_gravity ? 3 : 2;
  Eigen::MatrixXd design(static_cast<Eigen::Index>(count), columns);
  Eigen::VectorXd z(static_cast<Eigen::Index>(count)), x(static_cast<Eigen::Index>(count));
  for (std::size_t i = 0; i < count; ++i) {
    const auto row = static_cast<Eigen::Index>(i);
    const double tau = points[first + i].time - t_mid;
    design(row, 0) = 1.0;
    design(row, 1) = tau;
    if (options.fit_gravity) design(row, 2) = tau * tau;
    // With the curvature known, the fit is a line through z + g tau^2 / 2.
    z(row) = points[first + i].z + (options.fit_gravity ? 0.0 : 0.5 * options.gravity * tau * tau);
    x(row) = points[first + i].x;
  }
  const Eigen::VectorXd cz = design.colPivHouseholderQr().solve(z);
  const Eigen::MatrixXd line = design.leftCols(2);
  const Eigen::VectorXd cx = line.colPivHouseholderQr().solve(x);
  fit.z = {t_mid, cz(0), cz(1), options.fit_gravity ? cz(2) : -0.5 * options.gravity};
  fit.x = {t_mid, cx(0), cx(1), 0.0};
  double ssz = 0.0, ssx = 0.0;
  for (std::size_t i = first; i < first + count; ++i) {
    ssz += std::pow(points[i].z - fit.z.value(points[i].time), 2);
    ssx += std::pow(points[i].x - fit.x.value(points[i].time), 2);
  }
  fit.rms_z = std::sqrt(ssz / static_cast<double>(count));
  fit.rms_x = std::sqrt(ssx / static_cast<double>(count));
  return fit;
}

// The coefficients of q in powers of s = t - t_ref.
std::array<double, 3> about(const Quadratic& q, double t_ref) {
  const double d = t_ref - q.t_mid;
  return {q.c0 + q.c1 * d + q.c2 * d * d, q.c1 + 2.0 * q.c2 * d, q.c2};
}

// The real roots of a0 + a1 s + a2 s^2, by the numerically stable pair of formulas; a quadratic
// term negligible over an interval of `span` makes it linear.
std::vector<double> real_roots(double a0, double a1, double a2, double span) {
  std::vector<double> roots;
  if (std::abs(a2) * span < 1e-9 * std::abs(a1)) {
    if (a1 != 0.0) roots.push_back(-a0 / a1);
    return roots;
  }
  const double disc = a1 * a1 - 4.0 * a2 * a0;
  if (disc >= 0.0) {
    const double w = -0.5 * (a1 + std::copysign(std::sqrt(disc), a1));
    roots.push_back(w / a2);
    if (w != 0.0) roots.push_back(a0 / w);
  }
  return roots;
}

// The smallest root of a0 + a1 s + a2 s^2 in [lo, hi], or NaN.
double smallest_root_in(double a0, double a1, double a2, double lo, double hi) {
  const std::vector<double> roots = real_roots(a0, a1, a2, hi - lo);
  double best = std::numeric_limits<double>::quiet_NaN();
  for (double r : roots)
    if (r >= lo && r <= hi && !(r >= best)) best = r;
  return best;
}

}  // namespace

void FlightOptions::validate(std::string_view where) const {
  acceleration_tolerance_spec.check(acceleration_tolerance, where);
  fit_frames_spec.check(fit_frames, where);
  settle_frames_spec.check(settle_frames, where);
  if (!(gravity > 0.0)) throw std::invalid_argument(prefix(where) + "gravity must be positive");
  if (min_fit_frames < 3 || min_fit_frames > fit_frames)
    throw std::invalid_argument(prefix(where) + "min_fit_frames must lie in [3, fit_frames = " +
                                std::to_string(fit_frames) + "]");
}

double Bounce::approach_speed() const { return std::hypot(approach_vx, approach_vz); }
double Bounce::rebound_speed() const { return std::hypot(rebound_vx, rebound_vz); }

Bounce analyse_bounce(std::span<const TrackedPoint> points, const FlightOptions& options, std::string_view where) {
  options.validate(where);
  const std::size_t n = points.size();
  if (n < 2 * static_cast<std::size_t>(options.min_fit_frames) + 1)
    throw std::invalid_argument(prefix(where) + "only " + std::to_string(n) + " tracked frames; a bounce needs at least " +
                                std::to_string(2 * options.min_fit_frames + 1));
  std::vector<double> intervals;
  for (std::size_t i = 1; i < n; ++i) {
    const double h = points[i].time - points[i - 1].time;
    if (!(h > 0.0)) throw std::invalid_argument(prefix(where) + "frame times must increase");
    intervals.push_back(h);
  }
  std::nth_element(intervals.begin(), intervals.begin() + static_cast<long>(intervals.size() / 2), intervals.end());
  const double frame_interval = intervals[intervals.size() / 2];

  // stencil[k] describes frames k-1, k, k+1 (k = 0 and n-1 have none).
  std::vector<Stencil> stencil(n, Stencil::broken);
  std::vector<double> deviation(n, 0.0), deviations;
  for (std::size_t k = 1; k + 1 < n; ++k) {
    const double h1 = points[k].time - points[k - 1].time, h2 = points[k + 1].time - points[k].time;
    if (h1 > 1.5 * frame_interval || h2 > 1.5 * frame_interval) continue;
    const double a = 2.0 * ((points[k + 1].z - points[k].z) / h2 - (points[k].z - points[k - 1].z) / h1) / (h1 + h2);
    deviation[k] = std::abs(a + options.gravity);
    deviations.push_back(deviation[k]);
    stencil[k] = Stencil::flight;
  }
  // Most stencils are free flight, so their median deviation measures the tracking noise; the
  // threshold is the larger of the option and 6 robust standard deviations (1.4826 x the median
  // absolute deviation, which for |a + g| is the median itself), so coarse pixels do not turn noise
  // into contacts.
  double threshold = options.acceleration_tolerance;
  if (!deviations.empty()) {
    std::nth_element(deviations.begin(), deviations.begin() + static_cast<long>(deviations.size() / 2), deviations.end());
    threshold = std::max(threshold, 6.0 * 1.4826 * deviations[deviations.size() / 2]);
  }
  for (std::size_t k = 1; k + 1 < n; ++k)
    if (stencil[k] == Stencil::flight && deviation[k] > threshold) stencil[k] = Stencil::contact;

  Bounce b;
  b.acceleration_threshold = threshold;
  b.lowest = static_cast<std::size_t>(
      std::min_element(points.begin(), points.end(), [](const auto& p, const auto& q) { return p.z < q.z; }) -
      points.begin());
  // The first contact stencil seeds the impact cluster: a drop's film starts in free fall, and a
  // low rebound that falls back below its impact height (or lands again) must not be taken for it.
  std::size_t seed = n;
  for (std::size_t k = 0; k < n && seed == n; ++k)
    if (stencil[k] == Stencil::contact) seed = k;
  if (seed == n)
    throw std::invalid_argument(prefix(where) + "no impact: every frame is in free flight within " +
                                std::to_string(threshold) + " m/s^2 of -g");
  const auto settle = static_cast<std::size_t>(options.settle_frames);
  std::size_t lo = seed, hi = seed;
  for (bool grew = true; grew;) {
    grew = false;
    for (std::size_t d = 1; d <= settle && lo >= d; ++d)
      if (stencil[lo - d] == Stencil::contact) { lo -= d; grew = true; break; }
    for (std::size_t d = 1; d <= settle && hi + d < n; ++d)
      if (stencil[hi + d] == Stencil::contact) { hi += d; grew = true; break; }
  }
  for (std::size_t k = lo; k <= hi; ++k) b.contact_stencils += stencil[k] == Stencil::contact;
  b.impact_first = lo;
  b.impact_last = hi;

  const auto wanted = static_cast<std::size_t>(options.fit_frames);
  if (lo == 0 || hi + 1 >= n)
    throw std::invalid_argument(prefix(where) + "the impact is at the " + (lo == 0 ? "first" : "last") +
                                " tracked frame: no flight on that side");
  // Approach: back from frame lo-1 while the stencils stay free flight.
  std::size_t start = lo - 1, count_before = 1;
  while (count_before < wanted && start >= 1 && stencil[start] == Stencil::flight) { --start; ++count_before; }
  std::size_t end = hi + 1, count_after = 1;
  while (count_after < wanted && end + 1 < n && stencil[end] == Stencil::flight) { ++end; ++count_after; }
  const auto minimum = static_cast<std::size_t>(options.min_fit_frames);
  if (count_before < minimum || count_after < minimum)
    throw std::invalid_argument(prefix(where) + "free flight of only " + std::to_string(count_before) + " frames before and " +
                                std::to_string(count_after) + " after the impact; at least " + std::to_string(minimum) +
                                " needed on each side");
  b.approach = fit_side(points, start, count_before, options);
  b.rebound = fit_side(points, hi + 1, count_after, options);

  // Where the two parabolas meet, within the frames left out.
  const double t_from = points[lo - 1].time, t_to = points[hi + 1].time, t_ref = 0.5 * (t_from + t_to);
  const auto p = about(b.approach.z, t_ref), q = about(b.rebound.z, t_ref);
  const double a0 = p[0] - q[0], a1 = p[1] - q[1], a2 = p[2] - q[2];
  const std::vector<double> roots = real_roots(a0, a1, a2, t_to - t_from);
  double best = std::numeric_limits<double>::infinity();
  for (double s : roots)
    if (s >= t_from - t_ref && s <= t_to - t_ref && std::abs(s) < std::abs(best)) best = s;
  b.fits_meet = std::isfinite(best);
  b.impact_time = t_ref + (b.fits_meet ? best : 0.0);
  b.touch_time = b.release_time = b.impact_time;

  // Touch and release from the plate, if it is known and the silhouette's bottom was tracked.
  auto has_bottom = [&](std::size_t first, std::size_t count) {
    for (std::size_t i = first; i < first + count; ++i)
      if (!std::isfinite(points[i].bottom)) return false;
    return true;
  };
  const std::size_t release_count = std::min<std::size_t>(b.rebound.count, static_cast<std::size_t>(options.release_frames));
  if (std::isfinite(options.plate_height) && release_count >= 3 && has_bottom(b.approach.first, b.approach.count) &&
      has_bottom(b.rebound.first, release_count)) {
    double offset = 0.0;
    for (std::size_t i = b.approach.first; i < b.approach.first + b.approach.count; ++i)
      offset += points[i].z - points[i].bottom;
    offset /= static_cast<double>(b.approach.count);
    // Touch: approach.z(t) - offset = plate, the root in [t_from, t_to] nearest t_from.
    const auto a = about(b.approach.z, t_from);
    const double touch = smallest_root_in(a[0] - offset - options.plate_height, a[1], a[2], 0.0, t_to - t_from);
    // Release: a quadratic (three frames: exact) through the first rebound bottoms.
    FlightOptions bottom_fit = options;
    bottom_fit.fit_gravity = true;
    std::vector<TrackedPoint> bottoms;
    for (std::size_t i = b.rebound.first; i < b.rebound.first + release_count; ++i)
      bottoms.push_back({points[i].time, 0.0, points[i].bottom});
    const auto r = about(fit_side(bottoms, 0, bottoms.size(), bottom_fit).z, t_to);
    // Going back from t_to (s = t_to - t), the root nearest t_to.
    const double release = -smallest_root_in(r[0] - options.plate_height, -r[1], r[2], 0.0, t_to - t_from);
    if (std::isfinite(touch) && std::isfinite(release) && t_from + touch <= t_to + release) {
      b.timed_by_plate = true;
      b.touch_time = t_from + touch;
      b.release_time = t_to + release;
    }
  }
  b.approach_vx = b.approach.x.slope(b.touch_time);
  b.approach_vz = b.approach.z.slope(b.touch_time);
  b.rebound_vx = b.rebound.x.slope(b.release_time);
  b.rebound_vz = b.rebound.z.slope(b.release_time);
  return b;
}

}  // namespace calbench::imaging::track
