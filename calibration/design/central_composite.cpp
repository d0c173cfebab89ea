#include "calibration/design/central_composite.hpp"

#include "calibration/table/data_table.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "calibration/design/factorial.hpp"

namespace calbench::calibration {

AlphaRule AlphaRule::parse(const std::string& text) {
  if (text == "rotatable") return {Kind::rotatable, 0};
  if (text == "face" || text == "face-centred" || text == "face-centered") return {Kind::face, 0};
  if (text == "spherical") return {Kind::spherical, 0};
  if (text == "orthogonal") return {Kind::orthogonal, 0};
  if (text == "practical") return {Kind::practical, 0};
  double v = 0;
  if (!parse_number(text, v) || v <= 0)
    throw std::invalid_argument("alpha '" + text +
                                "': expected rotatable, face, spherical, orthogonal, practical or a positive number");
  return {Kind::value, v};
}

std::string AlphaRule::name() const {
  switch (kind) {
    case Kind::rotatable: return "rotatable";
    case Kind::face: return "face";
    case Kind::spherical: return "spherical";
    case Kind::orthogonal: return "orthogonal";
    case Kind::practical: return "practical";
    case Kind::value: return "value";
  }
  return "unknown";
}

double ccd_alpha(const AlphaRule& rule, int k, int factorial_runs, int center_points) {
  const double f = factorial_runs;
  switch (rule.kind) {
    case AlphaRule::Kind::rotatable: return std::pow(f, 0.25);
    case AlphaRule::Kind::face: return 1.0;
    case AlphaRule::Kind::spherical: return std::sqrt(static_cast<double>(k));
    case AlphaRule::Kind::orthogonal: {
      const double n = f + 2.0 * k + center_points;
      return std::sqrt((std::sqrt(f * n) - f) / 2.0);
    }
    case AlphaRule::Kind::practical: return std::pow(static_cast<double>(k), 0.25);
    case AlphaRule::Kind::value: return rule.value;
  }
  return 0;
}

Design central_composite(const std::vector<Factor>& factors, const CentralCompositeOptions& options) {
  const int k = static_cast<int>(factors.size());
  if (k < 2) throw std::invalid_argument("central composite: needs at least 2 factors, " + std::to_string(k) + " given");
  if (k > 20) throw std::invalid_argument("central composite: at most 20 factors, " + std::to_string(k) + " given");
  if (options.center_points < 0)
    throw std::invalid_argument("central composite: center points " + std::to_string(options.center_points) +
                                "; expected 0 or more");
  const auto generators = parse_generators(options.generators, k);
  const Eigen::MatrixXd core = two_level_core(k, generators);
  const int f = static_cast<int>(core.rows());
  const double alpha = ccd_alpha(options.alpha, k, f, options.center_points);

  Design d;
  d.kind = "ccd";
  d.factors = factors;
  d.alpha = alpha;
  d.coded = Eigen::MatrixXd::Zero(f + 2 * k, k);
  d.coded.topRows(f) = core;
  d.point_types.assign(static_cast<std::size_t>(f), PointType::factorial);
  for (int j = 0; j < k; ++j) {
    d.coded(f + 2 * j, j) = -alpha;
    d.coded(f + 2 * j + 1, j) = alpha;
  }
  d.point_types.insert(d.point_types.end(), static_cast<std::size_t>(2 * k), PointType::axial);
  reset_order(d);
  add_center_points(d, options.center_points);
  if (!generators.empty()) {
    const auto rel = defining_relation(generators);
    d.resolution = rel.resolution;
    for (const auto& [word, negative] : rel.words) d.defining_relation.push_back("I = " + word_name(word, negative));
  }
  std::ostringstream s;
  s.precision(10);
  s << "ccd k=" << k << " core=" << f << (generators.empty() ? " (full)" : " (fractional)") << " alpha=" << alpha
    << " (" << options.alpha.name() << ") center=" << options.center_points << " runs=" << d.runs();
  d.summary = s.str();
  return d;
}

}  // namespace calbench::calibration
