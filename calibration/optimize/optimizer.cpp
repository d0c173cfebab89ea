#include "calibration/optimize/optimizer.hpp"

#include <gsl/gsl_multimin.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "calibration/design/space_filling.hpp"

namespace calbench::calibration {

ResponseFunction coded_response(PolynomialModel model) {
  return [m = std::move(model)](const Eigen::VectorXd& x) { return m.predict(x); };
}

ResponseFunction actual_response(PolynomialModel model, std::vector<Factor> factors) {
  return [m = std::move(model), f = std::move(factors)](const Eigen::VectorXd& x) {
    Eigen::VectorXd a(x.size());
    for (Eigen::Index i = 0; i < x.size(); ++i) a(i) = f[static_cast<std::size_t>(i)].to_actual(x(i));
    return m.predict(a);
  };
}

void DesirabilityProblem::set_factorial_box() {
  const auto k = static_cast<Eigen::Index>(factors.size());
  lower = Eigen::VectorXd::Constant(k, -1.0);
  upper = Eigen::VectorXd::Constant(k, 1.0);
}

void DesirabilityProblem::set_actual_bounds(const std::vector<Factor>& bounds) {
  if (lower.size() != static_cast<Eigen::Index>(factors.size())) set_factorial_box();
  for (const auto& b : bounds) {
    const auto it = std::find_if(factors.begin(), factors.end(), [&](const Factor& f) { return f.name == b.name; });
    if (it == factors.end()) {
      std::string known;
      for (const auto& f : factors) known += (known.empty() ? "" : ", ") + f.name;
      throw std::invalid_argument("bounds: '" + b.name + "' is not a factor; factors are " + known);
    }
    const auto i = static_cast<Eigen::Index>(it - factors.begin());
    lower(i) = it->to_coded(b.low);
    upper(i) = it->to_coded(b.high);
  }
}

void DesirabilityProblem::validate() const {
  const auto k = static_cast<Eigen::Index>(factors.size());
  if (k == 0) throw std::invalid_argument("optimisation: no factors");
  if (lower.size() != k || upper.size() != k)
    throw std::invalid_argument("optimisation: bounds for " + std::to_string(lower.size()) + " factors, expected " +
                                std::to_string(k));
  for (Eigen::Index i = 0; i < k; ++i)
    if (!(upper(i) > lower(i)) || !std::isfinite(lower(i)) || !std::isfinite(upper(i))) {
      std::ostringstream s;
      const auto& f = factors[static_cast<std::size_t>(i)];
      s << "bounds of factor '" << f.name << "': [" << f.to_actual(lower(i)) << ", " << f.to_actual(upper(i))
        << "] is empty; expected low < high";
      throw std::invalid_argument(s.str());
    }
  if (responses.size() != goals.size())
    throw std::invalid_argument("optimisation: " + std::to_string(responses.size()) + " responses but " +
                                std::to_string(goals.size()) + " goals");
  if (goals.empty()) throw std::invalid_argument("optimisation: no response goal given");
  for (const auto& g : goals) g.validate();
}

namespace {

Eigen::VectorXd predict_all(const DesirabilityProblem& p, const Eigen::VectorXd& x) {
  Eigen::VectorXd y(static_cast<Eigen::Index>(p.responses.size()));
  for (std::size_t j = 0; j < p.responses.size(); ++j) y(static_cast<Eigen::Index>(j)) = p.responses[j](x);
  return y;
}

// How far the responses are outside the limits that make D = 0, in units of each limit span.
double infeasibility(const DesirabilityProblem& p, const Eigen::VectorXd& y) {
  double v = 0;
  for (std::size_t j = 0; j < p.goals.size(); ++j) {
    const auto& g = p.goals[j];
    const double yj = y(static_cast<Eigen::Index>(j));
    if (!std::isfinite(yj)) return std::numeric_limits<double>::max();
    const double span = g.upper - g.lower;
    switch (g.goal) {
      case Goal::none: break;
      case Goal::maximize: v += std::max(0.0, g.lower - yj) / span; break;
      case Goal::minimize: v += std::max(0.0, yj - g.upper) / span; break;
      case Goal::target:
      case Goal::in_range: v += std::max({0.0, g.lower - yj, yj - g.upper}) / span; break;
    }
  }
  return v;
}

// Nelder–Mead on z with x = c + h sin(z): every trial point is inside the box.
class BoxedSimplex {
 public:
  using Objective = std::function<double(const Eigen::VectorXd&)>;
  BoxedSimplex(Eigen::VectorXd lower, Eigen::VectorXd upper)
      : c_((lower + upper) / 2), h_((upper - lower) / 2) {}

  Eigen::VectorXd to_x(const gsl_vector* z) const {
    Eigen::VectorXd x(c_.size());
    for (Eigen::Index i = 0; i < x.size(); ++i)
      x(i) = std::clamp(c_(i) + h_(i) * std::sin(gsl_vector_get(z, static_cast<std::size_t>(i))), c_(i) - h_(i),
                        c_(i) + h_(i));
    return x;
  }

  Eigen::VectorXd minimize(const Objective& f, const Eigen::VectorXd& x0, int max_iterations, double tolerance) const {
    const auto n = static_cast<std::size_t>(x0.size());
    struct Context {
      const BoxedSimplex* self;
      const Objective* f;
    } context{this, &f};
    gsl_multimin_function fn;
    fn.n = n;
    fn.params = &context;
    fn.f = [](const gsl_vector* z, void* params) {
      auto* ctx = static_cast<Context*>(params);
      return (*ctx->f)(ctx->self->to_x(z));
    };
    std::unique_ptr<gsl_vector, decltype(&gsl_vector_free)> z(gsl_vector_alloc(n), &gsl_vector_free);
    std::unique_ptr<gsl_vector, decltype(&gsl_vector_free)> step(gsl_vector_alloc(n), &gsl_vector_free);
    for (std::size_t i = 0; i < n; ++i) {
      const auto ii = static_cast<Eigen::Index>(i);
      gsl_vector_set(z.get(), i, std::asin(std::clamp((x0(ii) - c_(ii)) / h_(ii), -1.0, 1.0)));
      gsl_vector_set(step.get(), i, 0.2);
    }
    std::unique_ptr<gsl_multimin_fminimizer, decltype(&gsl_multimin_fminimizer_free)> s(
        gsl_multimin_fminimizer_alloc(gsl_multimin_fminimizer_nmsimplex2, n), &gsl_multimin_fminimizer_free);
    gsl_multimin_fminimizer_set(s.get(), &fn, z.get(), step.get());
    for (int it = 0; it < max_iterations; ++it) {
      if (gsl_multimin_fminimizer_iterate(s.get()) != GSL_SUCCESS) break;
      if (gsl_multimin_test_size(gsl_multimin_fminimizer_size(s.get()), tolerance) == GSL_SUCCESS) break;
    }
    return to_x(gsl_multimin_fminimizer_x(s.get()));
  }

 private:
  Eigen::VectorXd c_, h_;
};

double scaled_distance(const Eigen::VectorXd& a, const Eigen::VectorXd& b, const Eigen::VectorXd& width) {
  return ((a - b).array() / width.array()).matrix().norm();
}

// k - rank of the binding constraints' gradients at x (see the header).
int local_dimension(const DesirabilityProblem& p, const Solution& s) {
  const auto k = s.coded.size();
  const Eigen::VectorXd width = p.upper - p.lower;
  std::vector<Eigen::VectorXd> rows;
  for (std::size_t j = 0; j < p.goals.size(); ++j) {
    const auto& g = p.goals[j];
    const double d = s.desirabilities(static_cast<Eigen::Index>(j));
    const bool binding = g.goal == Goal::target || ((g.goal == Goal::maximize || g.goal == Goal::minimize) && d < 1);
    if (!binding) continue;
    Eigen::VectorXd grad(k);
    for (Eigen::Index i = 0; i < k; ++i) {
      const double step = 1e-6 * width(i);
      Eigen::VectorXd a = s.coded, b = s.coded;
      a(i) += step;
      b(i) -= step;
      grad(i) = (p.responses[j](a) - p.responses[j](b)) / (2 * step) * width(i);
    }
    if (grad.norm() < 1e-9 * std::max(1.0, std::abs(s.predicted(static_cast<Eigen::Index>(j)))))
      return 0;  // a stationary point: see the limitation in the header
    rows.push_back(grad.normalized());
  }
  for (Eigen::Index i = 0; i < k; ++i) {
    if (s.coded(i) - p.lower(i) < 1e-6 * width(i) || p.upper(i) - s.coded(i) < 1e-6 * width(i)) {
      Eigen::VectorXd e = Eigen::VectorXd::Zero(k);
      e(i) = 1;
      rows.push_back(e);
    }
  }
  if (rows.empty()) return static_cast<int>(k);
  Eigen::MatrixXd j(static_cast<Eigen::Index>(rows.size()), k);
  for (std::size_t r = 0; r < rows.size(); ++r) j.row(static_cast<Eigen::Index>(r)) = rows[r].transpose();
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(j);
  svd.setThreshold(1e-6);
  return static_cast<int>(k - svd.rank());
}

}  // namespace

Solution evaluate(const DesirabilityProblem& p, const Eigen::VectorXd& coded) {
  Solution s;
  s.coded = coded;
  s.actual.resize(coded.size());
  for (Eigen::Index i = 0; i < coded.size(); ++i) s.actual(i) = p.factors[static_cast<std::size_t>(i)].to_actual(coded(i));
  s.predicted = predict_all(p, coded);
  s.desirabilities.resize(s.predicted.size());
  for (std::size_t j = 0; j < p.goals.size(); ++j)
    s.desirabilities(static_cast<Eigen::Index>(j)) = desirability(p.goals[j], s.predicted(static_cast<Eigen::Index>(j)));
  s.desirability = composite_desirability(p.goals, s.predicted);
  return s;
}

OptimizationResult optimize_desirability(const DesirabilityProblem& p, const OptimizerOptions& o) {
  p.validate();
  if (o.starts < 1) throw std::invalid_argument("starts " + std::to_string(o.starts) + "; expected 1 or more");
  if (!(o.cluster_radius > 0)) throw std::invalid_argument("cluster radius must be positive");
  if (!(o.near_optimal > 0 && o.near_optimal <= 1)) throw std::invalid_argument("near_optimal must be in (0, 1]");
  const auto k = static_cast<Eigen::Index>(p.factors.size());
  const Eigen::VectorXd width = p.upper - p.lower;

  // Seeded starts covering the box: a Latin hypercube on the unit cube, mapped onto the bounds.
  Eigen::MatrixXd starts(o.starts, k);
  if (o.starts == 1) {
    starts.row(0) = ((p.lower + p.upper) / 2).transpose();
  } else {
    std::vector<Factor> unit(static_cast<std::size_t>(k));
    const Eigen::MatrixXd u = unit_cube(latin_hypercube(unit, {o.starts, o.seed, 1}));
    for (Eigen::Index r = 0; r < o.starts; ++r)
      starts.row(r) = (p.lower.array() + u.row(r).transpose().array() * width.array()).transpose();
  }

  const BoxedSimplex simplex(p.lower, p.upper);
  const BoxedSimplex::Objective objective = [&p](const Eigen::VectorXd& x) {
    const Eigen::VectorXd y = predict_all(p, x);
    const double d = composite_desirability(p.goals, y);
    return d > 0 ? -d : infeasibility(p, y);
  };
  std::vector<Solution> ends;
  ends.reserve(static_cast<std::size_t>(o.starts));
  for (Eigen::Index r = 0; r < o.starts; ++r)
    ends.push_back(evaluate(p, simplex.minimize(objective, starts.row(r).transpose(), o.max_iterations, o.tolerance)));

  // Distinct solutions: greedy clustering, best D first; each cluster is represented by its best.
  std::vector<std::size_t> order(ends.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return ends[a].desirability > ends[b].desirability; });
  OptimizationResult result;
  result.starts = o.starts;
  std::vector<int> cluster_of(ends.size(), -1);
  for (std::size_t idx : order) {
    for (std::size_t c = 0; c < result.solutions.size(); ++c)
      if (scaled_distance(ends[idx].coded, result.solutions[c].coded, width) < o.cluster_radius) {
        cluster_of[idx] = static_cast<int>(c);
        ++result.solutions[c].starts;
        break;
      }
    if (cluster_of[idx] < 0) {
      cluster_of[idx] = static_cast<int>(result.solutions.size());
      result.solutions.push_back(ends[idx]);
      result.solutions.back().starts = 1;
    }
  }

  // The near-optimal set: its size, dimension and extent.
  OptimalSet& set = result.optimal_set;
  const double best = result.solutions.front().desirability;
  set.threshold = o.near_optimal * best;
  set.coded_min = Eigen::VectorXd::Constant(k, std::numeric_limits<double>::infinity());
  set.coded_max = Eigen::VectorXd::Constant(k, -std::numeric_limits<double>::infinity());
  std::vector<bool> counted(result.solutions.size(), false);
  std::vector<std::size_t> near;
  for (std::size_t i = 0; i < ends.size(); ++i) {
    if (!(ends[i].desirability >= set.threshold) || best <= 0) continue;
    near.push_back(i);
    ++set.near_optimal_starts;
    set.coded_min = set.coded_min.cwiseMin(ends[i].coded);
    set.coded_max = set.coded_max.cwiseMax(ends[i].coded);
    const auto c = static_cast<std::size_t>(cluster_of[i]);
    if (!counted[c]) {
      counted[c] = true;
      ++set.near_optimal_solutions;
      set.dimension = std::max(set.dimension, local_dimension(p, result.solutions[c]));
    }
  }
  if (near.empty()) {
    set.coded_min = set.coded_max = result.solutions.front().coded;
  }
  // Every start ending at one point is the evidence that the optimum is a point, whatever the
  // local rank test says (a saturated goal, d = 1 at a single point, binds nothing there).
  if (set.near_optimal_solutions < 2) set.dimension = 0;
  set.is_surface = set.dimension >= 1;

  if (set.is_surface && o.refine_extent) {
    // Widen each factor's range: minimise -s x_i subject to D >= threshold by an exact penalty
    // (the weight far exceeds any multiplier here: D moves by at most ~1 per unit of scaled x).
    // The simplex stalls on the kink where the penalty starts, so each search is restarted from
    // its own end point until it stops improving, from the few most extreme near-optimal ends.
    constexpr double penalty = 1e3;
    constexpr std::size_t searches = 4;
    constexpr int restarts = 8;
    for (Eigen::Index i = 0; i < k; ++i)
      for (double sign : {-1.0, 1.0}) {
        std::vector<std::size_t> from = near;
        std::stable_sort(from.begin(), from.end(),
                         [&](std::size_t a, std::size_t b) { return sign * ends[a].coded(i) > sign * ends[b].coded(i); });
        from.resize(std::min(from.size(), searches));
        const BoxedSimplex::Objective extreme = [&](const Eigen::VectorXd& x) {
          const double d = composite_desirability(p.goals, predict_all(p, x));
          return -sign * x(i) / width(i) + penalty * std::max(0.0, set.threshold - d);
        };
        for (std::size_t f : from) {
          Eigen::VectorXd x = ends[f].coded;
          double value = extreme(x);
          for (int r = 0; r < restarts; ++r) {
            const Eigen::VectorXd next = simplex.minimize(extreme, x, o.max_iterations, o.tolerance);
            const double next_value = extreme(next);
            if (!(next_value < value - 1e-12)) break;
            x = next;
            value = next_value;
          }
          if (evaluate(p, x).desirability >= set.threshold) {
            set.coded_min(i) = std::min(set.coded_min(i), x(i));
            set.coded_max(i) = std::max(set.coded_max(i), x(i));
          }
        }
      }
  }
  // Rank: by D, read to 1e-6 (the simplex's own precision), then nearest the centre of the box
  // first, where a fitted model's prediction variance is smallest; on a surface of D = 1 this puts
  // the best-supported of the equally desirable settings first instead of an arbitrary one.
  const Eigen::VectorXd mid = (p.lower + p.upper) / 2;
  auto rank_key = [&](const Solution& s) {
    return std::make_pair(-std::floor(s.desirability * 1e6), scaled_distance(s.coded, mid, width));
  };
  std::stable_sort(result.solutions.begin(), result.solutions.end(),
                   [&](const Solution& a, const Solution& b) { return rank_key(a) < rank_key(b); });
  set.actual_min.resize(k);
  set.actual_max.resize(k);
  for (Eigen::Index i = 0; i < k; ++i) {
    const auto& f = p.factors[static_cast<std::size_t>(i)];
    set.actual_min(i) = f.to_actual(set.coded_min(i));
    set.actual_max(i) = f.to_actual(set.coded_max(i));
  }
  return result;
}

}  // namespace calbench::calibration
