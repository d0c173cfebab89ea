#pragma once
// The campaign database: one SQLite file (campaign.sqlite in the campaign folder) that a user can
// query with any SQLite client, e.g.
//
//   sqlite3 campaign.sqlite "SELECT run_id, X1, X2, X3, response FROM runs WHERE status = 'done'"
//
// Tables:
//   campaign  one row: name, test, response, response_name, target, verification_runs, created,
//             calbench_version, campaign_toml (the campaign file as given), analysis_json (the
//             last `campaign analyze`, with the optimum that `campaign verify` runs at; null before).
//   factors   position, symbol, name, config_key, low, high (actual values at coded -1, +1).
//   runs      run_id, kind ('design' | 'verification'), point (design row in standard order, 0 for
//             verification), std_order, run_order, point_type, replicate, then per factor
//             "<symbol>_coded" and "<symbol>" (actual), seed, status ('pending' | 'running' |
//             'done' | 'failed'), attempts (how many times a child was started for it), response,
//             result_json, started, finished (ISO 8601 UTC), wall_seconds, artefacts (folder,
//             relative to the campaign folder), calbench_version, error.
//
// Every change is one transaction, so a runner killed at any moment leaves either the old or the
// new row, never half of one (SQLite's journal rolls an interrupted transaction back on the next
// open). The only module that includes sqlite3.h.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "bench/campaign/campaign.hpp"

namespace calbench::campaign {

struct RunRow {
  int run_id = 0;
  std::string kind = "design";
  int point = 0;
  int std_order = 0;
  int run_order = 0;
  std::string point_type;
  int replicate = 1;
  std::vector<double> coded, actual;  ///< one per factor
  std::uint64_t seed = 1;
  std::string status = "pending";
  int attempts = 0;
  std::optional<double> response;
  std::string result_json;
  std::string started, finished;
  double wall_seconds = 0;
  std::string artefacts;
  std::string version;
  std::string error;
};

struct StatusCounts {
  int pending = 0, running = 0, done = 0, failed = 0;
  int total() const { return pending + running + done + failed; }
};

class Database {
 public:
  /// Creates the file and its tables for `campaign` (whose file text is `campaign_toml`); throws
  /// std::invalid_argument if the file exists already.
  static Database create(const std::filesystem::path& file, const Campaign& campaign, const std::string& campaign_toml);
  /// Opens an existing campaign database; throws std::invalid_argument naming the file if there is none.
  static Database open(const std::filesystem::path& file);

  const std::filesystem::path& file() const { return file_; }
  std::string campaign_toml() const;
  std::optional<std::string> analysis_json() const;
  void set_analysis_json(const std::string& json);

  /// Adds runs (run_id assigned here, in order) in one transaction.
  void insert_runs(std::vector<RunRow> runs);
  /// 'running' rows left by a runner that was killed go back to 'pending'; returns how many.
  int reset_running();
  /// 'failed' rows go back to 'pending' (a retry); returns how many.
  int reset_failed();
  /// All runs of a kind (empty: every kind), by run order then run_id.
  std::vector<RunRow> runs(const std::string& kind = {}) const;
  StatusCounts counts(const std::string& kind = {}) const;
  void mark_running(int run_id, const std::string& started, const std::string& artefacts, const std::string& version);
  void mark_finished(int run_id, const std::string& status, std::optional<double> response,
                     const std::string& result_json, const std::string& finished, double wall_seconds,
                     const std::string& error);

  struct Impl;

 private:
  std::filesystem::path file_;
  std::vector<std::string> symbols_;
  std::shared_ptr<Impl> impl_;
  void load_symbols();
};

/// Now, as ISO 8601 UTC with milliseconds, e.g. "2026-12-15T04:13:02.123Z".
std::string utc_timestamp();

}  // namespace calbench::campaign
