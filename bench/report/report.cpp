#include "bench/report/report.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <set>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "bench/campaign/analysis.hpp"
#include "bench/campaign/runner.hpp"
#include "bench/config/strict_toml.hpp"
#include "bench/io/files.hpp"
#include "bench/lab/lab_test.hpp"
#include "bench/paper/paper_data.hpp"
#include "bench/report/chromium.hpp"
#include "bench/report/html.hpp"
#include "bench/reproduce/paper_statistics.hpp"
#include "bench/version.hpp"
#include "calibration/table/data_table.hpp"

namespace calbench::report {
namespace {

// The response surfaces' colour scale: viridis (matplotlib's, van der Walt and Smith), perceptually
// uniform, so equal steps of the response look like equal steps of colour, it reads in grey and to
// colour-blind readers; a rainbow's bright yellow and cyan bands suggest edges the surface does not
// have. Ten points of its table, at equal spacing, interpolated by gnuplot.
constexpr const char* viridis_palette =
    "set palette defined (0 '#440154', 1 '#482878', 2 '#3e4989', 3 '#31688e', 4 '#26828e', 5 '#1f9e89', "
    "6 '#35b779', 7 '#6ece58', 8 '#b5de2b', 9 '#fde725')\n";

namespace fs = std::filesystem;
namespace cal = calbench::calibration;
namespace cp = calbench::campaign;
using nlohmann::json;

constexpr const char* paper_title =
    "Liu et al., “Calibration and Test of Contact Parameters between Chopped Cotton Stalks Using Response "
    "Surface Methodology” (open access)";

const char* const style = R"(
body { font-family: sans-serif; max-width: 72rem; margin: 1.5rem auto; padding: 0 1rem; color: #1a1a1a; line-height: 1.4; }
h1 { font-size: 1.6rem; } h2 { font-size: 1.25rem; border-bottom: 1px solid #bbb; margin-top: 2.2rem; }
h3 { font-size: 1.05rem; }
table { border-collapse: collapse; margin: 0.6rem 0 1rem; font-size: 0.85rem; }
caption { text-align: left; font-weight: bold; padding-bottom: 0.3rem; }
th, td { border: 1px solid #ccc; padding: 0.2rem 0.45rem; text-align: right; }
th { background: #f0f0f0; } td.text, th.text { text-align: left; }
.ours { background: #eef5ff; } .peer { background: #fff6e6; } .reality { background: #eaf7ea; }
.diff { font-family: monospace; } .bad { color: #a00; }
.legend span { padding: 0.1rem 0.5rem; margin-right: 0.6rem; border: 1px solid #ccc; }
figure { display: inline-block; margin: 0.4rem; vertical-align: top; max-width: 100%; }
figure img { max-width: 100%; border: 1px solid #ddd; } figure.half img { max-width: 34rem; }
figure.stage img { max-width: 22rem; } figcaption { font-size: 0.8rem; color: #444; max-width: 34rem; }
code, .eq { font-family: monospace; font-size: 0.85rem; } .eq { display: block; margin: 0.3rem 0 0.6rem 1rem; }
.note { color: #555; font-size: 0.9rem; }
@media print { body { max-width: none; margin: 0; } h2 { break-before: auto; } figure { break-inside: avoid; } }
)";

std::string td(const std::string& content, const std::string& css) {
  return "<td class=\"" + css + "\">" + content + "</td>";
}
std::string ours(const std::string& c) { return td(c, "ours"); }
std::string peer(const std::string& c) { return td(c, "peer"); }
std::string real(const std::string& c) { return td(c, "reality"); }
std::string text(const std::string& c) { return td(escape(c), "text"); }
std::string diff(double v, int significant = 3) { return td(number(v, significant, true), "diff"); }
std::string diff_fixed(double v, int decimals) { return td(fixed(v, decimals, true), "diff"); }
const double nan = std::nan("");

std::optional<double> json_number(const json& j, const std::string& dotted) {
  const json* node = &j;
  std::size_t start = 0;
  while (start <= dotted.size()) {
    const auto end = std::min(dotted.find('.', start), dotted.size());
    const std::string key = dotted.substr(start, end - start);
    if (!node->is_object() || !node->contains(key)) return std::nullopt;
    node = &(*node)[key];
    start = end + 1;
  }
  if (node->is_number()) return node->get<double>();
  return std::nullopt;
}

/// One physical measurement of data/cotton_stalk/measurements.toml (reality).
struct Reality {
  bool known = false;
  double mean = nan, sd = nan;
  int n = 0;
  std::string unit, section;
};

Reality read_reality(const std::string& key, const std::string& folder) {
  Reality r;
  const auto src = paper::paper_file("measurements.toml", folder);
  const auto doc = config::Document::parse(src.text, src.name);
  const auto root = doc.root();
  if (!root.contains(key)) return r;
  const auto t = root.table(key);
  if (!t.contains("mean")) return r;
  r.known = true;
  r.mean = t.number("mean");
  r.sd = t.number("sd", nan);
  r.n = static_cast<int>(t.integer("n", 0));
  r.unit = t.string("unit", "");
  r.section = t.string("section", "");
  return r;
}

std::string plus_minus(double mean, double sd, int significant = 4) {
  if (!std::isfinite(sd)) return number(mean, significant);
  return number(mean, significant) + " ± " + number(sd, 2);
}

/// The report being written.
struct Writer {
  const ReportInputs& in;
  ReportOutcome out;
  cp::CampaignFolder folder;
  paper::PaperData paper;
  reproduce::PaperStatistics paper_stats;
  std::optional<cp::CampaignAnalysis> ca;
  std::string analysis_error;
  std::vector<cp::RunRow> design, verification;
  lab::RunContext figures;
  std::ostringstream body;
  std::vector<std::pair<std::string, std::string>> toc;

  Writer(const ReportInputs& inputs, cp::CampaignFolder f) : in(inputs), folder(std::move(f)) {}

  const cp::Campaign& campaign() const { return folder.campaign; }
  bool comparable() const { return out.paper_comparable; }

  void section(const std::string& id, const std::string& heading) {
    body << "<h2 id=\"" << id << "\">" << escape(heading) << "</h2>\n";
    toc.emplace_back(id, heading);
    out.sections.push_back(id);
  }
  void note(const std::string& s) {
    body << "<p class=\"note\">" << escape(s) << "</p>\n";
  }
  void missing(const std::string& s) {
    out.notes.push_back(s);
    note(s);
  }
  /// A plot through gnuplot, embedded; a missing PNG (no gnuplot, a failed script) is a note.
  void plot(const std::string& png, const std::string& script, const std::string& caption,
            const std::string& css = "half") {
    // Names such as stalk_stalk_restitution are text, not gnuplot's enhanced-text subscripts.
    figures.plot(png, "set termoption noenhanced\n" + script);
    if (!fs::exists(figures.out / png)) {
      missing("Plot " + png + " could not be drawn (gnuplot missing or failed; see " +
              (figures.out / (png.substr(0, png.rfind('.')) + ".gp.log")).string() + ").");
      return;
    }
    embed(figures.out / png, caption, css);
  }
  void embed(const fs::path& image, const std::string& caption, const std::string& css = "half") {
    body << figure(image, caption, css);
    ++out.images;
  }

  // ---- the sections ----------------------------------------------------------------------------

  void header() {
    const auto& c = campaign();
    const auto counts = folder.db.counts("design");
    const auto vcounts = folder.db.counts("verification");
    body << "<p>Campaign <code>" << escape(c.name) << "</code> in <code>" << escape(folder.dir.string())
         << "</code>: virtual lab test <code>" << escape(c.test) << "</code>, response <code>" << escape(c.response)
         << "</code> as <code>" << escape(c.response_name) << "</code>, " << (c.quick ? "QUICK fidelity (the test's [quick] section: a preview, not calibration quality)" : "default fidelity")
         << "; design runs " << counts.done << "/" << counts.total() << " done (" << counts.failed << " failed, "
         << counts.pending + counts.running << " not run), verification runs " << vcounts.done << "/" << vcounts.total()
         << " done. calbench " << escape(calbench::version) << ", written " << escape(cp::utc_timestamp()) << ".</p>\n";
    body << "<p>The paper: " << escape(paper_title)
         << ". Its numbers are read from calbench's data/cotton_stalk files.</p>\n"
         << "<p class=\"legend\"><span class=\"ours\">calbench (this campaign)</span><span class=\"peer\">peer "
            "simulation: EDEM in the paper</span><span class=\"reality\">reality: physical measurements</span> "
            "Differences are calbench minus the other value.</p>\n";
    if (!comparable())
      missing("The campaign's factors are not the paper's X1-X3 of Table 2 (same count and ranges), so its design "
              "points have no counterpart in Table 3: the paper's columns are left out.");
  }

  void inputs_section() {
    section("inputs", "Inputs (Table 1)");
    json inputs;
    for (const auto& r : design)
      if (r.status == "done" && !r.result_json.empty()) {
        inputs = json::parse(r.result_json).value("inputs", json::object());
        break;
      }
    const auto& t = paper.table1;
    struct Row {
      const char* what;
      double paper_value;
      const char* key;  // in the run's result "inputs"
      const char* unit;
    };
    const Row rows[] = {
        {"stalk density", t.stalk_density, "stalk_density", "kg/m³"},
        {"stalk Young's modulus", t.stalk_youngs_modulus, "stalk_youngs_modulus", "Pa"},
        {"stalk Poisson's ratio", t.stalk_poisson_ratio, "stalk_poisson_ratio", ""},
        {"steel density", t.steel_density, "steel.density", "kg/m³"},
        {"steel Young's modulus", t.steel_youngs_modulus, "steel.youngs_modulus", "Pa"},
        {"steel Poisson's ratio", t.steel_poisson_ratio, "steel.poisson_ratio", ""},
        {"stalk-steel restitution", t.stalk_steel_restitution, "stalk_steel.restitution", ""},
        {"stalk-steel static friction", t.stalk_steel_static_friction, "stalk_steel.static_friction", ""},
        {"stalk-steel rolling friction", t.stalk_steel_rolling_friction, "stalk_steel.rolling_friction", ""},
    };
    std::vector<std::vector<std::string>> table_rows;
    for (const auto& r : rows) {
      const auto used = json_number(inputs, r.key);
      table_rows.push_back({text(r.what), text(r.unit), peer(number(r.paper_value, 4)),
                            ours(used ? number(*used, 4) : "—"),
                            used ? diff(*used - r.paper_value) : td("—", "diff"),
                            used && *used != r.paper_value ? text("differs: ×" + number(*used / r.paper_value, 3))
                                                           : text(used ? "as Table 1" : "not an input of this test")}); 
    }
    body << table("Table 1 of the paper beside the inputs of this campaign's first done run", {"parameter", "unit", "paper (Table 1)", "calbench run", "difference", ""},
                  table_rows);
    if (inputs.contains("stalk_youngs_modulus") && inputs["stalk_youngs_modulus"].is_number() &&
        inputs["stalk_youngs_modulus"].get<double>() != t.stalk_youngs_modulus)
      note("The stalk's Young's modulus in the contacts is reduced (a time-scale knob, as EDEM users do): Table 1's "
           "value would need a much smaller time step. See data/lab/repose.toml for its measured effect.");
    if (inputs.empty()) missing("No design run is done, so the inputs the runs used are unknown.");
  }

  void levels_section() {
    section("levels", "Factors and levels (Table 2)");
    const auto& c = campaign();
    double alpha = 1.0;
    for (const auto& r : design)
      for (double x : r.coded) alpha = std::max(alpha, std::abs(x));
    std::vector<double> codes{-alpha, -1, 0, 1, alpha};
    std::vector<std::string> header{"symbol", "parameter", "config key"};
    for (double x : codes) header.push_back("coded " + fixed(x, 2));
    if (comparable()) header.push_back("paper's printed levels (Table 2)");
    std::vector<std::vector<std::string>> rows;
    for (std::size_t i = 0; i < c.factors.size(); ++i) {
      const auto& f = c.factors[i];
      cal::Factor coding{f.symbol, f.low, f.high};
      std::vector<std::string> row{text(f.symbol), text(f.name), text(f.key)};
      for (double x : codes) row.push_back(ours(number(coding.to_actual(x), 4)));
      if (comparable()) {
        std::string printed;
        for (double v : paper.factor_levels[i]) printed += (printed.empty() ? "" : ", ") + number(v, 3);
        row.push_back(peer(escape(printed)));
      }
      rows.push_back(row);
    }
    body << table("The campaign's coding: actual values at each coded level", header, rows);
    if (comparable())
      note("The paper prints its levels rounded to two decimals; calbench uses the exact rotatable alpha " +
           fixed(alpha, 5) + " (8^(1/4)); data/cotton_stalk/paper.toml notes where a printed level differs from it.");
  }

  /// Table 3 rows of the paper matched to this campaign's design points (index into the table, or -1).
  struct PaperRow {
    std::vector<double> coded;
    double y = nan, sd = nan;
    int run = 0;
  };
  std::vector<PaperRow> paper_rows;
  std::map<int, int> paper_row_of_point;

  void match_table3() {
    if (!comparable()) return;
    const auto src = paper::paper_file("table3_ccd.csv", in.paper_data);
    const auto t = cal::DataTable::parse(src.text, src.name);
    for (std::size_t r = 0; r < t.rows(); ++r) {
      PaperRow p;
      for (const char* x : {"X1", "X2", "X3"}) {
        double v = std::stod(t.cell(r, t.column_index(x)));
        // The paper prints the axial distance 1.68179 as 1.68.
        if (std::abs(std::abs(v) - 1.68) < 0.005) v = std::copysign(paper.alpha_exact, v);
        p.coded.push_back(v);
      }
      p.y = std::stod(t.cell(r, t.column_index("Y")));
      if (t.has_column("Y_sd")) p.sd = std::stod(t.cell(r, t.column_index("Y_sd")));
      p.run = std::stoi(t.cell(r, t.column_index("run")));
      paper_rows.push_back(p);
    }
    // Each design point (in standard order) takes the first unused paper row at the same setting;
    // the six centre points pair with the paper's six centre runs in order.
    std::vector<bool> used(paper_rows.size(), false);
    std::map<int, const cp::RunRow*> points;
    for (const auto& r : design) points.emplace(r.point, &r);
    for (const auto& [point, row] : points)
      for (std::size_t k = 0; k < paper_rows.size(); ++k) {
        if (used[k]) continue;
        bool same = true;
        for (std::size_t i = 0; i < 3; ++i) same = same && std::abs(paper_rows[k].coded[i] - row->coded[i]) < 1e-6;
        if (!same) continue;
        used[k] = true;
        paper_row_of_point[point] = static_cast<int>(k);
        break;
      }
  }

  void design_section() {
    section("design", "Design and responses (Table 3)");
    const auto& c = campaign();
    std::vector<std::string> header{"run", "point", "type"};
    for (const auto& f : c.factors) header.push_back(f.symbol + " coded");
    for (const auto& f : c.factors) header.push_back(f.symbol);
    header.insert(header.end(), {"seed", "status", "calbench " + c.response_name});
    if (comparable()) header.insert(header.end(), {"paper run", "EDEM Y (Table 3)", "EDEM sd", "difference"});
    header.push_back("wall [s]");
    std::vector<std::vector<std::string>> rows;
    std::vector<double> differences;
    for (const auto& r : design) {
      std::vector<std::string> row{std::to_string(r.run_id), std::to_string(r.point), text(r.point_type)};
      for (double x : r.coded) row.push_back(fixed(x, 3));
      for (double x : r.actual) row.push_back(number(x, 4));
      row.push_back(std::to_string(r.seed));
      row.push_back(r.status == "done" ? text("done") : td(escape(r.status), "text bad"));
      row.push_back(ours(r.response ? fixed(*r.response, 2) : "—"));
      if (comparable()) {
        const auto it = paper_row_of_point.find(r.point);
        if (it == paper_row_of_point.end()) {
          row.insert(row.end(), {"—", peer("—"), peer("—"), td("—", "diff")});
        } else {
          const auto& p = paper_rows[static_cast<std::size_t>(it->second)];
          row.push_back(std::to_string(p.run));
          row.push_back(peer(fixed(p.y, 2)));
          row.push_back(peer(fixed(p.sd, 2)));
          if (r.response) {
            differences.push_back(*r.response - p.y);
            row.push_back(diff_fixed(*r.response - p.y, 2));
          } else {
            row.push_back(td("—", "diff"));
          }
        }
      }
      row.push_back(fixed(r.wall_seconds, 1));
      rows.push_back(row);
    }
    body << table("The design runs in run order: calbench's response beside EDEM's at the same design point", header,
                  rows);
    if (!differences.empty()) {
      const double n = static_cast<double>(differences.size());
      const double mean = std::accumulate(differences.begin(), differences.end(), 0.0) / n;
      double ss = 0, mean_abs = 0;
      for (double d : differences) {
        ss += (d - mean) * (d - mean);
        mean_abs += std::abs(d) / n;
      }
      note("calbench minus EDEM over " + std::to_string(differences.size()) + " design points: mean " +
           fixed(mean, 2, true) + " deg, sd " + (n > 1 ? fixed(std::sqrt(ss / (n - 1)), 2) : std::string("—")) +
           " deg, mean |difference| " + fixed(mean_abs, 2) +
           " deg. The paper does not say how many EDEM runs each Table 3 value averages (its sd column).");
    }
    for (const auto& r : design)
      if (r.status == "failed") note("Run " + std::to_string(r.run_id) + " failed: " + r.error.substr(0, 300));
  }

  void anova_section() {
    section("anova", "ANOVA and fit statistics (Table 4)");
    if (!ca) {
      missing("No analysis: " + analysis_error);
      return;
    }
    const auto& an = ca->analysis;
    std::map<std::string, std::vector<std::string>> printed;  // source -> ss, f, p_printed, df
    if (comparable()) {
      const auto src = paper::paper_file("table4_anova.csv", in.paper_data);
      const auto t = cal::DataTable::parse(src.text, src.name);
      for (std::size_t r = 0; r < t.rows(); ++r)
        printed[t.cell(r, t.column_index("source"))] = {t.cell(r, t.column_index("ss")), t.cell(r, t.column_index("f")),
                                                        t.cell(r, t.column_index("p_printed")),
                                                        t.cell(r, t.column_index("df"))};
    }
    std::vector<std::string> header{"source", "df", "SS", "F", "p"};
    if (comparable()) header.insert(header.end(), {"paper df", "paper SS", "paper F", "paper p", "SS difference"});
    std::vector<std::vector<std::string>> rows;
    for (const auto& a : an.anova) {
      std::vector<std::string> row{text(a.source), ours(std::to_string(a.df)), ours(number(a.ss, 4)),
                                   ours(a.f ? number(*a.f, 4) : ""), ours(a.p ? fixed(*a.p, 4) : "")};
      if (comparable()) {
        const auto it = printed.find(a.source);
        if (it == printed.end()) {
          row.insert(row.end(), {peer(""), peer(""), peer(""), peer(""), td("", "diff")});
        } else {
          const auto& p = it->second;
          row.insert(row.end(), {peer(p[3]), peer(p[0]), peer(p[1]), peer(escape(p[2])),
                                 p[0].empty() ? td("", "diff") : diff(a.ss - std::stod(p[0]), 3)});
        }
      }
      rows.push_back(row);
    }
    body << table("Analysis of variance of " + an.response + " (" + campaign().model_name + " model)", header, rows);
    const auto& f = an.fit;
    const auto& pf = paper.table4_fit;
    struct Stat {
      const char* name;
      double ours_value, paper_value;
      int decimals;
    };
    const Stat stats[] = {{"R²", f.r2, pf.r2, 4},
                          {"adjusted R²", f.r2_adj, pf.r2_adj, 4},
                          {"predicted R²", f.r2_pred, pf.r2_pred, 4},
                          {"C.V. [%]", f.cv_percent, pf.cv_percent, 2},
                          {"adequate precision", f.adeq_precision, pf.adeq_precision, 2}};
    std::vector<std::vector<std::string>> srows;
    for (const auto& s : stats) {
      std::vector<std::string> row{text(s.name), ours(fixed(s.ours_value, s.decimals))};
      if (comparable())
        row.insert(row.end(), {peer(fixed(s.paper_value, s.decimals)), diff_fixed(s.ours_value - s.paper_value, s.decimals)});
      srows.push_back(row);
    }
    std::vector<std::string> sheader{"statistic", "calbench"};
    if (comparable()) sheader.insert(sheader.end(), {"paper (under Table 4)", "difference"});
    body << table("Fit statistics", sheader, srows);
    if (!an.eliminated.empty()) {
      std::string e;
      for (const auto& t : an.eliminated) e += " " + t;
      note("Backward elimination removed:" + e);
    }
  }

  void equations_section() {
    section("equations", "The fitted equations (eq. (10))");
    if (!ca) {
      missing("No equations: " + analysis_error);
      return;
    }
    const auto& an = ca->analysis;
    body << "<h3>calbench, coded units</h3><span class=\"eq ours\">" << escape(an.coded_model.equation(an.response, 4))
         << "</span>\n<h3>calbench, actual units</h3><span class=\"eq ours\">"
         << escape(an.actual_model.equation(an.response, 4)) << "</span>\n";
    if (!comparable()) return;
    body << "<h3>The paper's eq. (10), actual units (fitted to EDEM's Table 3)</h3><span class=\"eq peer\">"
         << escape(paper.eq10.equation("Y", 4)) << "</span>\n";
    // Coefficient by coefficient, coded: ours against Table 3 through the same engine (which
    // reproduces eq. (10) to the paper's digits; see `calbench reproduce`).
    const auto& pm = paper_stats.analysis.coded_model;
    std::vector<std::vector<std::string>> rows;
    for (std::size_t t = 0; t < an.coded_model.terms.size(); ++t) {
      const std::string name = cal::term_name(an.coded_model.terms[t], an.coded_model.factor_names);
      double paper_value = nan;
      for (std::size_t k = 0; k < pm.terms.size(); ++k)
        if (cal::term_name(pm.terms[k], pm.factor_names) == name) paper_value = pm.coefficients(static_cast<Eigen::Index>(k));
      const double v = an.coded_model.coefficients(static_cast<Eigen::Index>(t));
      rows.push_back({text(name), ours(number(v, 4)), peer(number(paper_value, 4)),
                      diff(v - paper_value)});
    }
    body << table("Coefficients in coded units: calbench against EDEM's Table 3 fitted by the same engine",
                  {"term", "calbench", "EDEM (Table 3)", "difference"}, rows);
  }

  /// The campaign's model at coded x (ours) and the paper's eq. (10) at the same coded x.
  double ours_at(const Eigen::VectorXd& coded) const { return ca->analysis.coded_model.predict(coded); }
  double paper_at(const Eigen::VectorXd& coded) const { return paper_stats.analysis.coded_model.predict(coded); }

  void residuals_section() {
    section("residuals", "Normal plot of residuals (Figure 8)");
    if (!ca) {
      missing("No residuals: " + analysis_error);
      return;
    }
    auto write_normal = [&](const cal::Diagnostics& d, const std::string& file) {
      std::ostringstream s;
      s << "# externally studentized residual, normal % probability, z, run index\n";
      for (Eigen::Index i = 0; i < d.normal_plot_residual.size(); ++i)
        s << d.normal_plot_residual(i) << ' ' << d.normal_plot_probability_percent(i) << ' ' << d.normal_plot_z(i)
          << ' ' << d.normal_plot_run[static_cast<std::size_t>(i)] << '\n';
      figures.write_artefact(file, s.str());
    };
    write_normal(ca->analysis.diagnostics, "normal_ours.dat");
    std::string script =
        "set xlabel 'externally studentized residual'\nset ylabel 'normal quantile z (Hazen plotting position)'\n"
        "set grid\nset key top left\nset title 'Normal plot of residuals (cf. Figure 8)'\n"
        "plot x with lines lc 'gray' dt 2 title 'normal line', 'normal_ours.dat' using 1:3 with points pt 7 ps 1.3 lc "
        "rgb '#1f5fbf' title 'calbench'";
    if (comparable()) {
      write_normal(paper_stats.analysis.diagnostics, "normal_paper.dat");
      script += ", 'normal_paper.dat' using 1:3 with points pt 6 ps 1.5 lc rgb '#d07000' title 'EDEM (Table 3, fitted by calbench)'";
    }
    plot("normal_plot.png", script,
         "Figure 8 counterpart: residuals of calbench's fit" +
             std::string(comparable() ? " and of EDEM's Table 3 through the same engine" : "") +
             ". Points on the line: normally distributed residuals.");
  }

  void single_factor_section() {
    section("single-factor", "Single-factor curves (Figure 9)");
    if (!ca) {
      missing("No curves: " + analysis_error);
      return;
    }
    const auto& c = campaign();
    const std::size_t k = c.factors.size();
    double alpha = 1.0;
    for (const auto& r : design)
      for (double x : r.coded) alpha = std::max(alpha, std::abs(x));
    std::ostringstream s;
    s << "# coded level, then per factor: calbench, paper (the others at 0)\n";
    for (int i = 0; i <= 80; ++i) {
      const double x = -alpha + 2 * alpha * i / 80.0;
      s << x;
      for (std::size_t f = 0; f < k; ++f) {
        Eigen::VectorXd v = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(k));
        v(static_cast<Eigen::Index>(f)) = x;
        s << ' ' << ours_at(v) << ' ' << (comparable() ? paper_at(v) : nan);
      }
      s << '\n';
    }
    figures.write_artefact("single_factor.dat", s.str());
    std::string script = "set xlabel 'coded level (the other factors at 0)'\nset ylabel '" + c.response_name +
                         "'\nset grid\nset key outside right\nset title 'Single-factor effects (cf. Figure 9)'\nplot ";
    const char* colours[] = {"#1f5fbf", "#c0392b", "#2e8b57", "#8e44ad", "#d07000", "#555555"};
    for (std::size_t f = 0; f < k; ++f) {
      const std::string col = colours[f % 6];
      script += std::string(f ? ", " : "") + "'single_factor.dat' using 1:" + std::to_string(2 + 2 * f) +
                " with lines lw 2 lc rgb '" + col + "' title '" + c.factors[f].symbol + " calbench'";
      if (comparable())
        script += ", '' using 1:" + std::to_string(3 + 2 * f) + " with lines lw 2 dt 2 lc rgb '" + col + "' title '" +
                  c.factors[f].symbol + " paper eq. (10)'";
    }
    plot("single_factor.png", script,
         "Figure 9 counterpart: each factor alone from -alpha to +alpha, the others at their centre; solid "
         "calbench, dashed the paper's eq. (10).");
  }

  void interactions_section() {
    section("interactions", "Interactions: contour plots (Figure 10)");
    if (!ca) {
      missing("No contours: " + analysis_error);
      return;
    }
    const auto& c = campaign();
    const std::size_t k = c.factors.size();
    if (k < 2) {
      missing("One factor: no interaction to plot.");
      return;
    }
    for (std::size_t a = 0; a < k; ++a)
      for (std::size_t b = a + 1; b < k; ++b) {
        const std::string pair = c.factors[a].symbol + c.factors[b].symbol;
        const cal::Factor fa{c.factors[a].symbol, c.factors[a].low, c.factors[a].high};
        const cal::Factor fb{c.factors[b].symbol, c.factors[b].low, c.factors[b].high};
        std::ostringstream so, sp;
        double lo = 1e300, hi = -1e300;
        for (int i = 0; i <= 40; ++i) {
          for (int j = 0; j <= 40; ++j) {
            Eigen::VectorXd v = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(k));
            v(static_cast<Eigen::Index>(a)) = -1 + i / 20.0;
            v(static_cast<Eigen::Index>(b)) = -1 + j / 20.0;
            const double xa = fa.to_actual(v(static_cast<Eigen::Index>(a))), xb = fb.to_actual(v(static_cast<Eigen::Index>(b)));
            const double yo = ours_at(v);
            so << xa << ' ' << xb << ' ' << yo << '\n';
            lo = std::min(lo, yo);
            hi = std::max(hi, yo);
            if (comparable()) {
              const double yp = paper_at(v);
              sp << xa << ' ' << xb << ' ' << yp << '\n';
              lo = std::min(lo, yp);
              hi = std::max(hi, yp);
            }
          }
          so << '\n';
          sp << '\n';
        }
        const std::string fo = "contour_" + pair + "_ours.dat", fp = "contour_" + pair + "_paper.dat";
        figures.write_artefact(fo, so.str());
        if (comparable()) figures.write_artefact(fp, sp.str());
        // Contour lines are traced into tables first, then drawn over the coloured map.
        // One set of levels for both panels, about ten, at a round step.
        const double raw = (hi - lo) / 10, magnitude = std::pow(10.0, std::floor(std::log10(raw > 0 ? raw : 1.0)));
        const double step = std::ceil(raw / magnitude) * magnitude;
        const std::string levels = number(std::floor(lo / step) * step, 8) + "," + number(step, 8) + "," + number(hi, 8);
        auto panel = [&](const std::string& grid, const std::string& title) {
          const std::string lines = grid.substr(0, grid.size() - 4) + "_lines.tab";
          return "set contour base\nset cntrparam levels incremental " + levels + "\nunset surface\nset table '" + lines + "'\nsplot '" +
                 grid + "' using 1:2:3 with lines\nunset table\nunset contour\nset surface\nset title '" + title +
                 "'\nplot '" + grid + "' using 1:2:3 with image notitle, '" + lines +
                 "' using 1:2 with lines lc 'black' notitle, '" + lines +
                 "' every 60 using 1:2:(sprintf('%.1f',$3)) with labels font ',8' notitle\n";
        };
        std::string script = "set terminal pngcairo size " + std::string(comparable() ? "1300,560" : "700,560") +
                             " noenhanced font 'Sans,10'\nset xlabel '" + c.factors[a].symbol + " " + c.factors[a].name +
                             "'\nset ylabel '" + c.factors[b].symbol + " " + c.factors[b].name + "'\nset cbrange [" +
                             number(lo, 6) + ":" + number(hi, 6) + "]\nset cblabel '" + c.response_name +
                             "'\nset xrange [" + number(fa.low, 6) + ":" + number(fa.high, 6) + "]\nset yrange [" +
                             number(fb.low, 6) + ":" + number(fb.high, 6) + "]\n" + viridis_palette;
        if (comparable()) script += "set multiplot layout 1,2\n";
        script += panel(fo, "calbench");
        if (comparable()) script += panel(fp, "paper eq. (10) (EDEM)") + "unset multiplot\n";
        plot("contour_" + pair + ".png", script,
             "Figure 10 counterpart: " + c.factors[a].symbol + " against " + c.factors[b].symbol +
                 " over the factorial box, the other factors at their centre" +
                 (comparable() ? "; left calbench, right the paper's eq. (10), one colour scale." : "."),
             "");
      }
  }

  /// The run folder of a row, absolute.
  fs::path run_dir(const cp::RunRow& r) const {
    const fs::path a = r.artefacts;
    return a.is_absolute() ? a : folder.dir / a;
  }

  static bool is_stage_image(const std::string& name) {
    const auto first = name.find('.');
    return first != std::string::npos && name.find('.', first + 1) != std::string::npos && name.size() > 4 &&
           name.substr(name.size() - 4) == ".png";
  }

  void imaging_section() {
    section("imaging", "Image processing of a pile (Figure 6) and rendered piles");
    // The first run (centre points first) whose folder holds the saved pipeline stages.
    std::vector<const cp::RunRow*> order;
    for (const auto& r : design)
      if (r.point_type == "center") order.push_back(&r);
    for (const auto& r : design)
      if (r.point_type != "center") order.push_back(&r);
    for (const auto& r : verification) order.push_back(&r);
    const cp::RunRow* staged = nullptr;
    std::vector<fs::path> stages;
    for (const auto* r : order) {
      if (r->status != "done") continue;
      std::error_code ec;
      std::vector<fs::path> found;
      for (const auto& e : fs::directory_iterator(run_dir(*r), ec))
        if (is_stage_image(e.path().filename().string())) found.push_back(e.path());
      if (found.empty()) continue;
      std::sort(found.begin(), found.end());
      staged = r;
      stages = found;
      break;
    }
    if (!staged) {
      missing("No run folder holds saved image-processing stages (the repose test saves them for the view named by "
              "views.save_stages), so Figure 6 has no counterpart here.");
    } else {
      body << "<p>Run " << staged->run_id << " (" << escape(staged->point_type) << ", " << escape(run_dir(*staged).string())
           << "): the stages of section 2.4.1 — (a) the framed input, (b) grayscale, (c) binarised, (d) filled, "
              "(e) boundary, (f) the fitted lines.</p>\n";
      for (const auto& p : stages) embed(p, "run " + std::to_string(staged->run_id) + ": " + p.filename().string(), "stage");
    }
    // Rendered piles: the lowest and highest response, one centre run and the first verification run.
    std::vector<const cp::RunRow*> picks;
    const cp::RunRow *low = nullptr, *high = nullptr, *centre = nullptr;
    for (const auto& r : design) {
      if (!r.response) continue;
      if (!low || *r.response < *low->response) low = &r;
      if (!high || *r.response > *high->response) high = &r;
      if (!centre && r.point_type == "center") centre = &r;
    }
    for (const auto* r : {low, high, centre}) picks.push_back(r);
    for (const auto& r : verification)
      if (r.response) {
        picks.push_back(&r);
        break;
      }
    std::set<int> shown;
    int piles = 0;
    for (const auto* r : picks) {
      if (!r || !shown.insert(r->run_id).second) continue;
      std::error_code ec;
      std::vector<fs::path> views;
      for (const auto& e : fs::directory_iterator(run_dir(*r), ec)) {
        const auto name = e.path().filename().string();
        if (name.rfind("view_", 0) == 0 && !is_stage_image(name) && e.path().extension() == ".png")
          views.push_back(e.path());
      }
      std::sort(views.begin(), views.end());
      for (const auto& v : views) {
        embed(v, "run " + std::to_string(r->run_id) + " (" + r->point_type + ", " + campaign().response_name + " = " +
                     fixed(*r->response, 2) + "): " + v.filename().string());
        ++piles;
      }
    }
    if (piles == 0) missing("No run folder holds rendered pile views (view_*.png).");
  }

  void optimum_section() {
    section("optimum", "Optimum (eq. (11)) and verification (section 3.2)");
    const auto& c = campaign();
    const Reality reality = comparable() ? read_reality("repose_angle", in.paper_data) : Reality{};
    if (c.target)
      body << "<p>Target " << escape(c.response_name) << " = " << fixed(*c.target, 2)
           << (reality.known ? " (reality: the angle measured on real stalks, " + plus_minus(reality.mean, reality.sd) +
                                   " " + reality.unit + ", n = " + std::to_string(reality.n) + ", section " +
                                   reality.section + ")"
                             : std::string())
           << ".</p>\n";
    if (!ca || !ca->optimized) {
      missing(!ca ? "No optimum: " + analysis_error : "The campaign has no [target]: no optimum.");
    } else {
      const auto& best = ca->optimum.solutions.front();
      std::vector<std::string> header{"", "calbench optimum"};
      if (comparable()) header.push_back("paper optimum (section 3.2)");
      std::vector<std::vector<std::string>> rows;
      Eigen::VectorXd paper_coded(static_cast<Eigen::Index>(c.factors.size()));
      for (std::size_t i = 0; i < c.factors.size(); ++i) {
        const auto ii = static_cast<Eigen::Index>(i);
        std::vector<std::string> row{text(c.factors[i].symbol + " " + c.factors[i].name), ours(number(best.actual(ii), 4))};
        if (comparable()) {
          row.push_back(peer(fixed(paper.optimum[i], 2)));
          paper_coded(ii) = cal::Factor{"", c.factors[i].low, c.factors[i].high}.to_coded(paper.optimum[i]);
        }
        rows.push_back(row);
      }
      std::vector<std::string> pred{text("predicted " + c.response_name + " by calbench's model"),
                                    ours(fixed(best.predicted(0), 2))};
      if (comparable()) pred.push_back(ours(fixed(ours_at(paper_coded), 2)));
      rows.push_back(pred);
      if (comparable())
        rows.push_back({text("predicted by the paper's eq. (10)"), peer(fixed(paper_at(best.coded), 2)),
                        peer(fixed(paper_stats.paper_optimum_prediction, 2))});
      std::vector<std::string> d{text("desirability"), ours(fixed(best.desirability, 4))};
      if (comparable()) d.push_back(peer(""));
      rows.push_back(d);
      body << table("The optimum of each model, and each model's prediction at both optima", header, rows);
      if (ca->optimum.optimal_set.is_surface) {
        std::string spans;
        for (std::size_t i = 0; i < c.factors.size(); ++i)
          spans += " " + c.factors[i].symbol + " " + number(ca->optimum.optimal_set.actual_min(static_cast<Eigen::Index>(i)), 3) +
                   "…" + number(ca->optimum.optimal_set.actual_max(static_cast<Eigen::Index>(i)), 3) + ";";
        note("The target is met on a " + std::to_string(ca->optimum.optimal_set.dimension) +
             "-D set of settings, not at one point; the optimum is one point of it. The set spans" + spans);
      }
    }

    // Verification runs: ours, EDEM's five, and reality.
    std::vector<std::vector<std::string>> rows;
    std::vector<double> ys;
    const double target = c.target.value_or(nan);
    for (const auto& r : verification) {
      std::vector<std::string> row{std::to_string(r.run_id), std::to_string(r.seed), text(r.status)};
      std::string factors;
      for (std::size_t i = 0; i < r.actual.size(); ++i)
        factors += (i ? ", " : "") + c.factors[i].symbol + " = " + number(r.actual[i], 4);
      row.push_back(text(factors));
      row.push_back(ours(r.response ? fixed(*r.response, 2) : "—"));
      row.push_back(r.response ? diff_fixed(100 * (*r.response - target) / target, 2) : td("—", "diff"));
      if (r.response) ys.push_back(*r.response);
      rows.push_back(row);
    }
    if (!verification.empty()) {
      body << table("calbench's verification runs; relative error (Y - target) / target in %",
                    {"run", "seed", "status", "at", "calbench " + c.response_name, "relative error [%]"}, rows);
      if (ca && ca->optimized) {
        const auto& best = ca->optimum.solutions.front();
        double gap = 0;
        for (std::size_t i = 0; i < verification.front().coded.size(); ++i)
          gap = std::max(gap, std::abs(verification.front().coded[i] - best.coded(static_cast<Eigen::Index>(i))));
        if (gap > 1e-9)
          note("These verification runs are at another point than the optimum of the analysis above (the analysis "
               "changed since they ran; largest coded difference " + number(gap, 3) + ").");
      }
    } else {
      missing("No verification runs yet (`calbench campaign verify`).");
    }
    if (comparable()) {
      const auto src = paper::paper_file("verification.csv", in.paper_data);
      const auto t = cal::DataTable::parse(src.text, src.name);
      std::vector<std::vector<std::string>> prow;
      for (std::size_t r = 0; r < t.rows(); ++r) {
        const double y = std::stod(t.cell(r, t.column_index("repose_deg")));
        prow.push_back({t.cell(r, t.column_index("run")), peer(fixed(y, 2)),
                        peer(t.cell(r, t.column_index("relative_error_percent"))),
                        diff_fixed(100 * (y - paper.target_deg) / paper.target_deg, 2)});
      }
      body << table("The paper's five EDEM verification runs at (0.45, 0.47, 0.16)",
                    {"run", "EDEM Y", "relative error as printed [%]", "signed relative error [%]"}, prow);
    }
    std::vector<std::vector<std::string>> summary;
    if (!ys.empty()) {
      const double n = static_cast<double>(ys.size());
      const double mean = std::accumulate(ys.begin(), ys.end(), 0.0) / n;
      double ss = 0;
      for (double y : ys) ss += (y - mean) * (y - mean);
      const double sd = n > 1 ? std::sqrt(ss / (n - 1)) : nan;
      std::vector<std::string> row{text("calbench verification mean"), ours(plus_minus(mean, sd)), std::to_string(ys.size()),
                                   diff_fixed(100 * (mean - target) / target, 2)};
      if (reality.known) row.push_back(diff_fixed(mean - reality.mean, 2));
      summary.push_back(row);
    }
    if (comparable()) {
      double ss = 0;
      for (double y : paper.verification_deg) ss += (y - paper.verification_mean_deg) * (y - paper.verification_mean_deg);
      const double sd = std::sqrt(ss / static_cast<double>(paper.verification_deg.size() - 1));
      summary.push_back({text("EDEM verification mean (section 3.2)"),
                         peer(plus_minus(paper.verification_mean_deg, sd)), std::to_string(paper.verification_deg.size()),
                         diff_fixed(100 * (paper.verification_mean_deg - paper.target_deg) / paper.target_deg, 2),
                         diff_fixed(paper.verification_mean_deg - reality.mean, 2)});
    }
    if (reality.known)
      summary.push_back({text("reality: measured on real stalks (" + reality.section + ")"),
                         real(plus_minus(reality.mean, reality.sd)), std::to_string(reality.n), "", ""});
    if (!summary.empty()) {
      std::vector<std::string> header{"", "mean ± sd", "n", "relative error of the mean [%]"};
      if (reality.known) header.push_back("difference to reality [deg]");
      for (auto& r : summary) r.resize(header.size());
      body << table("Verification in summary", header, summary);
    }
  }

  void lab_section() {
    if (in.lab_dirs.empty()) return;
    section("lab", "Single-particle lab tests (section 2.3)");
    // The physical measurement each test reproduces, by test name (data/cotton_stalk/measurements.toml).
    const std::map<std::string, std::string> measured{{"density", "density"},
                                                      {"compression", "youngs_modulus"},
                                                      {"restitution", "stalk_steel_restitution"},
                                                      {"incline", "stalk_steel_static_friction"},
                                                      {"rolling", "stalk_steel_rolling_friction"}};
    std::vector<std::vector<std::string>> rows;
    std::vector<std::pair<std::string, fs::path>> images;
    for (const auto& dir : in.lab_dirs) {
      const fs::path file = dir / "result.json";
      if (!fs::exists(file))
        throw std::invalid_argument(dir.string() + ": no result.json (expected the output folder of `calbench run NAME`)");
      const json r = json::parse(io::read_file(file));
      const std::string test = r.value("test", dir.filename().string());
      const std::string unit = r.value("unit", "");
      const double mean = r.contains("mean") && r["mean"].is_number() ? r["mean"].get<double>() : nan;
      const double sd = r.contains("sd") && r["sd"].is_number() ? r["sd"].get<double>() : nan;
      const double input = r.contains("input") && r["input"].is_number() ? r["input"].get<double>() : nan;
      Reality reality;
      if (const auto it = measured.find(test); it != measured.end()) reality = read_reality(it->second, in.paper_data);
      rows.push_back({text(test), text(r.value("quantity", "") + " " + r.value("symbol", "")), text(unit),
                      ours(plus_minus(mean, sd)), std::to_string(r.value("n", 0)), number(input, 4),
                      std::isfinite(input) ? diff(mean - input) : td("—", "diff"),
                      real(reality.known ? plus_minus(reality.mean, reality.sd) : "—"),
                      reality.known ? diff(mean - reality.mean) : td("—", "diff"),
                      text(r.value("quick", false) ? "quick" : "default"), fixed(r.value("wall_seconds", nan), 1)});
      for (const auto& a : r.value("artefacts", json::array()))
        if (a.is_string() && fs::path(a.get<std::string>()).extension() == ".png")
          images.emplace_back(test, dir / a.get<std::string>());
    }
    body << table("Each test's measured quantity beside its contact-level input and the physical measurement",
                  {"test", "quantity", "unit", "calbench mean ± sd", "n", "input", "difference to input", "reality",
                   "difference to reality", "fidelity", "wall [s]"},
                  rows);
    note("The input is the value the simulation was given; a test that gives it back is consistent. Reality is the "
         "paper's measurement on real stalks (Table 1, section 2.3).");
    for (const auto& [test, image] : images)
      if (fs::exists(image)) embed(image, test + ": " + image.filename().string());
  }

  // ---- the sim-to-real gap (issue 8) ----------------------------------------------------------

  /// A number of a JSON object, or NaN (missing key, null, or not a number).
  static double num(const json& j, const char* key) {
    return j.is_object() && j.contains(key) && j[key].is_number() ? j[key].get<double>() : nan;
  }
  static std::string str(const json& j, const char* key) {
    return j.is_object() && j.contains(key) && j[key].is_string() ? j[key].get<std::string>() : std::string();
  }
  /// A gap total: a chi2 number, or an object {chi2, rms_z, n, se}.
  static std::string total_text(const json& t) {
    if (t.is_number()) return number(t.get<double>(), 4);
    if (!t.is_object()) return "—";
    std::string s = "χ² " + number(num(t, "chi2"), 4);
    if (std::isfinite(num(t, "se"))) s += " ± " + number(num(t, "se"), 2);
    if (std::isfinite(num(t, "n"))) s += " over " + std::to_string(static_cast<int>(num(t, "n"))) + " observables";
    if (std::isfinite(num(t, "rms_z"))) s += ", rms z " + number(num(t, "rms_z"), 3);
    return s;
  }

  /// The gap section, from the JSON of `calbench gap diagnose --json` (bench/gap/where.hpp, and the
  /// ranking of bench/gap/diagnose.hpp when the file has one); keys it lacks are left out, not faked.
  void gap_section() {
    section("gap", "Sim-to-real gap");
    const fs::path file = gap_file();
    const std::string make =
        "`calbench gap diagnose MEASUREMENTS --results LAB_DIR --campaign " + folder.dir.string() + " --json > " +
        (folder.dir / gap_diagnosis_file).string() + "` (MEASUREMENTS: a measurement file, or `paper` for the "
        "paper's own; `calbench reproduce` writes it in its gap stage)";
    if (!fs::exists(file)) {
      missing("No gap diagnosis: " + file.string() + " does not exist. Make one with " + make + ".");
      return;
    }
    json g;
    try {
      g = json::parse(io::read_file(file));
    } catch (const json::exception& e) {
      missing("The gap diagnosis " + file.string() + " is not JSON (" + e.what() + "); make it again with " + make + ".");
      return;
    }
    if (!g.is_object() || !g.contains("where") || !g["where"].is_array()) {
      missing("The gap diagnosis " + file.string() + " has no \"where\" list; make it again with " + make + ".");
      return;
    }
    const double cutoff = std::isfinite(num(g, "cutoff")) ? num(g, "cutoff") : 3.0;
    body << "<p>The measurements (reality) against calbench's simulations of the same tests, read from <code>"
         << escape(file.string()) << "</code>" << (str(g, "measurements").empty() ? "" : " (measurements: <code>" + escape(str(g, "measurements")) + "</code>)")
         << ". Per observable the standardised residual z = (measured − simulated) / √(se_measured² + "
            "se_simulated²); per test the implausibility I = max |z| over the observables whose measurement has an "
            "sd (history matching; implausible above " << number(cutoff, 3) << ", Pukelsheim's three-sigma rule). "
            "A measurement without an sd gives only a bound on |z| (marked *) and is not counted.</p>\n";

    // The verdict first, stated plainly.
    std::vector<std::string> implausible;
    int determined = 0;
    for (const auto& t : g["where"]) {
      if (std::isfinite(num(t, "implausibility"))) ++determined;
      if (t.value("implausible", false))
        implausible.push_back(str(t, "test") + " (worst: " + str(t, "worst") + ", I = " + fixed(num(t, "implausibility"), 2) + ")");
    }
    std::string verdict = str(g, "verdict");
    std::string derived;
    if (!implausible.empty()) {
      derived = "A significant gap: implausible at I > " + number(cutoff, 3) + " in";
      for (std::size_t i = 0; i < implausible.size(); ++i) derived += (i ? ", " : " ") + implausible[i];
      derived += ".";
    } else if (determined > 0) {
      derived = "No significant gap: no test's implausibility exceeds " + number(cutoff, 3) + " (" +
                std::to_string(determined) + " tests with a counted observable).";
    } else {
      derived = "Undetermined: no measured observable with an sd has a simulated twin, so no test's implausibility "
                "could be computed.";
    }
    body << "<p><strong>Verdict: " << escape(verdict.empty() ? derived : verdict) << "</strong>";
    if (!verdict.empty()) body << " " << escape(derived);
    body << "</p>\n";

    // Where: per test, then per observable.
    std::vector<std::vector<std::string>> trows;
    for (const auto& t : g["where"]) {
      const double imp = num(t, "implausibility");
      const std::string status = !std::isfinite(imp) ? "undetermined (no measured sd)"
                                 : t.value("implausible", false) ? "IMPLAUSIBLE" : "consistent";
      trows.push_back({text(str(t, "test")), ours(fixed(imp, 2)),
                       t.value("implausible", false) ? td(escape(status), "text bad") : text(status), text(str(t, "worst"))});
    }
    body << table("Where: the implausibility of each test (max |z| over its counted observables)",
                  {"test", "implausibility I", "", "worst observable"}, trows);
    std::vector<std::vector<std::string>> rows;
    struct Point {
      std::string label;
      double z;
      bool counted;
    };
    std::vector<Point> points;
    for (const auto& t : g["where"])
      for (const auto& r : t.value("residuals", json::array())) {
        const double m = num(r, "measured"), sim = num(r, "simulated"), z = num(r, "z");
        const bool counted = r.value("counted", false);
        const auto pm = [](double v, double se) { return std::isfinite(se) ? number(v, 4) + " ± " + number(se, 2) : number(v, 4); };
        rows.push_back({text(str(t, "test")), text(str(r, "observable")), text(str(r, "unit")),
                        real(pm(m, num(r, "measured_standard_error"))), ours(pm(sim, num(r, "simulated_standard_error"))),
                        std::isfinite(m) && std::isfinite(sim) ? diff(sim - m) : td("—", "diff"),
                        std::isfinite(z) ? td(fixed(z, 2, true) + (counted ? "" : "*"),
                                              counted && std::abs(z) > cutoff ? "bad" : "")
                                         : "—",
                        text(str(r, "note"))});
        if (std::isfinite(z)) points.push_back({str(t, "test") + "." + str(r, "observable"), z, counted});
      }
    body << table("Residuals: each measured observable beside its simulated twin (± standard errors); difference "
                  "= calbench − reality; z = (measured − simulated) / se",
                  {"test", "observable", "unit", "measured (reality)", "simulated (calbench)", "difference", "z", "note"},
                  rows);
    if (points.empty()) {
      missing("No standardised residual to plot: no observable has an uncertainty on either side.");
    } else {
      std::ostringstream counted, bound, tics;
      double zmax = cutoff + 1;
      for (std::size_t i = 0; i < points.size(); ++i) {
        std::string label = points[i].label;
        label.erase(std::remove_if(label.begin(), label.end(), [](char c) { return c == '"' || c == '\\'; }), label.end());
        (points[i].counted ? counted : bound) << points[i].z << ' ' << i + 1 << '\n';
        tics << (i ? ", " : "") << '"' << label << "\" " << i + 1;
        zmax = std::max(zmax, std::abs(points[i].z) * 1.1);
      }
      // gnuplot warns on an empty data file: each series is plotted only if it has points.
      std::vector<std::string> series;
      if (!counted.str().empty()) {
        figures.write_artefact("gap_z_counted.dat", "# z, row\n" + counted.str());
        series.push_back("'gap_z_counted.dat' using 1:2 with points pt 7 ps 1.6 lc rgb '#1f5fbf' title 'z (counted)'");
      }
      if (!bound.str().empty()) {
        figures.write_artefact("gap_z_bound.dat", "# z (measurement without sd: a bound, not counted), row\n" + bound.str());
        series.push_back("'gap_z_bound.dat' using 1:2 with points pt 6 ps 1.6 lc rgb '#888888' title '|z| bound (no measured sd)'");
      }
      std::string plot_command = "plot ";
      for (std::size_t i = 0; i < series.size(); ++i) plot_command += (i ? ", " : "") + series[i];
      const std::string c = number(cutoff, 3);
      plot("gap_residuals.png",
           "set xlabel 'standardised residual z = (measured - simulated) / se'\nset ytics (" + tics.str() +
               ")\nset yrange [0.5:" + std::to_string(points.size()) + ".5] reverse\nset xrange [" + number(-zmax, 3) +
               ":" + number(zmax, 3) + "]\nset grid xtics\nset key top left box opaque\n"
               "set title 'Sim-to-real gap: standardised residuals'\n"
               "set object 1 rect from -" + c + ", graph 0 to " + c + ", graph 1 fc rgb '#eaf7ea' fs solid 0.6 noborder behind\n" +
               plot_command,
           "Standardised residuals per observable; the shaded band is |z| ≤ " + c +
               ". Hollow points: the measurement has no sd, so |z| is only an upper bound.");
    }
    // The model's parameters against their independent measurements (bench/gap/consistency.hpp).
    if (g.contains("consistency") && g["consistency"].is_array() && !g["consistency"].empty()) {
      std::vector<std::vector<std::string>> crows;
      for (const auto& c : g["consistency"]) {
        const std::string by = str(c, "test").empty() ? "—" : str(c, "test") + "." + str(c, "observable");
        const std::string v = str(c, "verdict");
        crows.push_back({text(str(c, "parameter")), text(str(c, "role")), ours(number(num(c, "value"), 4)), text(by),
                         std::isfinite(num(c, "measured")) ? real(number(num(c, "measured"), 4)) : td("—", ""),
                         std::isfinite(num(c, "returned")) ? ours(number(num(c, "returned"), 4)) : td("—", ""),
                         v.rfind("inconsistent", 0) == 0 ? td(escape(v), "text bad") : text(v)});
      }
      body << table("Parameters: what the model uses against what was measured independently (calibrated: the "
                    "campaign's optimum; set: a config value, checked by the round trip through the measuring test's "
                    "virtual twin; reduced: changed on purpose)",
                    {"parameter", "role", "value used", "measured by", "measured (reality)", "virtual test returns",
                     "verdict"},
                    crows);
    }
    const auto miss = g.value("missing", json::array());
    if (!miss.empty()) {
      body << "<h3>Measured but not compared</h3>\n<ul class=\"note\">\n";
      for (const auto& m : miss) body << "<li>" << escape(m.is_string() ? m.get<std::string>() : m.dump()) << "</li>\n";
      body << "</ul>\n";
    }

    // Which effect, and how far: only when the file has the ranking.
    if (g.contains("gap_before")) body << "<p>Gap before any effect: " << escape(total_text(g["gap_before"])) << ".</p>\n";
    if (!g.contains("ranking") || !g["ranking"].is_array()) {
      note("Which effect explains the gap, and how far adding it closes it: not in this diagnosis file (it has no "
           "\"ranking\"; bench/gap/diagnose.hpp writes one).");
      return;
    }
    if (g["ranking"].empty()) {
      note("The ranking is empty: no candidate effect was assessed.");
      return;
    }
    std::vector<std::vector<std::string>> rk;
    int rank = 0;
    for (const auto& r : g["ranking"]) {
      std::string value = r.contains("value") ? (r["value"].is_string() ? r["value"].get<std::string>()
                                                 : r["value"].is_number() ? number(r["value"].get<double>(), 4)
                                                                          : "—")
                                              : "—";
      if (!str(r, "unit").empty() && r.contains("value") && r["value"].is_number()) value += " " + str(r, "unit");
      std::string verdict_cell = r.value("significant", false) ? "significant" : r.value("explains", false) ? "explains (not significant)" : "";
      if (r.value("confirmed", false)) verdict_cell += std::string(verdict_cell.empty() ? "" : "; ") + "confirmed by a run";
      std::string shifts;
      for (const auto& o : r.value("observables", json::array())) {
        const double zb = num(o, "z_before"), za = num(o, "z_after");
        if (std::isfinite(zb) && std::isfinite(za) && std::abs(za - zb) < 0.005) continue;
        shifts += (shifts.empty() ? "" : "; ") + str(o, "test") + "." + str(o, "observable") + " " + fixed(zb, 2, true) +
                  " → " + fixed(za, 2, true);
      }
      rk.push_back({std::to_string(++rank), text(str(r, "effect")), text(str(r, "stage")), text(str(r, "parameter")),
                    ours(escape(value)), ours(fixed(num(r, "score"), 1)),
                    r.contains("gap_before") ? ours(escape(total_text(r["gap_before"]))) : "—",
                    r.contains("gap_after") ? ours(escape(total_text(r["gap_after"])) +
                                                   (std::isfinite(num(r, "gap_after_se")) ? " ± " + number(num(r, "gap_after_se"), 2) : ""))
                                            : "—",
                    r.contains("gap_after_predicted") ? ours(escape(total_text(r["gap_after_predicted"]))) : "—",
                    text(verdict_cell), text(shifts.empty() ? str(r, "note") : shifts)});
    }
    body << table("Which effect: candidate effects ranked by score (ΔAIC = χ²before − χ²after − 2 for one extra "
                  "parameter; explains above 0, significant above " +
                      number(std::isfinite(num(g, "significant_score")) ? num(g, "significant_score") : 10.0, 3) +
                      "), each re-calibrated with its parameter free",
                  {"rank", "effect", "stage", "parameter", "value", "score", "χ² before", "χ² after (± se)",
                   "χ² after, predicted", "", "z before → after"},
                  rk);
  }

  fs::path gap_file() const { return in.gap.empty() ? folder.dir / gap_diagnosis_file : in.gap; }

  std::string document() const {
    std::ostringstream d;
    const std::string title = in.title.empty() ? "Calibration report: " + campaign().name : in.title;
    d << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
      << "<meta http-equiv=\"Content-Security-Policy\" content=\"" << content_security_policy << "\">\n"
      << "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>" << escape(title)
      << "</title>\n<style>" << style << "</style>\n</head>\n<body>\n<h1>" << escape(title) << "</h1>\n<nav><p>";
    for (std::size_t i = 0; i < toc.size(); ++i)
      d << (i ? " · " : "") << "<a href=\"#" << toc[i].first << "\">" << escape(toc[i].second) << "</a>";
    d << "</p></nav>\n" << body.str() << "</body>\n</html>\n";
    return d.str();
  }
};

bool same_factors(const cp::Campaign& c, const paper::PaperData& p) {
  if (c.factors.size() != p.factors.size()) return false;
  for (std::size_t i = 0; i < c.factors.size(); ++i)
    if (std::abs(c.factors[i].low - p.factors[i].low) > 1e-9 || std::abs(c.factors[i].high - p.factors[i].high) > 1e-9)
      return false;
  return true;
}

}  // namespace

ReportOutcome write_report(const ReportInputs& in) {
  if (!cp::is_campaign_folder(in.campaign_dir))
    throw std::invalid_argument(in.campaign_dir.string() + ": not a campaign folder (no campaign.sqlite); make one "
                                "with `calbench campaign run`");
  Writer w(in, cp::open_campaign_folder(in.campaign_dir));
  w.out.html = in.html.empty() ? w.folder.dir / "report.html" : in.html;
  w.out.figures = w.out.html.parent_path() / (w.out.html.stem().string() + "_figures");
  fs::create_directories(w.out.figures);
  w.figures.out = w.out.figures;
  w.paper = paper::load_paper_data(in.paper_data);
  w.out.paper_comparable = same_factors(w.campaign(), w.paper);
  if (w.out.paper_comparable) w.paper_stats = reproduce::paper_statistics(w.paper, in.paper_data);
  w.design = w.folder.db.runs("design");
  w.verification = w.folder.db.runs("verification");
  try {
    w.ca = cp::analyze_campaign(w.folder);
    w.out.analysed = true;
  } catch (const std::invalid_argument& e) {
    w.analysis_error = e.what();
  }
  w.match_table3();

  w.header();
  w.inputs_section();
  w.levels_section();
  w.design_section();
  w.anova_section();
  w.equations_section();
  w.residuals_section();
  w.single_factor_section();
  w.interactions_section();
  w.imaging_section();
  w.optimum_section();
  w.lab_section();
  w.gap_section();

  const std::string html = w.document();
  if (w.out.html.has_parent_path()) fs::create_directories(w.out.html.parent_path());
  io::write_file_atomically(w.out.html, html);
  w.out.bytes = html.size();

  if (in.pdf) {
    const auto chromium = find_chromium();
    if (!chromium) {
      w.out.pdf_skipped = "no headless browser found (chromium, chromium-browser or google-chrome on PATH; Debian "
                          "package `chromium`)";
    } else {
      try {
        print_to_pdf(*chromium, w.out.html, *in.pdf);
        w.out.pdf = *in.pdf;
      } catch (const std::runtime_error& e) {
        w.out.pdf_skipped = e.what();
      }
    }
    if (!w.out.pdf && in.pdf_required)
      throw std::invalid_argument("--pdf " + in.pdf->string() + ": " + w.out.pdf_skipped + " (the HTML report is " +
                                  w.out.html.string() + ")");
  }
  return w.out;
}

}  // namespace calbench::report
