#include "bench/campaign/campaign.hpp"

#include <cctype>
#include <stdexcept>

#include "bench/config/strict_toml.hpp"
#include "bench/io/files.hpp"
#include "calibration/design/box_behnken.hpp"
#include "calibration/design/central_composite.hpp"
#include "calibration/design/factorial.hpp"
#include "calibration/design/plackett_burman.hpp"

namespace calbench::campaign {
namespace {

// Symbols become SQL column names and model term names, so they must be plain identifiers.
bool is_identifier(const std::string& s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) return false;
  return true;
}

int positive_int(const config::Table& t, const std::string& key, long long low, long long high, long long fallback) {
  const long long v = t.integer(key, fallback);
  if (v < low || v > high)
    throw std::invalid_argument(t.where(key) + ": key '" + (t.path().empty() ? "" : t.path() + ".") + key +
                                "': expected an integer in [" + std::to_string(low) + ", " + std::to_string(high) +
                                "], got " + std::to_string(v));
  return static_cast<int>(v);
}

}  // namespace

std::vector<calibration::Factor> Campaign::coding() const {
  std::vector<calibration::Factor> out;
  for (const auto& f : factors) out.push_back({f.symbol, f.low, f.high});
  return out;
}

Campaign parse_campaign(const std::string& text, const std::string& source, const std::filesystem::path& base) {
  auto doc = config::Document::parse(text, source);
  const config::Table root = doc.root();
  Campaign c;
  c.source = source;

  const auto camp = root.table("campaign");
  c.name = camp.string("name");
  c.test = camp.string("test");
  c.response = camp.string("response", c.response);
  c.response_name = camp.string("response_name", c.response_name);
  if (!is_identifier(c.response_name))
    throw std::invalid_argument(camp.where("response_name") + ": key 'campaign.response_name': expected letters, digits "
                                "and '_' (it names a column), got '" + c.response_name + "'");
  const std::string config_file = camp.string("config", "");
  if (!config_file.empty()) c.config_file = std::filesystem::absolute(base / config_file).string();
  if (camp.contains("sets")) c.sets = camp.strings("sets");
  for (const auto& s : c.sets)
    if (s.find('=') == std::string::npos)
      throw std::invalid_argument(camp.where("sets") + ": key 'campaign.sets': expected \"key=value\" items, got '" +
                                  s + "'");
  c.quick = camp.boolean("quick", false);
  c.threads = positive_int(camp, "threads", 1, 256, 1);
  c.replicates = positive_int(camp, "replicates", 1, 1000, 1);
  c.seed = static_cast<std::uint64_t>(positive_int(camp, "seed", 0, 2000000000, 1));

  const auto design = root.table("design");
  c.design_kind = design.choice("kind", {"ccd", "bbd", "factorial", "pb"}, "ccd");
  if (c.design_kind == "ccd") {
    if (design.contains("alpha")) {
      // A rule name or a number: both spellings are accepted, as `rsm design --alpha`.
      try {
        c.alpha = design.string("alpha");
      } catch (const std::invalid_argument&) {
        c.alpha = std::to_string(design.number("alpha"));
      }
    }
    calibration::AlphaRule::parse(c.alpha);  // reject a bad rule now, naming it
  }
  c.center_points = positive_int(design, "center_points", 0, 1000, c.design_kind == "ccd" ? 6 : 0);
  if (c.design_kind == "factorial") c.levels = positive_int(design, "levels", 2, 10, 2);
  if (c.design_kind == "pb") c.pb_runs = positive_int(design, "runs", 0, 1000, 0);
  c.randomize_seed = static_cast<std::uint64_t>(positive_int(design, "randomize_seed", 0, 2000000000, 0));

  for (const auto& f : root.tables("factor")) {
    CampaignFactor cf;
    cf.symbol = f.string("symbol");
    if (!is_identifier(cf.symbol))
      throw std::invalid_argument(f.where("symbol") + ": key '" + f.path() +
                                  ".symbol': expected letters, digits and '_' (it names a column), got '" + cf.symbol + "'");
    for (const auto& other : c.factors)
      if (other.symbol == cf.symbol)
        throw std::invalid_argument(f.where("symbol") + ": factor symbol '" + cf.symbol + "' is given twice");
    cf.name = f.string("name", cf.symbol);
    cf.key = f.string("key");
    cf.low = f.number("low");
    cf.high = f.number("high");
    if (!(cf.low < cf.high))
      throw std::invalid_argument(f.where("high") + ": factor '" + cf.symbol + "': expected low < high, got low = " +
                                  std::to_string(cf.low) + ", high = " + std::to_string(cf.high));
    c.factors.push_back(cf);
  }
  if (c.factors.empty()) throw std::invalid_argument(source + ": expected at least one [[factor]]");

  if (auto a = root.optional_table("analysis")) {
    c.model_name = a->choice("model", {"linear", "2fi", "quadratic", "cubic"}, "quadratic");
    c.model = calibration::parse_model_order(c.model_name);
    c.reduce = a->boolean("reduce", false);
    c.alpha_out = a->number_in("alpha_out", 1e-6, 1.0, 0.10);
  }
  if (auto t = root.optional_table("target")) {
    c.target = t->number("value");
    if (t->contains("bounds")) {
      // An array of [low, high] pairs, one per factor in [[factor]] order.
      const auto flat = t->numbers("bounds");
      if (flat.size() != 2 * c.factors.size())
        throw std::invalid_argument(t->where("bounds") + ": key 'target.bounds': expected " +
                                    std::to_string(2 * c.factors.size()) +
                                    " numbers (low, high for each factor, in [[factor]] order), got " +
                                    std::to_string(flat.size()));
      for (std::size_t i = 0; i < c.factors.size(); ++i) {
        if (!(flat[2 * i] < flat[2 * i + 1]))
          throw std::invalid_argument(t->where("bounds") + ": key 'target.bounds': factor '" + c.factors[i].symbol +
                                      "': expected low < high");
        c.bounds.emplace_back(flat[2 * i], flat[2 * i + 1]);
      }
    }
    c.optimizer_starts = positive_int(*t, "starts", 1, 100000, 64);
    c.optimizer_seed = static_cast<std::uint64_t>(positive_int(*t, "seed", 0, 2000000000, 1));
  }
  if (auto v = root.optional_table("verification")) {
    c.verification_runs = positive_int(*v, "runs", 0, 1000, 5);
    c.verification_seed = static_cast<std::uint64_t>(positive_int(*v, "seed", 0, 2000000000, 100001));
  }
  root.finish_all();
  make_design(c);  // a design the factors cannot support (e.g. bbd with 2 factors) is an input error now
  return c;
}

Campaign read_campaign(const std::filesystem::path& file) {
  return parse_campaign(io::read_file(file), file.string(), file.parent_path());
}

calibration::Design make_design(const Campaign& c) {
  const auto factors = c.coding();
  calibration::Design d;
  if (c.design_kind == "ccd") {
    calibration::CentralCompositeOptions o;
    o.alpha = calibration::AlphaRule::parse(c.alpha);
    o.center_points = c.center_points;
    d = calibration::central_composite(factors, o);
  } else if (c.design_kind == "bbd") {
    d = calibration::box_behnken(factors, c.center_points);
  } else if (c.design_kind == "factorial") {
    d = calibration::full_factorial(factors, {c.levels}, c.center_points);
  } else {
    d = calibration::plackett_burman(factors, c.pb_runs, false, c.center_points);
  }
  if (c.randomize_seed != 0) calibration::randomize_run_order(d, c.randomize_seed);
  return d;
}

}  // namespace calbench::campaign
