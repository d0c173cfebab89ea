#include "bench/lab/size_delivery.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <stdexcept>

namespace calbench::lab {
namespace {

// P(sqrt(n) D > x) for large n: 2 sum_k (-1)^(k-1) exp(-2 k^2 x^2) [Kolmogorov 1933].
double kolmogorov_tail(double x) {
  if (x <= 0.0) return 1.0;
  double sum = 0.0;
  for (int k = 1; k <= 100; ++k) {
    const double term = std::exp(-2.0 * k * k * x * x);
    sum += (k % 2 == 1 ? 2.0 : -2.0) * term;
    if (term < 1e-16) break;
  }
  return std::clamp(sum, 0.0, 1.0);
}

}  // namespace

SizeDelivery size_delivery(const std::vector<double>& factors, double low, double high, int bins) {
  if (!(low <= high)) throw std::invalid_argument("size delivery: the law's low end exceeds its high end");
  if (bins < 1) throw std::invalid_argument("size delivery: at least one histogram bin");
  SizeDelivery d;
  d.n = factors.size();
  d.low = low;
  d.high = high;
  d.declared_mean = 0.5 * (low + high);
  const double width = high - low, slack = 1e-9 * std::max(1.0, std::abs(high));
  for (double f : factors)
    if (f < low - slack || f > high + slack)
      throw std::invalid_argument("size delivery: factor " + std::to_string(f) + " outside the declared law [" +
                                  std::to_string(low) + ", " + std::to_string(high) + "]");
  for (int b = 0; b <= bins; ++b) d.bin_edges.push_back(low + width * b / bins);
  d.counts.assign(static_cast<std::size_t>(bins), 0);
  if (d.n == 0) return d;
  d.mean = std::accumulate(factors.begin(), factors.end(), 0.0) / static_cast<double>(d.n);
  double squares = 0.0;
  for (double f : factors) squares += (f - d.mean) * (f - d.mean);
  d.sd = d.n > 1 ? std::sqrt(squares / static_cast<double>(d.n - 1)) : 0.0;
  std::vector<double> sorted = factors;
  std::sort(sorted.begin(), sorted.end());
  const double n = static_cast<double>(d.n);
  for (std::size_t i = 0; i < d.n; ++i) {
    // The law's CDF; a point law (width 0) steps from 0 to 1 at `low`.
    const double cdf = width > 0.0 ? std::clamp((sorted[i] - low) / width, 0.0, 1.0) : (sorted[i] >= low ? 1.0 : 0.0);
    d.ks_distance = std::max({d.ks_distance, (static_cast<double>(i) + 1.0) / n - cdf, cdf - static_cast<double>(i) / n});
    const int bin = width > 0.0 ? std::clamp(static_cast<int>((sorted[i] - low) / width * bins), 0, bins - 1) : 0;
    ++d.counts[static_cast<std::size_t>(bin)];
  }
  if (width == 0.0) d.ks_distance = 0.0;  // every factor is the point (checked above)
  // Stephens's small-sample correction of the asymptotic law.
  const double root = std::sqrt(n);
  d.ks_p_value = kolmogorov_tail((root + 0.12 + 0.11 / root) * d.ks_distance);
  return d;
}

nlohmann::json size_delivery_json(const SizeDelivery& d, const std::string& histogram_csv) {
  nlohmann::json j = {{"n", d.n},
                      {"mean", d.mean},
                      {"sd", d.sd},
                      {"declared_low", d.low},
                      {"declared_high", d.high},
                      {"declared_mean", d.declared_mean},
                      {"ks_distance", d.ks_distance},
                      {"ks_p_value", d.ks_p_value}};
  if (!histogram_csv.empty()) j["histogram_csv"] = histogram_csv;
  return j;
}

std::string size_delivery_csv(const SizeDelivery& d) {
  std::ostringstream out;
  out << "bin_low,bin_high,count,expected\n";
  const double per_bin = static_cast<double>(d.n) / static_cast<double>(d.counts.size());
  for (std::size_t b = 0; b < d.counts.size(); ++b)
    out << d.bin_edges[b] << ',' << d.bin_edges[b + 1] << ',' << d.counts[b] << ',' << per_bin << '\n';
  return out.str();
}

}  // namespace calbench::lab
