#include "imaging/batch.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace calbench::imaging {

namespace {

// The continued fraction of the regularised incomplete beta function (modified Lentz).
double beta_fraction(double a, double b, double x) {
  constexpr double tiny = 1e-300, eps = 1e-15;
  double c = 1.0, d = 1.0 - (a + b) * x / (a + 1.0);
  if (std::fabs(d) < tiny) d = tiny;
  d = 1.0 / d;
  double h = d;
  for (int m = 1; m <= 500; ++m) {
    const double m2 = 2.0 * m;
    double aa = m * (b - m) * x / ((a + m2 - 1.0) * (a + m2));
    d = 1.0 + aa * d;
    if (std::fabs(d) < tiny) d = tiny;
    c = 1.0 + aa / c;
    if (std::fabs(c) < tiny) c = tiny;
    d = 1.0 / d;
    h *= d * c;
    aa = -(a + m) * (a + b + m) * x / ((a + m2) * (a + m2 + 1.0));
    d = 1.0 + aa * d;
    if (std::fabs(d) < tiny) d = tiny;
    c = 1.0 + aa / c;
    if (std::fabs(c) < tiny) c = tiny;
    d = 1.0 / d;
    const double step = d * c;
    h *= step;
    if (std::fabs(step - 1.0) < eps) break;
  }
  return h;
}

// I_x(a, b).
double incomplete_beta(double a, double b, double x) {
  if (x <= 0.0) return 0.0;
  if (x >= 1.0) return 1.0;
  const double front =
      std::exp(std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) + b * std::log1p(-x));
  if (x < (a + 1.0) / (a + b + 2.0)) return front * beta_fraction(a, b, x) / a;
  return 1.0 - front * beta_fraction(b, a, 1.0 - x) / b;
}

double median_of(std::vector<double> v) {
  const std::size_t n = v.size();
  std::nth_element(v.begin(), v.begin() + n / 2, v.end());
  const double upper = v[n / 2];
  if (n % 2 == 1) return upper;
  return 0.5 * (upper + *std::max_element(v.begin(), v.begin() + n / 2));
}

}  // namespace

double student_t_cdf(double t, double dof) {
  if (!(dof > 0.0)) throw std::invalid_argument("student_t_cdf: degrees of freedom must be positive");
  const double tail = 0.5 * incomplete_beta(0.5 * dof, 0.5, dof / (dof + t * t));
  return t >= 0.0 ? 1.0 - tail : tail;
}

double student_t_quantile(double p, double dof) {
  if (!(p > 0.0 && p < 1.0) || !(dof > 0.0))
    throw std::invalid_argument("student_t_quantile: expected 0 < p < 1 and positive degrees of freedom, got p = " +
                                std::to_string(p) + ", dof = " + std::to_string(dof));
  if (p < 0.5) return -student_t_quantile(1.0 - p, dof);
  if (p == 0.5) return 0.0;
  double lo = 0.0, hi = 1.0;
  while (student_t_cdf(hi, dof) < p) hi *= 2.0;
  for (int i = 0; i < 200 && hi - lo > 1e-12 * std::max(1.0, hi); ++i) {
    const double mid = 0.5 * (lo + hi);
    (student_t_cdf(mid, dof) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

std::size_t SampleSummary::outliers() const {
  return static_cast<std::size_t>(std::count(outlier.begin(), outlier.end(), true));
}

SampleSummary summarise(std::span<const double> values) {
  if (values.empty()) throw std::invalid_argument("summarise: no values");
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  SampleSummary s;
  s.n = values.size();
  double sum = 0.0;
  for (const double v : values) sum += v;
  s.mean = sum / static_cast<double>(s.n);
  if (s.n >= 2) {
    double ss = 0.0;
    for (const double v : values) ss += (v - s.mean) * (v - s.mean);
    s.sd = std::sqrt(ss / static_cast<double>(s.n - 1));
    s.sem = s.sd / std::sqrt(static_cast<double>(s.n));
    s.t_975 = student_t_quantile(0.975, static_cast<double>(s.n - 1));
    s.ci95_low = s.mean - s.t_975 * s.sem;
    s.ci95_high = s.mean + s.t_975 * s.sem;
  } else {
    s.sd = s.sem = s.t_975 = s.ci95_low = s.ci95_high = nan;
  }
  const std::vector<double> all(values.begin(), values.end());
  s.median = median_of(all);
  std::vector<double> deviations(s.n);
  for (std::size_t i = 0; i < s.n; ++i) deviations[i] = std::fabs(values[i] - s.median);
  s.mad_scaled = mad_to_sd * median_of(deviations);
  s.outlier.assign(s.n, false);
  double kept = 0.0;
  std::size_t n_kept = 0;
  for (std::size_t i = 0; i < s.n; ++i) {
    s.outlier[i] = s.n >= outlier_min_n && s.mad_scaled > 0.0 && deviations[i] > outlier_scaled_mads * s.mad_scaled;
    if (!s.outlier[i]) {
      kept += values[i];
      ++n_kept;
    }
  }
  s.mean_without_outliers = n_kept > 0 ? kept / static_cast<double>(n_kept) : nan;
  return s;
}

}  // namespace calbench::imaging
