#include "calibration/rsm/diagnostics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include <gsl/gsl_cdf.h>

namespace calbench::calibration {

Diagnostics residual_diagnostics(const LeastSquaresFit& fit, const Eigen::VectorXd& y) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const Eigen::Index n = y.size();
  const int p = fit.parameters;
  const int df = fit.residual_df();
  const double sigma2 = fit.residual_variance();

  Diagnostics d;
  d.actual = y;
  d.predicted = fit.fitted;
  d.residual = fit.residuals;
  d.leverage = fit.leverage;
  d.studentized_internal.resize(n);
  d.studentized_external.resize(n);
  d.cooks_distance.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double h = fit.leverage(i), e = fit.residuals(i);
    // A run with leverage 1 is fitted exactly whatever its value: it has no residual to study.
    const bool defined = df > 0 && 1 - h > 1e-10;
    const double r = defined ? e / std::sqrt(sigma2 * (1 - h)) : nan;
    d.studentized_internal(i) = r;
    const double sigma2_without = defined && df > 1 ? (df * sigma2 - e * e / (1 - h)) / (df - 1) : nan;
    d.studentized_external(i) = sigma2_without > 0 ? e / std::sqrt(sigma2_without * (1 - h)) : nan;
    d.cooks_distance(i) = defined ? r * r * h / (p * (1 - h)) : nan;
  }

  std::vector<int> order(static_cast<std::size_t>(n));
  std::iota(order.begin(), order.end(), 0);
  // NaN residuals sort last so the others keep their places.
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    const double ta = d.studentized_external(a), tb = d.studentized_external(b);
    if (std::isnan(ta)) return false;
    if (std::isnan(tb)) return true;
    return ta < tb;
  });
  d.normal_plot_run = order;
  d.normal_plot_residual.resize(n);
  d.normal_plot_probability_percent.resize(n);
  d.normal_plot_z.resize(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const double position = (static_cast<double>(k) + 0.5) / static_cast<double>(n);
    d.normal_plot_residual(k) = d.studentized_external(order[static_cast<std::size_t>(k)]);
    d.normal_plot_probability_percent(k) = 100 * position;
    d.normal_plot_z(k) = gsl_cdf_ugaussian_Pinv(position);
  }
  return d;
}

}  // namespace calbench::calibration
