#pragma once
// Space-filling designs for computer experiments, on the unit cube u in [0, 1]^k mapped onto each
// factor's range: actual = low + u (high - low), i.e. coded = 2u - 1 (so the factor's range is the
// whole design region, not a factorial core inside it).
//
// Latin hypercube (McKay, Beckman & Conover 1979, Technometrics 21:239): each factor's range is cut
// into n equal strata and each stratum holds exactly one of the n points; the point lies uniformly
// within its stratum. The maximin variant keeps, of several seeded candidates, the one whose
// smallest pairwise distance is largest (Morris & Mitchell 1995, J. Stat. Plan. Inference 43:381,
// here by random restarts rather than their exchange algorithm).
//
// Sobol (Sobol' 1967, USSR Comput. Math. Math. Phys. 7:86): the first n points of the
// low-discrepancy sequence, from GSL's gsl_qrng_sobol (at most 40 dimensions; Bratley & Fox 1988
// direction numbers). GSL leaves out the sequence's first point (the origin, a corner of the
// region), so its first point is 0.5 in every dimension.
#include <cstdint>

#include "calibration/design/design.hpp"

namespace calbench::calibration {

struct LatinHypercubeOptions {
  int runs = 0;
  std::uint64_t seed = 0;
  int restarts = 1;  ///< candidates drawn; > 1 keeps the maximin one
};

Design latin_hypercube(const std::vector<Factor>& factors, const LatinHypercubeOptions& options);

/// `skip` points of the sequence are drawn and discarded first.
Design sobol(const std::vector<Factor>& factors, int runs, int skip = 0);

/// Smallest Euclidean distance between two rows (infinity for fewer than two rows).
double min_pairwise_distance(const Eigen::MatrixXd& points);

/// Unit-cube values of a space-filling design: (coded + 1) / 2.
Eigen::MatrixXd unit_cube(const Design& design);

}  // namespace calbench::calibration
