#pragma once
// A batch of repeats: the paper photographs its repose test 20 times (section 2.4.1) and reports the
// mean and standard deviation. This file holds the statistics of such a batch (no OpenCV): the
// summary of one group of angles with a Student t interval for its mean, and the outlier rule.
//
// Outlier rule: a value is flagged if it lies more than 3 scaled median absolute deviations from
// the group's median, |x - median| > 3 * 1.4826 * median(|x - median|) (1.4826 makes the MAD a
// consistent estimate of the standard deviation of a normal sample). The median and MAD are not
// pulled by the outlier itself, unlike a rule in mean and standard deviation. A group with MAD = 0
// (all values equal, or more than half of them) flags nothing, and so does a group of fewer than
// outlier_min_n values: with 3 or 4 the MAD is one or two small deviations and flags ordinary
// scatter. Flagged values are reported, not removed: the summary's mean includes them, and
// mean_without_outliers is given beside it.
#include <cstddef>
#include <span>
#include <vector>

namespace calbench::imaging {

/// The p-quantile of Student's t distribution with `dof` degrees of freedom (dof > 0, 0 < p < 1),
/// by bisection on the distribution function written with the regularised incomplete beta
/// function; accurate to about 1e-10. Throws std::invalid_argument outside that domain.
double student_t_quantile(double p, double dof);

/// The distribution function of Student's t with `dof` degrees of freedom at `t`.
double student_t_cdf(double t, double dof);

inline constexpr double outlier_scaled_mads = 3.0;
inline constexpr std::size_t outlier_min_n = 7;
inline constexpr double mad_to_sd = 1.482602218505602;  ///< 1 / Phi^-1(3/4)

struct SampleSummary {
  std::size_t n = 0;
  double mean = 0.0;
  double sd = 0.0;           ///< sample standard deviation (n - 1); NaN for n < 2
  double sem = 0.0;          ///< sd / sqrt(n); NaN for n < 2
  double t_975 = 0.0;        ///< Student t quantile 0.975 at n - 1 degrees of freedom; NaN for n < 2
  double ci95_low = 0.0;     ///< mean -/+ t_975 * sem: the two-sided 95% interval of the mean; NaN for n < 2
  double ci95_high = 0.0;
  double median = 0.0;
  double mad_scaled = 0.0;   ///< 1.4826 * median absolute deviation from the median
  std::vector<bool> outlier; ///< per value, by the rule in the file comment
  double mean_without_outliers = 0.0;
  std::size_t outliers() const;
};

/// Summarises `values` (at least one). Throws std::invalid_argument for an empty span.
SampleSummary summarise(std::span<const double> values);

}  // namespace calbench::imaging
