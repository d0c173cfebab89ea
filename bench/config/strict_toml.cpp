#include "bench/config/strict_toml.hpp"

#include <algorithm>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <toml++/toml.h>

namespace calbench::config {

struct Document::Impl {
  toml::table root;
  std::string source;
  std::set<std::string> read;   ///< full dotted paths of keys that were present and read
  std::set<std::string> asked;  ///< full dotted paths of keys the program asked for, present or not
  std::set<std::string> ignored;  ///< keys (and whole sub-tables) the program chose not to read
};

namespace {
const toml::table& as_table(const void* p) { return *static_cast<const toml::table*>(p); }

std::string type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a number";
    case toml::node_type::boolean: return "a boolean";
    case toml::node_type::table: return "a table";
    case toml::node_type::array: return "an array";
    default: return "a date or time";
  }
}

std::string show(const toml::node& n) {
  std::ostringstream os;
  if (n.is_table())
    os << "a table";
  else if (n.is_array())
    os << "an array";
  else
    n.visit([&](auto&& v) { os << v; });
  return os.str();
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}
std::string toml_quoted(const std::string& text) {
  std::ostringstream os;
  os << toml::value<std::string>(text);
  return os.str();
}
}  // namespace

std::optional<std::string> did_you_mean(const std::string& word, const std::vector<std::string>& candidates) {
  std::optional<std::string> best;
  std::size_t best_d = word.size() / 3 + 2;
  for (const auto& c : candidates) {
    const auto d = edit_distance(word, c);
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  return best;
}

Document Document::parse(const std::string& text, const std::string& source) {
  Document d;
  d.impl = std::make_shared<Impl>();
  d.impl->source = source;
  try {
    d.impl->root = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    throw std::invalid_argument(source + ":" + std::to_string(e.source().begin.line) +
                                ": not valid TOML: " + std::string(e.description()));
  }
  return d;
}

Document Document::parse_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument("cannot read '" + path + "': no such file or not readable");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse(ss.str(), path);
}

Table Document::root() const { return Table(impl, &impl->root, ""); }

namespace {
// Moves (not copies) the nodes over: a toml++ copy forgets where the node was read.
void merge_into(toml::table& into, toml::table& over) {
  for (auto&& [key, value] : over) {
    auto* mine = into.get(key);
    if (mine && mine->is_table() && value.is_table())
      merge_into(*mine->as_table(), *value.as_table());
    else
      into.insert_or_assign(key, std::move(value));
  }
}
}  // namespace

void Document::overlay(const Document& over) { merge_into(impl->root, over.impl->root); }

void Document::take_section(const std::string& key, bool apply) {
  auto* node = impl->root.get(key);
  if (!node) return;
  if (!node->is_table())
    throw std::invalid_argument(impl->source + ":" + std::to_string(node->source().begin.line) + ": '" + key +
                                "' must be a table of overrides");
  toml::table section = std::move(*node->as_table());
  impl->root.erase(key);
  if (apply) merge_into(impl->root, section);
}

void Document::set(const std::string& assignment) {
  const auto eq = assignment.find('=');
  const std::string source = "--set '" + assignment + "'";
  if (eq == std::string::npos || eq == 0)
    throw std::invalid_argument(source + ": expected key=value, e.g. --set contact.restitution=0.45");
  const std::string key = assignment.substr(0, eq), value = assignment.substr(eq + 1);
  std::vector<std::string> parts;
  for (std::size_t start = 0;;) {
    const auto dot = key.find('.', start);
    parts.push_back(key.substr(start, dot - start));
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  for (const auto& part : parts)
    if (part.empty() || part.find_first_of(" \t\"'") != std::string::npos)
      throw std::invalid_argument(source + ": key '" + key + "' is not a dotted name like a.b.c");
  toml::table parsed;
  try {
    parsed = toml::parse("v = " + value, source);
  } catch (const toml::parse_error&) {
    parsed = toml::parse("v = " + toml_quoted(value), source);  // a bare word: a string
  }
  toml::table* table = &impl->root;
  for (std::size_t k = 0; k + 1 < parts.size(); ++k) {
    auto* next = table->get(parts[k]);
    if (!next) next = &table->insert_or_assign(parts[k], toml::table{}).first->second;
    if (!next->is_table())
      throw std::invalid_argument(source + ": '" + parts[k] + "' is a value, not a table, so it has no key '" +
                                  parts[k + 1] + "'");
    table = next->as_table();
  }
  table->insert_or_assign(parts.back(), std::move(*parsed.get("v")));
}
const std::string& Document::source() const { return impl->source; }

Table::Table(std::shared_ptr<Document::Impl> doc, const void* table, std::string path)
    : doc_(std::move(doc)), table_(table), path_(std::move(path)) {}

std::string Table::full(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

const void* Table::node(const std::string& key) const {
  doc_->asked.insert(full(key));
  const toml::node* n = as_table(table_).get(key);
  if (n) doc_->read.insert(full(key));
  return n;
}

std::string Table::where(const std::string& key) const {
  const toml::node* n = key.empty() ? static_cast<const toml::node*>(&as_table(table_)) : as_table(table_).get(key);
  if (!n) n = &as_table(table_);  // a missing key: point at the table it belongs in
  const auto line = n ? n->source().begin.line : 0u;
  // A value layered in from another file (overlay, --set) names its own source.
  std::string out = n && n->source().path ? *n->source().path : doc_->source;
  if (line) {
    out += ':';
    out += std::to_string(line);
  }
  return out;
}

void Table::fail(const std::string& key, const std::string& expected) const {
  const toml::node* n = as_table(table_).get(key);
  std::string got = n ? ", got " + type_name(*n) + " " + show(*n) : " (missing)";
  if (!n) {
    const auto hint = did_you_mean(key, keys());
    if (hint) got += "; did you mean '" + *hint + "'?";
  }
  throw std::invalid_argument(where(key) + ": key '" + full(key) + "': expected " + expected + got);
}

bool Table::contains(const std::string& key) const {
  doc_->asked.insert(full(key));
  return as_table(table_).contains(key);
}

double Table::number(const std::string& key) const {
  const auto* n = static_cast<const toml::node*>(node(key));
  if (!n || !(n->is_floating_point() || n->is_integer())) fail(key, "a number");
  return n->value<double>().value();
}

double Table::number(const std::string& key, double fallback) const {
  return contains(key) ? number(key) : fallback;
}

double Table::number_in(const std::string& key, double low, double high) const {
  const double v = number(key);
  if (!(v >= low && v <= high)) {
    std::ostringstream os;
    os << "a number in [" << low << ", " << high << "]";
    fail(key, os.str());
  }
  return v;
}

double Table::number_in(const std::string& key, double low, double high, double fallback) const {
  return contains(key) ? number_in(key, low, high) : fallback;
}

long long Table::integer(const std::string& key) const {
  const auto* n = static_cast<const toml::node*>(node(key));
  if (!n || !n->is_integer()) fail(key, "an integer");
  return n->value<long long>().value();
}

long long Table::integer(const std::string& key, long long fallback) const {
  return contains(key) ? integer(key) : fallback;
}

bool Table::boolean(const std::string& key, bool fallback) const {
  if (!contains(key)) return fallback;
  const auto* n = static_cast<const toml::node*>(node(key));
  if (!n->is_boolean()) fail(key, "true or false");
  return n->value<bool>().value();
}

std::string Table::string(const std::string& key) const {
  const auto* n = static_cast<const toml::node*>(node(key));
  if (!n || !n->is_string()) fail(key, "a string");
  return n->value<std::string>().value();
}

std::string Table::string(const std::string& key, const std::string& fallback) const {
  return contains(key) ? string(key) : fallback;
}

std::string Table::choice(const std::string& key, const std::vector<std::string>& choices,
                          const std::string& fallback) const {
  const std::string v = string(key, fallback);
  if (std::find(choices.begin(), choices.end(), v) == choices.end()) {
    std::string list;
    for (const auto& c : choices) list += (list.empty() ? "" : ", ") + c;
    std::string hint;
    if (auto h = did_you_mean(v, choices)) hint = "; did you mean '" + *h + "'?";
    throw std::invalid_argument(where(key) + ": key '" + full(key) + "': '" + v + "' is not one of " + list + hint);
  }
  return v;
}

std::vector<double> Table::numbers(const std::string& key) const {
  const auto* n = static_cast<const toml::node*>(node(key));
  if (!n || !n->is_array()) fail(key, "an array of numbers");
  std::vector<double> out;
  for (const auto& e : *n->as_array()) {
    if (!(e.is_floating_point() || e.is_integer())) fail(key, "an array of numbers");
    out.push_back(e.value<double>().value());
  }
  return out;
}

std::vector<std::string> Table::strings(const std::string& key) const {
  const auto* n = static_cast<const toml::node*>(node(key));
  if (!n || !n->is_array()) fail(key, "an array of strings");
  std::vector<std::string> out;
  for (const auto& e : *n->as_array()) {
    if (!e.is_string()) fail(key, "an array of strings");
    out.push_back(e.value<std::string>().value());
  }
  return out;
}

Table Table::table(const std::string& key) const {
  const auto* n = static_cast<const toml::node*>(node(key));
  if (!n || !n->is_table()) fail(key, "a table");
  return Table(doc_, n->as_table(), full(key));
}

std::optional<Table> Table::optional_table(const std::string& key) const {
  if (!contains(key)) return std::nullopt;
  return table(key);
}

std::vector<Table> Table::tables(const std::string& key) const {
  const auto* n = static_cast<const toml::node*>(node(key));
  if (!n || !n->is_array_of_tables()) fail(key, "an array of tables ([[" + full(key) + "]])");
  std::vector<Table> out;
  std::size_t i = 0;
  for (const auto& e : *n->as_array()) out.emplace_back(doc_, e.as_table(), full(key) + "[" + std::to_string(i++) + "]");
  return out;
}

std::vector<std::string> Table::keys() const {
  std::vector<std::string> out;
  for (const auto& [k, v] : as_table(table_)) out.emplace_back(k.str());
  return out;
}

void Table::ignore(const std::string& key) const {
  doc_->read.insert(full(key));
  doc_->ignored.insert(full(key));
}

void Table::finish() const {
  std::vector<std::string> known;
  const std::string prefix = path_.empty() ? "" : path_ + ".";
  for (const auto& a : doc_->asked)
    if (a.compare(0, prefix.size(), prefix) == 0 && a.find('.', prefix.size()) == std::string::npos)
      known.push_back(a.substr(prefix.size()));
  for (const auto& k : keys()) {
    if (doc_->read.count(full(k))) continue;
    std::string hint;
    if (auto h = did_you_mean(k, known)) hint = "; did you mean '" + *h + "'?";
    throw std::invalid_argument(where(k) + ": unknown key '" + full(k) + "'" + hint);
  }
}

void Table::finish_all() const {
  finish();
  for (const auto& [k, v] : as_table(table_)) {
    const std::string key(k.str());
    if (doc_->ignored.count(full(key))) continue;
    if (v.is_table())
      Table(doc_, v.as_table(), full(key)).finish_all();
    else if (v.is_array_of_tables()) {
      std::size_t i = 0;
      for (const auto& e : *v.as_array())
        Table(doc_, e.as_table(), full(key) + "[" + std::to_string(i++) + "]").finish_all();
    }
  }
}

}  // namespace calbench::config
