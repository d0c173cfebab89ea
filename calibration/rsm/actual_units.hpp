#pragma once
// Exact conversion of a polynomial in coded factors x_f = (A_f - c_f) / h_f (c = centre,
// h = half range, see Factor) into a polynomial in the actual factors A_f, by binomial expansion
//   prod_f x_f^{p_f} = prod_f h_f^{-p_f} sum_{k=0}^{p_f} C(p_f, k) A_f^k (-c_f)^{p_f - k},
// summing the coefficient of every monomial. Works for any term list: a term absent from the
// coded model but produced by the expansion (a non-hierarchical model) is appended.
#include <vector>

#include "calibration/design/factor.hpp"
#include "calibration/rsm/polynomial.hpp"

namespace calbench::calibration {

/// The same function of the actual factors; factor names are taken from `factors`.
PolynomialModel to_actual_units(const PolynomialModel& coded, const std::vector<Factor>& factors);

}  // namespace calbench::calibration
