#include "calibration/rsm/anova.hpp"

#include <cmath>
#include <limits>

#include <gsl/gsl_cdf.h>

namespace calbench::calibration {

std::vector<std::vector<int>> replicate_groups(const Eigen::MatrixXd& settings) {
  std::vector<std::vector<int>> groups;
  for (Eigen::Index i = 0; i < settings.rows(); ++i) {
    bool placed = false;
    for (auto& g : groups)
      if ((settings.row(g.front()) - settings.row(i)).cwiseAbs().maxCoeff() <= 1e-9) {
        g.push_back(static_cast<int>(i));
        placed = true;
        break;
      }
    if (!placed) groups.push_back({static_cast<int>(i)});
  }
  return groups;
}

namespace {
AnovaRow tested_row(std::string source, double ss, int df, double ms_denominator, int df_denominator) {
  AnovaRow row{std::move(source), ss, df, std::nullopt, std::nullopt, std::nullopt};
  if (df <= 0) return row;
  row.ms = ss / df;
  if (df_denominator > 0 && ms_denominator > 0) {
    row.f = *row.ms / ms_denominator;
    row.p = gsl_cdf_fdist_Q(*row.f, df, df_denominator);
  }
  return row;
}
}  // namespace

std::vector<AnovaRow> anova_table(const LeastSquaresFit& fit, const Eigen::VectorXd& y,
                                  const std::vector<std::string>& term_names, bool has_intercept,
                                  const Eigen::MatrixXd& settings) {
  const double mean = y.mean();
  const double ss_total = (y.array() - mean).square().sum();
  const double ss_model = (fit.fitted.array() - mean).square().sum();
  const int df_error = fit.residual_df();
  const double ms_error = df_error > 0 ? fit.sse / df_error : std::numeric_limits<double>::quiet_NaN();
  const int first_term = has_intercept ? 1 : 0;

  std::vector<AnovaRow> rows;
  rows.push_back(tested_row("Model", ss_model, fit.parameters - first_term, ms_error, df_error));
  for (int j = first_term; j < fit.parameters; ++j) {
    // Partial SS of term j: the drop in SSE when it leaves, b_j^2 / [(X'X)^-1]_jj.
    const double b = fit.coefficients(j);
    rows.push_back(tested_row(term_names.at(static_cast<std::size_t>(j)), b * b / fit.covariance_unscaled(j, j), 1,
                              ms_error, df_error));
  }
  AnovaRow residual{"Residual", fit.sse, df_error, std::nullopt, std::nullopt, std::nullopt};
  if (df_error > 0) residual.ms = ms_error;
  rows.push_back(residual);

  const auto groups = replicate_groups(settings);
  double ss_pure = 0;
  for (const auto& g : groups) {
    double group_mean = 0;
    for (int i : g) group_mean += y(i);
    group_mean /= static_cast<double>(g.size());
    for (int i : g) ss_pure += (y(i) - group_mean) * (y(i) - group_mean);
  }
  const int df_pure = fit.runs - static_cast<int>(groups.size());
  const int df_lack = df_error - df_pure;
  if (df_pure > 0 && df_lack > 0) {
    const double ms_pure = ss_pure / df_pure;
    rows.push_back(tested_row("Lack of Fit", fit.sse - ss_pure, df_lack, ms_pure, df_pure));
    AnovaRow pure{"Pure Error", ss_pure, df_pure, ms_pure, std::nullopt, std::nullopt};
    rows.push_back(pure);
  }
  rows.push_back(AnovaRow{"Cor Total", ss_total, fit.runs - 1, std::nullopt, std::nullopt, std::nullopt});
  return rows;
}

}  // namespace calbench::calibration
