#include "bench/io/rsm_json.hpp"

#include <algorithm>
#include <cmath>

namespace calbench::io {

namespace cal = calbench::calibration;
using json = nlohmann::ordered_json;

namespace {

json number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }
json number(const std::optional<double>& v) { return v ? number(*v) : json(nullptr); }

json vector(const Eigen::VectorXd& v) {
  json out = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) out.push_back(number(v(i)));
  return out;
}

json by_factor(const std::vector<cal::Factor>& factors, const Eigen::VectorXd& v) {
  json out = json::object();
  for (std::size_t f = 0; f < factors.size() && static_cast<Eigen::Index>(f) < v.size(); ++f)
    out[factors[f].name] = number(v(static_cast<Eigen::Index>(f)));
  return out;
}

json by_term(const cal::PolynomialModel& model) {
  json out = json::object();
  for (std::size_t t = 0; t < model.terms.size(); ++t)
    out[cal::term_name(model.terms[t], model.factor_names)] = number(model.coefficients(static_cast<Eigen::Index>(t)));
  return out;
}

}  // namespace

json analysis_to_json(const cal::Analysis& a, const std::string& file) {
  json j;
  j["file"] = file;
  j["response"] = a.response;
  j["factors"] = json::array();
  for (const auto& f : a.factors) j["factors"].push_back({{"name", f.name}, {"low", f.low}, {"high", f.high}});
  j["input"] = a.input_was_coded ? "coded" : "actual";
  j["snapped_values"] = a.snapped_values;
  j["terms"] = json::array();
  for (const auto& t : a.coded_model.terms) j["terms"].push_back(cal::term_name(t, a.coded_model.factor_names));
  j["eliminated"] = a.eliminated;

  j["anova"] = json::array();
  for (const auto& r : a.anova)
    j["anova"].push_back({{"source", r.source},
                          {"ss", number(r.ss)},
                          {"df", r.df},
                          {"ms", number(r.ms)},
                          {"f", number(r.f)},
                          {"p", number(r.p)}});

  const auto& s = a.fit;
  j["fit"] = {{"std_dev", number(s.std_dev)}, {"mean", number(s.mean)},       {"cv_percent", number(s.cv_percent)},
              {"r2", number(s.r2)},           {"r2_adj", number(s.r2_adj)},   {"r2_pred", number(s.r2_pred)},
              {"press", number(s.press)},     {"adeq_precision", number(s.adeq_precision)},
              {"runs", s.runs},               {"parameters", s.parameters}};

  json detail = json::array();
  for (const auto& c : a.coefficients)
    detail.push_back({{"term", c.term},
                      {"estimate", number(c.estimate)},
                      {"std_error", number(c.std_error)},
                      {"t", number(c.t)},
                      {"p", number(c.p)},
                      {"ci_low", number(c.ci_low)},
                      {"ci_high", number(c.ci_high)},
                      {"vif", number(c.vif)},
                      {"df", c.df}});
  j["coefficients"] = {{"coded", by_term(a.coded_model)}, {"actual", by_term(a.actual_model)}, {"detail", detail}};
  j["equations"] = {{"coded", a.coded_model.equation(a.response, 6)},
                    {"actual", a.actual_model.equation(a.response, 6)}};

  const auto& d = a.diagnostics;
  json runs = json::array();
  for (Eigen::Index i = 0; i < d.actual.size(); ++i)
    runs.push_back({{"line", d.rows.at(static_cast<std::size_t>(i))},
                    {"actual", number(d.actual(i))},
                    {"predicted", number(d.predicted(i))},
                    {"residual", number(d.residual(i))},
                    {"leverage", number(d.leverage(i))},
                    {"studentized_internal", number(d.studentized_internal(i))},
                    {"studentized_external", number(d.studentized_external(i))},
                    {"cooks_distance", number(d.cooks_distance(i))}});
  json normal = json::array();
  for (Eigen::Index k = 0; k < d.normal_plot_residual.size(); ++k) {
    const int run = d.normal_plot_run.at(static_cast<std::size_t>(k));
    normal.push_back({{"run", run},
                      {"line", d.rows.at(static_cast<std::size_t>(run))},
                      {"residual", number(d.normal_plot_residual(k))},
                      {"probability_percent", number(d.normal_plot_probability_percent(k))},
                      {"z", number(d.normal_plot_z(k))}});
  }
  j["diagnostics"] = {{"runs", runs}, {"normal_plot", normal}};

  const auto& c = a.canonical;
  json canonical = {{"available", c.available}, {"reason", c.reason}};
  if (c.available) {
    canonical["nature"] = c.nature;
    canonical["stationary_coded"] = by_factor(a.factors, c.stationary_coded);
    canonical["stationary_actual"] = by_factor(a.factors, c.stationary_actual);
    canonical["stationary_response"] = number(c.stationary_response);
    canonical["eigenvalues"] = vector(c.eigenvalues);
    json vectors = json::array();
    for (Eigen::Index k = 0; k < c.eigenvectors.cols(); ++k) vectors.push_back(vector(c.eigenvectors.col(k)));
    canonical["eigenvectors"] = vectors;
  }
  j["canonical"] = canonical;
  return j;
}

json curve_to_json(const cal::ResponseCurve& curve) {
  return {{"factor", curve.factor}, {"coded", vector(curve.coded)}, {"actual", vector(curve.actual)},
          {"response", vector(curve.response)}};
}

json grid_to_json(const cal::ResponseGrid& grid) {
  json rows = json::array();
  for (Eigen::Index i = 0; i < grid.response.rows(); ++i) rows.push_back(vector(grid.response.row(i).transpose()));
  return {{"factor_x", grid.factor_x}, {"factor_y", grid.factor_y}, {"x_coded", vector(grid.x_coded)},
          {"y_coded", vector(grid.y_coded)}, {"x_actual", vector(grid.x_actual)}, {"y_actual", vector(grid.y_actual)},
          {"response", rows}};
}

json named_values(const std::vector<cal::Factor>& factors, const Eigen::VectorXd& v) {
  json j = json::object();
  for (std::size_t i = 0; i < factors.size(); ++i) j[factors[i].name] = v(static_cast<Eigen::Index>(i));
  return j;
}

json solutions_to_json(const std::vector<cal::Factor>& factors, const std::vector<cal::Solution>& solutions,
                       std::size_t shown) {
  json sols = json::array();
  for (std::size_t s = 0; s < std::min(shown, solutions.size()); ++s) {
    const auto& sol = solutions[s];
    sols.push_back({{"rank", s + 1},
                    {"factors", named_values(factors, sol.actual)},
                    {"coded", named_values(factors, sol.coded)},
                    {"predicted", sol.predicted(0)},
                    {"desirability", sol.desirability},
                    {"starts", sol.starts}});
  }
  return sols;
}

}  // namespace calbench::io
