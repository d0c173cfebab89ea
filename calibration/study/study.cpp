#include "calibration/study/study.hpp"

#include <algorithm>
#include <cstdio>
#include <stdexcept>

namespace calbench::calibration {

namespace {

// The shortest round trip is not needed here, only an exact one: %.17g reads back as the same double.
std::string exact(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

}  // namespace

std::vector<DesignRun> design_runs(const Design& design, int replicates, std::uint64_t seed) {
  if (replicates < 1) throw std::invalid_argument("a study needs at least one replicate");
  std::vector<Eigen::Index> order(static_cast<std::size_t>(design.runs()));
  for (Eigen::Index i = 0; i < design.runs(); ++i) order[static_cast<std::size_t>(i)] = i;
  std::sort(order.begin(), order.end(), [&](Eigen::Index a, Eigen::Index b) {
    return design.run_order[static_cast<std::size_t>(a)] < design.run_order[static_cast<std::size_t>(b)];
  });
  const Eigen::MatrixXd actual = design.actual();
  std::vector<DesignRun> runs;
  for (int r = 1; r <= replicates; ++r)
    for (Eigen::Index i : order) {
      DesignRun run;
      run.point = design.std_order[static_cast<std::size_t>(i)];
      run.run_order = static_cast<int>(runs.size()) + 1;
      run.point_type = design.point_types[static_cast<std::size_t>(i)];
      run.replicate = r;
      for (Eigen::Index f = 0; f < design.coded.cols(); ++f) {
        run.coded.push_back(design.coded(i, f));
        run.actual.push_back(actual(i, f));
      }
      run.seed = seed + runs.size();
      runs.push_back(std::move(run));
    }
  return runs;
}

DataTable runs_table(const std::vector<std::string>& factor_names, const std::string& response,
                     const std::vector<std::vector<double>>& coded, const std::vector<double>& responses,
                     const std::string& source) {
  if (coded.size() != responses.size())
    throw std::invalid_argument(source + ": " + std::to_string(coded.size()) + " settings for " +
                                std::to_string(responses.size()) + " responses");
  if (coded.empty()) throw std::invalid_argument(source + ": no run to fit");
  std::string csv;
  for (const auto& name : factor_names) csv += name + ",";
  csv += response + "\n";
  for (std::size_t r = 0; r < coded.size(); ++r) {
    if (coded[r].size() != factor_names.size())
      throw std::invalid_argument(source + ": a run with " + std::to_string(coded[r].size()) + " settings for " +
                                  std::to_string(factor_names.size()) + " factors");
    for (double x : coded[r]) csv += exact(x) + ",";
    csv += exact(responses[r]) + "\n";
  }
  return DataTable::parse(csv, source);
}

StudyRuns run_study(const Design& design, Evaluator& evaluator, const StudyRunOptions& options) {
  if (evaluator.parameters().size() != design.factors.size())
    throw std::invalid_argument("a design of " + std::to_string(design.factors.size()) + " factors for an evaluator of " +
                                std::to_string(evaluator.parameters().size()) + " parameters");
  StudyRuns out;
  out.runs = design_runs(design, options.replicates, options.seed);
  std::vector<Point> points;
  for (const auto& run : out.runs) points.push_back(Point{run.actual, run.seed, {}});
  out.evaluations = evaluate_all(evaluator, points, options.jobs);
  std::vector<std::vector<double>> coded;
  std::vector<double> y;
  for (std::size_t i = 0; i < out.runs.size(); ++i)
    if (const auto v = out.evaluations[i].mean(options.quantity)) {
      out.done.push_back(i);
      coded.push_back(out.runs[i].coded);
      y.push_back(*v);
    }
  std::vector<std::string> names;
  for (const auto& f : design.factors) names.push_back(f.name);
  if (coded.empty()) throw std::invalid_argument("no run of the study is done");
  out.table = runs_table(names, options.response.empty() ? options.quantity : options.response, coded, y,
                         "study (" + std::to_string(coded.size()) + " done runs)");
  return out;
}

StudyAnalysis analyze_study(const DataTable& table, const StudyModel& m) {
  StudyAnalysis out;
  AnalysisOptions o;
  o.response = m.response;
  for (const auto& f : m.factors) o.factor_columns.push_back(f.name);
  o.order = m.order;
  o.reduce = m.reduce;
  o.alpha_out = m.alpha_out;
  o.coded_input = true;  // the runs hold the design's exact coded values: nothing to snap
  o.ranges = m.factors;
  out.analysis = analyze(table, o);
  if (!m.target) return out;

  const auto& an = out.analysis;
  ResponseGoal g;
  g.name = an.response;
  g.goal = Goal::target;
  g.target = *m.target;
  g.lower = std::min(an.y.minCoeff(), *m.target);
  g.upper = std::max(an.y.maxCoeff(), *m.target);
  if (!(g.lower < g.upper)) throw std::invalid_argument(m.source + ": the response is constant");
  auto& p = out.problem;
  p.factors = an.factors;
  p.set_factorial_box();
  if (!m.bounds.empty()) {
    if (m.bounds.size() != m.factors.size())
      throw std::invalid_argument(m.source + ": " + std::to_string(m.bounds.size()) + " bounds for " +
                                  std::to_string(m.factors.size()) + " factors");
    std::vector<Factor> bounds;
    for (std::size_t i = 0; i < m.factors.size(); ++i)
      bounds.push_back({m.factors[i].name, m.bounds[i].first, m.bounds[i].second});
    p.set_actual_bounds(bounds);
  }
  p.responses = {coded_response(an.coded_model)};
  p.goals = {g};
  OptimizerOptions oo;
  oo.starts = m.optimizer_starts;
  oo.seed = m.optimizer_seed;
  out.optimum = optimize_desirability(p, oo);
  out.optimized = true;
  return out;
}

}  // namespace calbench::calibration
