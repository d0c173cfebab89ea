#pragma once
// Strict reading of TOML configs for people: every key read is recorded, and finish() rejects the
// keys nobody asked for, with the file line and a "did you mean" hint. Errors are
// std::invalid_argument with "FILE:LINE: key 'a.b': expected ..., got ...". The only module that
// includes toml++.
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace calbench::config {

class Table;

/// A parsed TOML document; `source` names it in errors (a path, or "embedded:cotton_stalk/paper.toml").
class Document {
 public:
  static Document parse(const std::string& text, const std::string& source);
  static Document parse_file(const std::string& path);
  Table root() const;
  const std::string& source() const;

  /// Layers `over` on top of this document: its values replace ours key by key, its tables merge
  /// into ours recursively. Errors about a replaced key then name the file and line it came from.
  /// `over`'s values are moved out: do not read it afterwards.
  void overlay(const Document& over);
  /// Sets one dotted key from a command-line `key=value` (`--set contact.restitution=0.45`): the
  /// value is read as TOML (number, boolean, array, quoted string), or else taken as a bare string.
  /// Missing tables on the path are created; unknown keys are caught later by finish_all().
  void set(const std::string& assignment);
  /// Removes the top-level table `key` (e.g. a config's [quick] section) and, when `apply`, first
  /// layers its contents over the root, so one file can say what a lower fidelity changes.
  void take_section(const std::string& key, bool apply);

  struct Impl;
  std::shared_ptr<Impl> impl;
};

/// A table of a Document. Cheap to copy; copies share the record of which keys were read.
class Table {
 public:
  bool contains(const std::string& key) const;
  double number(const std::string& key) const;
  double number(const std::string& key, double fallback) const;
  /// A number that must lie in [low, high]; the error names the range.
  double number_in(const std::string& key, double low, double high) const;
  double number_in(const std::string& key, double low, double high, double fallback) const;
  long long integer(const std::string& key) const;
  long long integer(const std::string& key, long long fallback) const;
  bool boolean(const std::string& key, bool fallback) const;
  std::string string(const std::string& key) const;
  std::string string(const std::string& key, const std::string& fallback) const;
  /// A string that must be one of `choices`.
  std::string choice(const std::string& key, const std::vector<std::string>& choices,
                     const std::string& fallback) const;
  std::vector<double> numbers(const std::string& key) const;
  std::vector<std::string> strings(const std::string& key) const;
  Table table(const std::string& key) const;
  std::optional<Table> optional_table(const std::string& key) const;
  std::vector<Table> tables(const std::string& key) const;  ///< an array of tables, [[key]]
  std::vector<std::string> keys() const;

  /// "FILE:LINE" of a key (or of the table itself with an empty key).
  std::string where(const std::string& key = {}) const;
  /// Dotted path of this table from the root, e.g. "contact.stalk_stalk".
  const std::string& path() const { return path_; }
  /// Throws for the first key of this table (not of sub-tables) that was never read.
  void finish() const;
  /// finish() on this table and, recursively, on every sub-table that was read.
  void finish_all() const;
  /// Marks a key as read without reading it (e.g. comments-like metadata the program ignores).
  void ignore(const std::string& key) const;

  struct Node;
  Table(std::shared_ptr<Document::Impl> doc, const void* table, std::string path);

 private:
  [[noreturn]] void fail(const std::string& key, const std::string& expected) const;
  const void* node(const std::string& key) const;  ///< toml::node*, or nullptr
  std::string full(const std::string& key) const;

  std::shared_ptr<Document::Impl> doc_;
  const void* table_;  ///< toml::table*
  std::string path_;
};

/// The closest of `candidates` to `word` by edit distance, if it is close enough to be a likely typo.
std::optional<std::string> did_you_mean(const std::string& word, const std::vector<std::string>& candidates);

}  // namespace calbench::config
