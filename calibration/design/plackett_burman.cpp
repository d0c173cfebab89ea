#include "calibration/design/plackett_burman.hpp"

#include <map>
#include <sstream>
#include <stdexcept>

namespace calbench::calibration {

namespace {
const std::map<int, std::string>& generating_rows() {
  static const std::map<int, std::string> rows{
      {8, "+++-+--"},
      {12, "++-+++---+-"},
      {16, "++++-+-++--+---"},
      {20, "++--++++-+-+----++-"},
      {24, "+++++-+-++--++--+-+----"},
  };
  return rows;
}
}  // namespace

std::vector<int> plackett_burman_sizes() {
  std::vector<int> sizes;
  for (const auto& [n, row] : generating_rows()) sizes.push_back(n);
  return sizes;
}

Design plackett_burman(const std::vector<Factor>& factors, int runs, bool foldover, int center_points) {
  const int k = static_cast<int>(factors.size());
  const auto& rows = generating_rows();
  if (runs == 0) {
    for (const auto& [n, row] : rows)
      if (n - 1 >= k) {
        runs = n;
        break;
      }
    if (runs == 0)
      throw std::invalid_argument("Plackett-Burman: " + std::to_string(k) + " factors; at most 23 are supported");
  }
  const auto found = rows.find(runs);
  if (found == rows.end())
    throw std::invalid_argument("Plackett-Burman: runs " + std::to_string(runs) + "; expected 8, 12, 16, 20 or 24");
  if (k > runs - 1)
    throw std::invalid_argument("Plackett-Burman: " + std::to_string(k) + " factors do not fit in " +
                                std::to_string(runs) + " runs (at most " + std::to_string(runs - 1) + ")");
  const std::string& g = found->second;
  const int m = runs - 1;
  Eigen::MatrixXd x(runs, k);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < k; ++j) x(i, j) = g[static_cast<std::size_t>(((j - i) % m + m) % m)] == '+' ? 1.0 : -1.0;
  x.row(m).setConstant(-1.0);
  Design d;
  d.kind = "pb";
  d.factors = factors;
  if (foldover) {
    d.coded.resize(2 * runs, k);
    d.coded.topRows(runs) = x;
    d.coded.bottomRows(runs) = -x;
  } else {
    d.coded = x;
  }
  d.point_types.assign(static_cast<std::size_t>(d.coded.rows()), PointType::screening);
  reset_order(d);
  add_center_points(d, center_points);
  std::ostringstream s;
  s << "pb k=" << k << " N=" << runs << (foldover ? " foldover" : "") << " center=" << center_points
    << " runs=" << d.runs();
  d.summary = s.str();
  return d;
}

}  // namespace calbench::calibration
