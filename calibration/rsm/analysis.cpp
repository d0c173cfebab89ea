#include "calibration/rsm/analysis.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "calibration/rsm/actual_units.hpp"

namespace calbench::calibration {

namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

bool is_meta_column(const std::string& name) {
  const std::string n = lower(name);
  return n == "run" || n == "std_order" || n == "run_order" || n == "point_type" || n == "block";
}

std::string join(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

std::vector<std::string> default_factor_columns(const DataTable& table, const std::string& response,
                                                const std::vector<Factor>& file_factors) {
  std::vector<std::string> out;
  if (!file_factors.empty()) {
    for (const auto& f : file_factors) out.push_back(f.name);
    return out;
  }
  for (const auto& c : table.columns())
    if (c != response && !is_meta_column(c) && c.rfind(response + "_", 0) != 0) out.push_back(c);
  return out;
}

struct Fit {
  std::vector<Term> terms;
  std::vector<std::string> names;
  Eigen::MatrixXd x;
  LeastSquaresFit ls;
  std::vector<CoefficientRow> coefficients;
};

Fit fit_terms(const std::vector<Term>& terms, const std::vector<std::string>& factor_names,
              const Eigen::MatrixXd& coded, const Eigen::VectorXd& y, const std::string& source) {
  Fit f;
  f.terms = terms;
  for (const auto& t : terms) f.names.push_back(term_name(t, factor_names));
  f.x = model_matrix(terms, coded);
  try {
    f.ls = least_squares(f.x, y, f.names);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(source + ": " + e.what());
  }
  f.coefficients = coefficient_table(f.ls, f.x, f.names);
  return f;
}

// The term to drop next: the largest p above alpha_out among the terms that may leave (not the
// intercept; with hierarchy, not a term contained in another remaining term). -1 if none.
int next_to_eliminate(const Fit& f, double alpha_out, bool hierarchical) {
  int worst = -1;
  double worst_p = alpha_out;
  for (std::size_t j = 0; j < f.terms.size(); ++j) {
    if (f.terms[j].is_intercept()) continue;
    if (hierarchical) {
      bool parent = false;
      for (std::size_t other = 0; other < f.terms.size(); ++other)
        if (other != j && f.terms[other].contains(f.terms[j])) parent = true;
      if (parent) continue;
    }
    const double p = f.coefficients[j].p;
    if (std::isnan(p)) continue;
    if (p > worst_p) {
      worst_p = p;
      worst = static_cast<int>(j);
    }
  }
  return worst;
}

double round_to(double v, int decimals) { return std::round(v * std::pow(10.0, decimals)); }

}  // namespace

FileCoding coding_from_comments(const DataTable& table) {
  FileCoding coding;
  std::vector<Factor>& out = coding.factors;
  std::string first_keyword;
  for (std::size_t i = 0; i < table.comments().size(); ++i) {
    std::istringstream in(table.comments()[i]);
    std::string keyword;
    in >> keyword;
    if (keyword != "factor" && keyword != "coding") continue;
    const std::string where = table.source() + ":" + std::to_string(table.comment_lines()[i]);
    if (first_keyword.empty()) first_keyword = keyword;
    if (keyword != first_keyword)
      throw std::invalid_argument(where + ": '# " + keyword + "' after '# " + first_keyword +
                                  "' lines; a file's columns are either actual ('# factor') or coded ('# coding')");
    coding.columns_coded = keyword == "coding";
    const std::string expected = "expected '# " + keyword + " NAME low=L high=H'";
    Factor f;
    if (!(in >> f.name) || f.name.find('=') != std::string::npos)
      throw std::invalid_argument(where + ": factor line without a name; " + expected);
    bool have_low = false, have_high = false;
    std::string item;
    while (in >> item) {
      const auto eq = item.find('=');
      if (eq == std::string::npos) continue;  // other words are free text
      const std::string key = item.substr(0, eq), value = item.substr(eq + 1);
      if (key != "low" && key != "high") continue;  // further keys (unit=, ...) are for people
      double v = 0;
      if (!parse_number(value, v))
        throw std::invalid_argument(where + ": factor " + f.name + ": " + key + "='" + value + "' is not a number; " +
                                    expected);
      (key == "low" ? f.low : f.high) = v;
      (key == "low" ? have_low : have_high) = true;
    }
    if (!have_low || !have_high)
      throw std::invalid_argument(where + ": factor " + f.name + ": missing " + (have_low ? "high" : "low") + "=; " +
                                  expected);
    if (!(f.high > f.low))
      throw std::invalid_argument(where + ": factor " + f.name + ": high (" + std::to_string(f.high) +
                                  ") must be greater than low (" + std::to_string(f.low) + ")");
    for (const auto& g : out)
      if (g.name == f.name) throw std::invalid_argument(where + ": factor " + f.name + " is declared twice");
    out.push_back(f);
  }
  return coding;
}

Analysis analyze(const DataTable& table, const AnalysisOptions& options) {
  const std::string& source = table.source();
  if (options.response.empty()) throw std::invalid_argument(source + ": no response column given");
  if (!(options.alpha_out > 0 && options.alpha_out < 1))
    throw std::invalid_argument("alpha_out = " + std::to_string(options.alpha_out) + ": expected 0 < alpha_out < 1");
  if (options.snap_alpha && !(*options.snap_alpha > 0))
    throw std::invalid_argument("snap alpha = " + std::to_string(*options.snap_alpha) + ": expected a positive number");

  Analysis a;
  a.response = options.response;
  a.y = table.numeric_column(options.response);

  const FileCoding declared = coding_from_comments(table);
  if (!options.ranges.empty() && !declared.factors.empty() && declared.columns_coded != options.coded_input)
    throw std::invalid_argument(source + ": the ranges are for " + (options.coded_input ? "coded" : "actual") +
                                " columns, but the file's '# " + (declared.columns_coded ? "coding" : "factor") +
                                "' lines say its columns are " + (declared.columns_coded ? "coded" : "in actual units"));
  const FileCoding file_coding = options.ranges.empty() ? declared : FileCoding{};
  const std::vector<Factor>& file_factors = file_coding.factors;
  const std::vector<std::string> columns = options.factor_columns.empty()
                                               ? default_factor_columns(table, options.response, file_factors)
                                               : options.factor_columns;
  if (columns.empty()) throw std::invalid_argument(source + ": no factor columns (besides the response)");
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (columns[i] == options.response)
      throw std::invalid_argument(source + ": column '" + columns[i] + "' is the response; it cannot also be a factor");
    for (std::size_t j = 0; j < i; ++j)
      if (columns[j] == columns[i]) throw std::invalid_argument("factor column '" + columns[i] + "' is given twice");
    table.column_index(columns[i]);  // names the file and the columns that exist
  }

  // Rule 2 of the header: where the coding comes from.
  const std::vector<Factor>& given = options.ranges.empty() ? file_factors : options.ranges;
  const std::string given_what = !options.ranges.empty() ? "the ranges"
                                 : file_coding.columns_coded ? "the file's '# coding' lines"
                                                             : "the file's '# factor' lines";
  if (!given.empty()) {
    for (const auto& f : given)
      if (std::find(columns.begin(), columns.end(), f.name) == columns.end())
        throw std::invalid_argument(source + ": " + given_what + " name factor '" + f.name +
                                    "', which is not a factor column (factor columns: " + join(columns) + ")");
    for (const auto& c : columns) {
      const auto it = std::find_if(given.begin(), given.end(), [&](const Factor& f) { return f.name == c; });
      if (it == given.end())
        throw std::invalid_argument(source + ": factor column '" + c + "' has no range in " + given_what +
                                    "; expected NAME=LOW:HIGH for every factor");
      a.factors.push_back(*it);
    }
    a.input_was_coded = options.ranges.empty() ? file_coding.columns_coded : options.coded_input;
  } else {
    if (!options.coded_input)
      throw std::invalid_argument(source + ": the factor columns are said to be in actual units but no ranges were "
                                  "given (and the file has no '# factor' lines); give the ranges to code them");
    for (const auto& c : columns) a.factors.push_back(Factor{c, -1.0, 1.0});
    a.input_was_coded = true;
  }

  const auto n = static_cast<Eigen::Index>(table.rows());
  const auto k = static_cast<Eigen::Index>(columns.size());
  a.coded_settings.resize(n, k);
  for (Eigen::Index j = 0; j < k; ++j) {
    const Eigen::VectorXd v = table.numeric_column(columns[static_cast<std::size_t>(j)]);
    const Factor& f = a.factors[static_cast<std::size_t>(j)];
    for (Eigen::Index i = 0; i < n; ++i) {
      double x = a.input_was_coded ? v(i) : f.to_coded(v(i));
      if (options.snap_alpha && round_to(std::abs(x), 2) == round_to(*options.snap_alpha, 2) &&
          std::abs(x) != *options.snap_alpha) {
        x = std::copysign(*options.snap_alpha, x);
        ++a.snapped_values;
      }
      a.coded_settings(i, j) = x;
    }
  }
  if ((a.y.array() == a.y(0)).all())
    throw std::invalid_argument(source + ": response column '" + options.response + "' is constant (" +
                                std::to_string(a.y(0)) + "); there is nothing to model");

  std::vector<std::string> factor_names;
  for (const auto& f : a.factors) factor_names.push_back(f.name);
  std::vector<Term> terms = options.terms.empty() ? standard_terms(static_cast<int>(k), options.order)
                                                  : parse_terms(options.terms, factor_names);

  Fit fit = fit_terms(terms, factor_names, a.coded_settings, a.y, source);
  if (fit.ls.residual_df() <= 0)
    throw std::invalid_argument(source + ": too few runs for the model: " + std::to_string(n) + " runs for " +
                                std::to_string(terms.size()) + " terms leave no residual degrees of freedom " +
                                "(need more runs than terms)");
  if (options.reduce) {
    for (int drop = next_to_eliminate(fit, options.alpha_out, options.hierarchical); drop >= 0;
         drop = next_to_eliminate(fit, options.alpha_out, options.hierarchical)) {
      a.eliminated.push_back(fit.names[static_cast<std::size_t>(drop)]);
      terms.erase(terms.begin() + drop);
      fit = fit_terms(terms, factor_names, a.coded_settings, a.y, source);
    }
  }

  a.coded_model = PolynomialModel{factor_names, fit.terms, fit.ls.coefficients};
  a.actual_model = to_actual_units(a.coded_model, a.factors);
  a.coefficients = fit.coefficients;
  a.anova = anova_table(fit.ls, a.y, fit.names, true, a.coded_settings);
  a.diagnostics = residual_diagnostics(fit.ls, a.y);
  a.diagnostics.rows.clear();
  for (std::size_t r = 0; r < table.rows(); ++r) a.diagnostics.rows.push_back(table.line(r));
  a.canonical = canonical_analysis(a.coded_model, a.factors);

  FitStatistics& s = a.fit;
  const double ss_total = (a.y.array() - a.y.mean()).square().sum();
  const double sigma2 = fit.ls.residual_variance();
  s.runs = static_cast<int>(n);
  s.parameters = fit.ls.parameters;
  s.std_dev = std::sqrt(sigma2);
  s.mean = a.y.mean();
  s.cv_percent = 100 * s.std_dev / s.mean;
  s.r2 = 1 - fit.ls.sse / ss_total;
  s.r2_adj = 1 - sigma2 / (ss_total / static_cast<double>(n - 1));
  s.press = (fit.ls.residuals.array() / (1 - fit.ls.leverage.array())).square().sum();
  s.r2_pred = 1 - s.press / ss_total;
  s.adeq_precision = (fit.ls.fitted.maxCoeff() - fit.ls.fitted.minCoeff()) /
                     std::sqrt(static_cast<double>(s.parameters) * sigma2 / static_cast<double>(n));
  return a;
}

}  // namespace calbench::calibration
