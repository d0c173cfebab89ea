#include "bench/paper/paper_data.hpp"

#include <fstream>
#include <sstream>
#include <stdexcept>

#include "bench/config/strict_toml.hpp"
#include "data/embedded.hpp"

namespace calbench::paper {

SourceText paper_file(const std::string& file, const std::string& folder) {
  if (folder.empty()) {
    const std::string path = "cotton_stalk/" + file;
    return {"embedded:" + path, std::string(data::require_embedded_file(path))};
  }
  const std::string path = folder + "/" + file;
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument("cannot read '" + path + "': no such file or not readable");
  std::ostringstream ss;
  ss << in.rdbuf();
  return {path, ss.str()};
}

namespace {
calibration::Factor range_factor(const config::Table& t, const std::string& key, const std::string& name) {
  const auto r = t.numbers(key);
  if (r.size() != 2 || !(r[1] > r[0]))
    throw std::invalid_argument(t.where(key) + ": key '" + key + "': expected [low, high] with low < high");
  return {name, r[0], r[1]};
}

// eq. (10) as a PolynomialModel in actual units, terms in Design-Expert order.
calibration::PolynomialModel eq10_model(const config::Table& t) {
  calibration::PolynomialModel m;
  m.factor_names = {"X1", "X2", "X3"};
  m.terms = calibration::standard_terms(3, calibration::ModelOrder::quadratic);
  const char* keys[] = {"intercept", "X1", "X2", "X3", "X1X2", "X1X3", "X2X3", "X1sq", "X2sq", "X3sq"};
  m.coefficients.resize(10);
  for (int i = 0; i < 10; ++i) m.coefficients(i) = t.number(keys[i]);
  return m;
}
}  // namespace

PaperData load_paper_data(const std::string& folder) {
  PaperData p;
  const auto src = paper_file("paper.toml", folder);
  const auto doc = config::Document::parse(src.text, src.name);
  const auto root = doc.root();

  const auto t1 = root.table("table1");
  p.table1 = {t1.number("stalk_density"), t1.number("stalk_youngs_modulus"), t1.number("stalk_poisson_ratio"),
              t1.number("steel_density"), t1.number("steel_youngs_modulus"), t1.number("steel_poisson_ratio"),
              t1.number("stalk_steel_restitution"), t1.number("stalk_steel_static_friction"),
              t1.number("stalk_steel_rolling_friction")};
  for (const char* k : {"stalk_stalk_restitution_range", "stalk_stalk_static_friction_range",
                        "stalk_stalk_rolling_friction_range"})
    t1.ignore(k);  // the same ranges come, coded, from Table 2

  const auto t2 = root.table("table2");
  t2.ignore("coded_levels");
  p.alpha_exact = t2.number("alpha_exact");
  p.center_points = static_cast<int>(t2.integer("center_points"));
  for (const auto& f : t2.tables("factor")) {
    const auto levels = f.numbers("levels");
    if (levels.size() != 5)
      throw std::invalid_argument(f.where("levels") + ": key 'levels': expected the five levels of Table 2");
    p.factors.push_back({f.string("symbol"), levels[1], levels[3]});
    p.factor_parameters.push_back(f.string("name"));
    p.factor_levels.push_back(levels);
  }

  const auto fit = root.table("table4_fit");
  p.table4_fit = {fit.number("r2"), fit.number("r2_adj"), fit.number("r2_pred"), fit.number("cv_percent"),
                  fit.number("adeq_precision")};
  p.eq10 = eq10_model(root.table("eq10"));

  const auto e11 = root.table("eq11");
  p.target_deg = e11.number("target_deg");
  p.bounds = {range_factor(e11, "X1_bounds", "X1"), range_factor(e11, "X2_bounds", "X2"),
              range_factor(e11, "X3_bounds", "X3")};
  const auto opt = root.table("optimum");
  p.optimum = {opt.number("X1"), opt.number("X2"), opt.number("X3")};
  const auto ver = root.table("verification");
  p.verification_mean_deg = ver.number("mean_deg");
  ver.ignore("mean_relative_error_percent");
  for (const auto& n : root.tables("notes")) p.notes.push_back(n.string("where") + ": " + n.string("what"));
  for (const char* k : {"figure9", "particle", "repose_simulation"}) root.ignore(k);
  root.finish_all();

  // Verification runs (CSV: run,repose_deg,relative_error_percent).
  {
    const auto v = paper_file("verification.csv", folder);
    std::istringstream in(v.text);
    std::string line;
    int lineno = 0;
    bool header = true;
    while (std::getline(in, line)) {
      ++lineno;
      if (line.empty() || line[0] == '#') continue;
      if (header) { header = false; continue; }
      const auto c1 = line.find(','), c2 = line.find(',', c1 + 1);
      try {
        p.verification_deg.push_back(std::stod(line.substr(c1 + 1, c2 - c1 - 1)));
      } catch (const std::exception&) {
        throw std::invalid_argument(v.name + ":" + std::to_string(lineno) + ": column 'repose_deg': not a number");
      }
    }
  }

  const auto msrc = paper_file("measurements.toml", folder);
  const auto mdoc = config::Document::parse(msrc.text, msrc.name);
  const auto r = mdoc.root().table("repose_angle");
  p.repose_angle = {r.string("unit"), r.number("mean"), r.number("sd"), static_cast<int>(r.integer("n")),
                    r.string("section")};
  return p;
}

}  // namespace calbench::paper
