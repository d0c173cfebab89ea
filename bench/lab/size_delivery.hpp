#pragma once
// What a particle factory delivered against the size law it was given (section 2.2.2 of the paper:
// diameter and length uniform in 0.5-1 times the basic stalk's). A factory that gives up on a stalk
// that does not fit and draws another favours the small ones; this is how a run shows it did not.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace calbench::lab {

/// The delivered factors against the uniform law on [low, high].
struct SizeDelivery {
  std::size_t n = 0;
  double low = 0.0, high = 0.0;      ///< [1] the declared law
  double mean = 0.0, sd = 0.0;       ///< [1] of the delivered factors
  double declared_mean = 0.0;        ///< [1] (low + high) / 2
  /// Kolmogorov-Smirnov distance sup |F_n(x) - F(x)| to the declared law (0 for a point law that
  /// the factors match), and its asymptotic p-value (Kolmogorov's series; 1 for n = 0).
  double ks_distance = 0.0, ks_p_value = 1.0;
  std::vector<double> bin_edges;     ///< [1] histogram edges over [low, high]
  std::vector<std::size_t> counts;   ///< factors per bin (the last bin includes `high`)
};

/// Throws std::invalid_argument when low > high or a factor lies outside [low, high] (beyond
/// round-off).
SizeDelivery size_delivery(const std::vector<double>& factors, double low, double high, int bins = 10);

/// {"n", "mean", "sd", "declared_low", "declared_high", "declared_mean", "ks_distance",
///  "ks_p_value", "histogram_csv"} (histogram_csv: the artefact's file name, when given).
nlohmann::json size_delivery_json(const SizeDelivery& d, const std::string& histogram_csv = "");

/// "bin_low,bin_high,count,expected" with the declared law's expected count per bin.
std::string size_delivery_csv(const SizeDelivery& d);

}  // namespace calbench::lab
