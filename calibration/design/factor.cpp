#include "calibration/design/factor.hpp"

#include "calibration/table/data_table.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace calbench::calibration {

namespace {
double parse_number(const std::string& text, const std::string& item) {
  double v = 0;
  if (!calbench::calibration::parse_number(text, v))
    throw std::invalid_argument("factor '" + item + "': '" + text + "' is not a number");
  return v;
}
}  // namespace

std::vector<Factor> parse_factors(const std::string& spec) {
  std::vector<Factor> out;
  std::stringstream ss(spec);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.empty()) continue;
    const auto eq = item.find('=');
    const auto colon = item.find(':', eq == std::string::npos ? 0 : eq);
    if (eq == std::string::npos || eq == 0 || colon == std::string::npos)
      throw std::invalid_argument("factor '" + item + "': expected NAME=LOW:HIGH, e.g. X1=0.16:0.48");
    Factor f;
    f.name = item.substr(0, eq);
    f.low = parse_number(item.substr(eq + 1, colon - eq - 1), item);
    f.high = parse_number(item.substr(colon + 1), item);
    if (!(f.high > f.low))
      throw std::invalid_argument("factor '" + item + "': HIGH must be greater than LOW");
    for (const auto& g : out)
      if (g.name == f.name) throw std::invalid_argument("factor '" + f.name + "' is given twice");
    out.push_back(f);
  }
  if (out.empty()) throw std::invalid_argument("no factors given; expected NAME=LOW:HIGH,...");
  return out;
}

Eigen::MatrixXd to_coded(const std::vector<Factor>& factors, const Eigen::MatrixXd& actual) {
  Eigen::MatrixXd out(actual.rows(), actual.cols());
  for (Eigen::Index j = 0; j < actual.cols(); ++j)
    for (Eigen::Index i = 0; i < actual.rows(); ++i) out(i, j) = factors[j].to_coded(actual(i, j));
  return out;
}

Eigen::MatrixXd to_actual(const std::vector<Factor>& factors, const Eigen::MatrixXd& coded) {
  Eigen::MatrixXd out(coded.rows(), coded.cols());
  for (Eigen::Index j = 0; j < coded.cols(); ++j)
    for (Eigen::Index i = 0; i < coded.rows(); ++i) out(i, j) = factors[j].to_actual(coded(i, j));
  return out;
}

}  // namespace calbench::calibration
