#include "calibration/design/space_filling.hpp"

#include <gsl/gsl_qrng.h>

#include <cmath>
#include <limits>
#include <memory>
#include <numeric>
#include <sstream>
#include <stdexcept>

namespace calbench::calibration {

namespace {
void check_runs(const char* what, int runs) {
  if (runs < 2)
    throw std::invalid_argument(std::string(what) + ": runs " + std::to_string(runs) +
                                "; expected at least 2 (give --runs N)");
  if (runs > 10'000'000) throw std::invalid_argument(std::string(what) + ": more than 10,000,000 runs");
}

Eigen::MatrixXd one_latin_hypercube(int n, int k, SeededRandom& random) {
  Eigen::MatrixXd u(n, k);
  std::vector<int> stratum(static_cast<std::size_t>(n));
  for (int j = 0; j < k; ++j) {
    std::iota(stratum.begin(), stratum.end(), 0);
    for (std::size_t i = stratum.size(); i > 1; --i) std::swap(stratum[i - 1], stratum[random.below(i)]);
    for (int i = 0; i < n; ++i) u(i, j) = (stratum[static_cast<std::size_t>(i)] + random.uniform()) / n;
  }
  return u;
}

Design from_unit_cube(const std::vector<Factor>& factors, const Eigen::MatrixXd& u, const std::string& kind) {
  Design d;
  d.kind = kind;
  d.factors = factors;
  d.coded = (2.0 * u.array() - 1.0).matrix();
  d.point_types.assign(static_cast<std::size_t>(u.rows()), PointType::space_filling);
  reset_order(d);
  return d;
}
}  // namespace

double min_pairwise_distance(const Eigen::MatrixXd& points) {
  double best = std::numeric_limits<double>::infinity();
  for (Eigen::Index a = 0; a < points.rows(); ++a)
    for (Eigen::Index b = a + 1; b < points.rows(); ++b)
      best = std::min(best, (points.row(a) - points.row(b)).norm());
  return best;
}

Eigen::MatrixXd unit_cube(const Design& design) { return ((design.coded.array() + 1.0) / 2.0).matrix(); }

Design latin_hypercube(const std::vector<Factor>& factors, const LatinHypercubeOptions& options) {
  check_runs("Latin hypercube", options.runs);
  if (options.restarts < 1)
    throw std::invalid_argument("Latin hypercube: restarts " + std::to_string(options.restarts) +
                                "; expected 1 or more");
  const int k = static_cast<int>(factors.size());
  SeededRandom random(options.seed);
  Eigen::MatrixXd best = one_latin_hypercube(options.runs, k, random);
  double best_distance = options.restarts > 1 ? min_pairwise_distance(best) : 0;
  for (int r = 1; r < options.restarts; ++r) {
    Eigen::MatrixXd candidate = one_latin_hypercube(options.runs, k, random);
    const double distance = min_pairwise_distance(candidate);
    if (distance > best_distance) {
      best = std::move(candidate);
      best_distance = distance;
    }
  }
  Design d = from_unit_cube(factors, best, "lhs");
  std::ostringstream s;
  s.precision(6);
  s << "lhs k=" << k << " runs=" << options.runs << " seed=" << options.seed << " restarts=" << options.restarts;
  if (options.restarts > 1) s << " maximin_distance_unit=" << best_distance;
  d.summary = s.str();
  return d;
}

Design sobol(const std::vector<Factor>& factors, int runs, int skip) {
  check_runs("Sobol", runs);
  const int k = static_cast<int>(factors.size());
  if (k < 1 || k > 40)
    throw std::invalid_argument("Sobol: " + std::to_string(k) + " factors; GSL's Sobol generator covers 1 to 40");
  if (skip < 0) throw std::invalid_argument("Sobol: skip " + std::to_string(skip) + "; expected 0 or more");
  std::unique_ptr<gsl_qrng, decltype(&gsl_qrng_free)> q(gsl_qrng_alloc(gsl_qrng_sobol, static_cast<unsigned>(k)),
                                                        &gsl_qrng_free);
  if (!q) throw std::runtime_error("Sobol: gsl_qrng_alloc failed");
  std::vector<double> point(static_cast<std::size_t>(k));
  for (int i = 0; i < skip; ++i) gsl_qrng_get(q.get(), point.data());
  Eigen::MatrixXd u(runs, k);
  for (int i = 0; i < runs; ++i) {
    gsl_qrng_get(q.get(), point.data());
    for (int j = 0; j < k; ++j) u(i, j) = point[static_cast<std::size_t>(j)];
  }
  Design d = from_unit_cube(factors, u, "sobol");
  d.summary = "sobol k=" + std::to_string(k) + " runs=" + std::to_string(runs) + " skip=" + std::to_string(skip) +
              " (gsl_qrng_sobol)";
  return d;
}

}  // namespace calbench::calibration
