#include "calibration/evaluate/evaluator.hpp"

#include <cmath>
#include <stdexcept>

namespace calbench::calibration {

Quantity Quantity::of_samples(std::string name, std::vector<double> samples) {
  Quantity q;
  q.name = std::move(name);
  q.n = static_cast<int>(samples.size());
  if (q.n > 0) {
    double sum = 0;
    for (double v : samples) sum += v;
    q.mean = sum / q.n;
  }
  if (q.n > 1) {
    double ss = 0;
    for (double v : samples) ss += (v - q.mean) * (v - q.mean);
    q.sd = std::sqrt(ss / (q.n - 1));
  }
  q.samples = std::move(samples);
  return q;
}

double Quantity::se() const { return n > 0 ? sd / std::sqrt(static_cast<double>(n)) : std::nan(""); }

std::string_view status_name(EvaluationStatus status) {
  switch (status) {
    case EvaluationStatus::done: return "done";
    case EvaluationStatus::failed: return "failed";
    case EvaluationStatus::rejected: return "rejected";
  }
  return "failed";
}

const Quantity* Evaluation::find(std::string_view name) const {
  for (const auto& q : quantities)
    if (q.name == name) return &q;
  return nullptr;
}

std::optional<double> Evaluation::mean(std::string_view name) const {
  const Quantity* q = done() ? find(name) : nullptr;
  if (!q || !std::isfinite(q->mean)) return std::nullopt;
  return q->mean;
}

void Evaluator::evaluate_batch(const std::vector<Point>& points, int /*jobs*/, const BatchHooks& hooks) {
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (hooks.started) hooks.started(i);
    const Evaluation e = evaluate(points[i]);
    if (hooks.finished && !hooks.finished(i, e)) return;
  }
}

std::vector<Evaluation> evaluate_all(Evaluator& evaluator, const std::vector<Point>& points, int jobs) {
  std::vector<Evaluation> out(points.size());
  BatchHooks hooks;
  hooks.finished = [&](std::size_t i, const Evaluation& e) {
    out[i] = e;
    return true;
  };
  evaluator.evaluate_batch(points, jobs, hooks);
  return out;
}

Point point_from(const Evaluator& evaluator, const std::map<std::string, double>& values, std::uint64_t seed) {
  Point p;
  p.seed = seed;
  const auto names = evaluator.parameters();
  for (const auto& name : names) {
    const auto it = values.find(name);
    if (it == values.end()) throw std::invalid_argument("no value for the parameter '" + name + "'");
    p.values.push_back(it->second);
  }
  for (const auto& [name, v] : values) {
    bool known = false;
    for (const auto& n : names) known = known || n == name;
    if (!known) throw std::invalid_argument("'" + name + "' is not a parameter of this evaluator");
  }
  return p;
}

void check_point(const Evaluator& evaluator, const Point& point) {
  const auto n = evaluator.parameters().size();
  if (point.values.size() != n)
    throw std::invalid_argument("a point of " + std::to_string(point.values.size()) + " values for " +
                                std::to_string(n) + " parameters");
}

}  // namespace calbench::calibration
