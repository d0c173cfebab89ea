#include "bench/cli/rsm_model_options.hpp"

#include <sstream>
#include <vector>

#include "bench/cli/command.hpp"

namespace calbench::cli {

namespace cal = calbench::calibration;

namespace {
std::vector<std::string> split_names(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  for (std::string item; std::getline(ss, item, ',');)
    if (!item.empty()) out.push_back(item);
  if (out.empty()) throw InputError("--factors: empty; expected column names such as X1,X2,X3");
  return out;
}
}  // namespace

void add_model_options(CLI::App& cmd, ModelArgs& args) {
  cmd.add_option("FILE", args.file, "CSV with a header row ('#' lines are comments; `# factor` lines give the coding)")
      ->required();
  cmd.add_option("--response", args.response, "Column of the response")->required();
  cmd.add_option("--factors", args.factors,
                 "Factor columns, e.g. X1,X2,X3 (default: the file's `# factor` lines, else every column but the "
                 "response, run/std_order/run_order/point_type/block and RESPONSE_* columns)");
  auto* coded = cmd.add_flag("--coded", args.coded, "The factor columns hold coded values (the default without ranges)");
  auto* actual = cmd.add_option("--actual-ranges", args.actual_ranges,
                                "The factor columns hold actual values, coded with these ranges: \"X1=0.16:0.48,...\"");
  auto* ranges = cmd.add_option("--ranges", args.ranges,
                                "Actual ranges of coded columns (for the actual-units equation): \"X1=0.16:0.48,...\"");
  actual->excludes(coded);
  actual->excludes(ranges);
  cmd.add_option("--alpha-snap", args.alpha_snap,
                 "Replace coded values that print as this to 2 decimals (e.g. 1.68) by +-it exactly (e.g. 1.68179)")
      ->check(CLI::PositiveNumber);
  cmd.add_option("--model", args.model, "linear | 2fi | quadratic | cubic")
      ->capture_default_str()
      ->check(CLI::IsMember({"linear", "2fi", "quadratic", "cubic"}));
  cmd.add_option("--terms", args.terms, "Explicit term list instead of --model, e.g. \"X1,X2,X1X2,X1^2\"");
  cmd.add_flag("--reduce", args.reduce, "Backward elimination of terms with p > --alpha-out");
  cmd.add_option("--alpha-out", args.alpha_out, "p-value above which --reduce removes a term")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  cmd.add_flag("--no-hierarchy", args.no_hierarchy, "Let --reduce remove a term contained in a remaining one");
}

cal::AnalysisOptions analysis_options(const ModelArgs& a, const cal::DataTable& table) {
  cal::AnalysisOptions o;
  o.response = a.response;
  if (!a.factors.empty()) o.factor_columns = split_names(a.factors);
  o.order = cal::parse_model_order(a.model);
  o.terms = a.terms;
  o.reduce = a.reduce;
  o.alpha_out = a.alpha_out;
  o.hierarchical = !a.no_hierarchy;
  o.snap_alpha = a.alpha_snap;
  if (!a.actual_ranges.empty()) {
    o.ranges = cal::parse_factors(a.actual_ranges);
    o.coded_input = false;
  } else {
    if (!a.ranges.empty()) o.ranges = cal::parse_factors(a.ranges);
    o.coded_input = true;
    const auto file_coding = cal::coding_from_comments(table);
    if (a.coded && !file_coding.factors.empty() && !file_coding.columns_coded)
      throw InputError(table.source() + ": --coded, but the file's '# factor' lines say its columns are in actual units");
  }
  return o;
}

}  // namespace calbench::cli
