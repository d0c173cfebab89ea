#include "calibration/rsm/polynomial.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <iomanip>
#include <numeric>
#include <sstream>
#include <stdexcept>

namespace calbench::calibration {

int Term::order() const { return std::accumulate(powers.begin(), powers.end(), 0); }

bool Term::contains(const Term& other) const {
  if (other.powers.size() != powers.size()) return false;
  for (std::size_t i = 0; i < powers.size(); ++i)
    if (other.powers[i] > powers[i]) return false;
  return true;
}

std::string term_name(const Term& term, const std::vector<std::string>& factor_names) {
  if (term.is_intercept()) return "Intercept";
  std::string name;
  for (std::size_t i = 0; i < term.powers.size(); ++i) {
    if (term.powers[i] == 0) continue;
    name += factor_names.at(i);
    if (term.powers[i] > 1) name += "^" + std::to_string(term.powers[i]);
  }
  return name;
}

std::vector<Term> standard_terms(int k, ModelOrder order) {
  if (k < 1) throw std::invalid_argument("a model needs at least one factor");
  std::vector<Term> terms;
  auto unit = [k](std::initializer_list<int> idx) {
    Term t{std::vector<int>(k, 0)};
    for (int i : idx) t.powers[i] += 1;
    return t;
  };
  terms.push_back(Term{std::vector<int>(k, 0)});
  for (int i = 0; i < k; ++i) terms.push_back(unit({i}));
  if (order == ModelOrder::linear) return terms;
  for (int i = 0; i < k; ++i)
    for (int j = i + 1; j < k; ++j) terms.push_back(unit({i, j}));
  if (order == ModelOrder::two_factor_interaction) return terms;
  for (int i = 0; i < k; ++i) terms.push_back(unit({i, i}));
  if (order == ModelOrder::quadratic) return terms;
  for (int i = 0; i < k; ++i)
    for (int j = i + 1; j < k; ++j)
      for (int l = j + 1; l < k; ++l) terms.push_back(unit({i, j, l}));
  for (int i = 0; i < k; ++i)
    for (int j = 0; j < k; ++j)
      if (i != j) terms.push_back(unit({i, i, j}));
  for (int i = 0; i < k; ++i) terms.push_back(unit({i, i, i}));
  return terms;
}

ModelOrder parse_model_order(const std::string& name) {
  if (name == "linear") return ModelOrder::linear;
  if (name == "2fi") return ModelOrder::two_factor_interaction;
  if (name == "quadratic") return ModelOrder::quadratic;
  if (name == "cubic") return ModelOrder::cubic;
  throw std::invalid_argument("model '" + name + "': expected linear, 2fi, quadratic or cubic");
}

namespace {
std::string trim(std::string s) {
  auto not_space = [](unsigned char c) { return !std::isspace(c); };
  s.erase(s.begin(), std::find_if(s.begin(), s.end(), not_space));
  s.erase(std::find_if(s.rbegin(), s.rend(), not_space).base(), s.end());
  return s;
}

// Reads one term such as "X1*X2", "X1X2", "X1^2", "A^2*B". Factor names are matched longest
// first so "X10" is not read as "X1" followed by "0".
Term parse_one_term(const std::string& text, const std::vector<std::string>& names) {
  Term t{std::vector<int>(names.size(), 0)};
  if (text == "1" || text == "Intercept" || text == "intercept") return t;
  std::vector<std::size_t> by_length(names.size());
  std::iota(by_length.begin(), by_length.end(), 0);
  std::sort(by_length.begin(), by_length.end(),
            [&](auto a, auto b) { return names[a].size() > names[b].size(); });
  std::size_t pos = 0;
  while (pos < text.size()) {
    if (text[pos] == '*' || std::isspace(static_cast<unsigned char>(text[pos]))) {
      ++pos;
      continue;
    }
    bool matched = false;
    for (auto f : by_length) {
      if (text.compare(pos, names[f].size(), names[f]) != 0) continue;
      pos += names[f].size();
      int power = 1;
      if (pos < text.size() && text[pos] == '^') {
        std::size_t end = pos + 1;
        while (end < text.size() && std::isdigit(static_cast<unsigned char>(text[end]))) ++end;
        if (end == pos + 1) throw std::invalid_argument("term '" + text + "': '^' must be followed by a whole number");
        power = std::stoi(text.substr(pos + 1, end - pos - 1));
        pos = end;
      }
      t.powers[f] += power;
      matched = true;
      break;
    }
    if (!matched) {
      std::string known;
      for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
      throw std::invalid_argument("term '" + text + "': cannot read '" + text.substr(pos) +
                                  "'; factors are " + known);
    }
  }
  return t;
}
}  // namespace

std::vector<Term> parse_terms(const std::string& spec, const std::vector<std::string>& names) {
  std::vector<Term> terms{Term{std::vector<int>(names.size(), 0)}};
  std::stringstream ss(spec);
  std::string item;
  while (std::getline(ss, item, ',')) {
    item = trim(item);
    if (item.empty()) continue;
    Term t = parse_one_term(item, names);
    if (std::find(terms.begin(), terms.end(), t) != terms.end()) {
      if (t.is_intercept()) continue;
      throw std::invalid_argument("term '" + item + "' is listed twice");
    }
    terms.push_back(t);
  }
  return terms;
}

Eigen::MatrixXd model_matrix(const std::vector<Term>& terms, const Eigen::MatrixXd& x) {
  Eigen::MatrixXd m(x.rows(), static_cast<Eigen::Index>(terms.size()));
  for (Eigen::Index i = 0; i < x.rows(); ++i)
    for (std::size_t t = 0; t < terms.size(); ++t) {
      double v = 1.0;
      for (std::size_t f = 0; f < terms[t].powers.size(); ++f)
        for (int p = 0; p < terms[t].powers[f]; ++p) v *= x(i, static_cast<Eigen::Index>(f));
      m(i, static_cast<Eigen::Index>(t)) = v;
    }
  return m;
}

double PolynomialModel::predict(const Eigen::VectorXd& x) const {
  return (model_matrix(terms, x.transpose()) * coefficients)(0);
}

Eigen::VectorXd PolynomialModel::predict_rows(const Eigen::MatrixXd& x) const {
  return model_matrix(terms, x) * coefficients;
}

Eigen::VectorXd PolynomialModel::gradient(const Eigen::VectorXd& x) const {
  Eigen::VectorXd g = Eigen::VectorXd::Zero(x.size());
  for (std::size_t t = 0; t < terms.size(); ++t)
    for (Eigen::Index d = 0; d < x.size(); ++d) {
      const int pd = terms[t].powers[d];
      if (pd == 0) continue;
      double v = coefficients(static_cast<Eigen::Index>(t)) * pd * std::pow(x(d), pd - 1);
      for (Eigen::Index f = 0; f < x.size(); ++f)
        if (f != d) v *= std::pow(x(f), terms[t].powers[f]);
      g(d) += v;
    }
  return g;
}

Eigen::MatrixXd PolynomialModel::hessian(const Eigen::VectorXd& x) const {
  const Eigen::Index n = x.size();
  Eigen::MatrixXd h = Eigen::MatrixXd::Zero(n, n);
  for (std::size_t t = 0; t < terms.size(); ++t)
    for (Eigen::Index a = 0; a < n; ++a)
      for (Eigen::Index b = 0; b < n; ++b) {
        std::vector<int> p = terms[t].powers;
        double v = coefficients(static_cast<Eigen::Index>(t));
        v *= p[a];
        if (p[a] == 0) continue;
        p[a] -= 1;
        v *= p[b];
        if (p[b] == 0) continue;
        p[b] -= 1;
        for (Eigen::Index f = 0; f < n; ++f) v *= std::pow(x(f), p[f]);
        h(a, b) += v;
      }
  return h;
}

std::string PolynomialModel::equation(const std::string& response, int digits) const {
  std::ostringstream os;
  os << response << " =";
  for (std::size_t t = 0; t < terms.size(); ++t) {
    const double c = coefficients(static_cast<Eigen::Index>(t));
    std::ostringstream num;
    num << std::setprecision(digits) << std::abs(c);
    if (t == 0)
      os << ' ' << (c < 0 ? "-" : "") << num.str();
    else
      os << (c < 0 ? " - " : " + ") << num.str();
    if (!terms[t].is_intercept()) os << ' ' << term_name(terms[t], factor_names);
  }
  return os.str();
}

}  // namespace calbench::calibration
