#pragma once
// The one way calibration code reaches a model. An Evaluator takes a point in parameter space (one
// value per declared parameter, a seed, optionally a folder for its files) and returns an
// Evaluation: named quantities, each with mean, sd, n and the raw samples, a status and an error,
// the model's full result as text, and the artefact folder it wrote. The types are plain data, so
// designs, fits and optimisers are tested against analytic evaluators (evaluate/analytic.hpp) with
// known answers, and the virtual lab tests are one more implementation, in bench/ (a child
// `calbench run TEST` per point, bench/campaign/lab_evaluator.hpp).
//
// Batches: evaluate_batch() evaluates many points, up to `jobs` at once, and says when each one
// starts and ends. It keeps no state of its own: a caller that must survive being killed (the
// campaign runner) records each start and end in its own store and, on the next start, hands the
// batch only the points that are not done. The default runs them one after another in this thread;
// an implementation may run them in child processes or on other MPI ranks.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace calbench::calibration {

/// A point in parameter space: one value per parameter, in the order Evaluator::parameters() gives.
struct Point {
  std::vector<double> values;
  std::uint64_t seed = 1;           ///< the evaluation's random seed; replicates differ by seed only
  std::filesystem::path artefacts;  ///< a folder for the evaluation's files; empty: it writes none
};

/// One result of an evaluation over its samples (repeats of a measurement, noise draws).
struct Quantity {
  std::string name;
  double mean = std::numeric_limits<double>::quiet_NaN();
  double sd = std::numeric_limits<double>::quiet_NaN();  ///< sample sd (n - 1); NaN if unknown or n < 2
  int n = 0;
  std::vector<double> samples;  ///< may be empty when the model reports only a summary
  /// mean, sd and n of `samples`.
  static Quantity of_samples(std::string name, std::vector<double> samples);
  /// sd / sqrt(n); NaN when sd is.
  double se() const;
};

enum class EvaluationStatus {
  done,      ///< every quantity is there
  failed,    ///< this point could not be evaluated (a crash, a measurement that could not be made)
  rejected,  ///< the model rejected its input (a wrong setting): every point would fail alike
};
/// "done", "failed", "rejected".
std::string_view status_name(EvaluationStatus status);

struct Evaluation {
  EvaluationStatus status = EvaluationStatus::failed;
  std::string error;   ///< why it is not done; empty when done
  std::string detail;  ///< the model's own words on a failure (a child's stderr tail), if any
  std::vector<Quantity> quantities;
  std::string record;               ///< the model's full result as it gave it (a lab test's result.json)
  std::filesystem::path artefacts;  ///< the folder it wrote, if any
  std::string worker;               ///< who evaluated it when not this process (e.g. "rank 2"), or empty
  double wall_seconds = 0;

  bool done() const { return status == EvaluationStatus::done; }
  /// The quantity called `name`, or nullptr.
  const Quantity* find(std::string_view name) const;
  /// Its mean, if the evaluation is done and has it.
  std::optional<double> mean(std::string_view name) const;
};

/// What evaluate_batch reports. `started(i)` runs just before point i starts; `finished(i, e)`
/// when it has ended, and returns false to start no further point (those already started still end
/// and are reported). Either may be empty.
struct BatchHooks {
  std::function<void(std::size_t)> started;
  std::function<bool(std::size_t, const Evaluation&)> finished;
};

class Evaluator {
 public:
  virtual ~Evaluator() = default;
  /// The parameters' names, in the order of Point::values.
  virtual std::vector<std::string> parameters() const = 0;
  /// The quantities a done evaluation has, by name.
  virtual std::vector<std::string> quantities() const = 0;
  /// One point. A model's failure is an Evaluation that is not done; an exception means the
  /// evaluation could not even be attempted (a point of the wrong size, no process could start).
  virtual Evaluation evaluate(const Point& point) = 0;
  /// Every point in order, at most `jobs` at once (this default: one after another here).
  virtual void evaluate_batch(const std::vector<Point>& points, int jobs, const BatchHooks& hooks);
};

/// Every point through evaluate_batch, the evaluations in the points' order.
std::vector<Evaluation> evaluate_all(Evaluator& evaluator, const std::vector<Point>& points, int jobs = 1);

/// A point from named values: every parameter of `evaluator` must be named, and nothing else.
/// Throws std::invalid_argument naming the missing or unknown name.
Point point_from(const Evaluator& evaluator, const std::map<std::string, double>& values, std::uint64_t seed = 1);

/// Throws std::invalid_argument unless `point` has one value per parameter of `evaluator`.
void check_point(const Evaluator& evaluator, const Point& point);

}  // namespace calbench::calibration
