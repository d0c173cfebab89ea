#include "calibration/rsm/actual_units.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

namespace calbench::calibration {

namespace {
double binomial(int n, int k) {
  double c = 1;
  for (int i = 1; i <= k; ++i) c = c * (n - k + i) / i;
  return c;
}
}  // namespace

PolynomialModel to_actual_units(const PolynomialModel& coded, const std::vector<Factor>& factors) {
  const std::size_t k = factors.size();
  if (coded.factor_names.size() != k)
    throw std::invalid_argument("actual units: the model has " + std::to_string(coded.factor_names.size()) +
                                " factors but " + std::to_string(k) + " factor ranges were given");
  std::map<std::vector<int>, double> sum;
  for (std::size_t t = 0; t < coded.terms.size(); ++t) {
    // Expand factor by factor: `partial` maps actual-unit monomials to their coefficients.
    std::map<std::vector<int>, double> partial{{std::vector<int>(k, 0), coded.coefficients(static_cast<Eigen::Index>(t))}};
    for (std::size_t f = 0; f < k; ++f) {
      const int power = coded.terms[t].powers[f];
      if (power == 0) continue;
      const double c = factors[f].center(), h = factors[f].half_range();
      std::map<std::vector<int>, double> next;
      for (const auto& [powers, coefficient] : partial)
        for (int j = 0; j <= power; ++j) {
          auto p = powers;
          p[f] += j;
          next[p] += coefficient * binomial(power, j) * std::pow(-c, power - j) / std::pow(h, power);
        }
      partial = std::move(next);
    }
    for (const auto& [powers, coefficient] : partial) sum[powers] += coefficient;
  }

  PolynomialModel actual;
  for (const auto& f : factors) actual.factor_names.push_back(f.name);
  actual.terms = coded.terms;
  std::vector<Term> added;
  for (const auto& entry : sum) {
    Term t{entry.first};
    if (std::find(actual.terms.begin(), actual.terms.end(), t) == actual.terms.end()) added.push_back(t);
  }
  // New terms go after the model's own, lowest order first (the intercept, then main effects, ...).
  std::stable_sort(added.begin(), added.end(), [](const Term& a, const Term& b) { return a.order() < b.order(); });
  actual.terms.insert(actual.terms.end(), added.begin(), added.end());
  actual.coefficients.resize(static_cast<Eigen::Index>(actual.terms.size()));
  for (std::size_t t = 0; t < actual.terms.size(); ++t) {
    const auto it = sum.find(actual.terms[t].powers);
    actual.coefficients(static_cast<Eigen::Index>(t)) = it == sum.end() ? 0.0 : it->second;
  }
  return actual;
}

}  // namespace calbench::calibration
