#include "bench/campaign/database.hpp"

#include <sqlite3.h>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <stdexcept>

#include "bench/version.hpp"

namespace calbench::campaign {

struct Database::Impl {
  sqlite3* db = nullptr;
  ~Impl() {
    if (db) sqlite3_close(db);
  }
};

namespace {

std::string quoted(const std::string& identifier) { return "\"" + identifier + "\""; }

class Statement {
 public:
  Statement(sqlite3* db, const std::string& sql) : db_(db) {
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt_, nullptr) != SQLITE_OK)
      throw std::runtime_error(std::string("SQLite: ") + sqlite3_errmsg(db) + " in: " + sql);
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  Statement& bind(int i, const std::string& v) {
    sqlite3_bind_text(stmt_, i, v.c_str(), -1, SQLITE_TRANSIENT);
    return *this;
  }
  Statement& bind(int i, double v) {
    sqlite3_bind_double(stmt_, i, v);
    return *this;
  }
  Statement& bind(int i, long long v) {
    sqlite3_bind_int64(stmt_, i, v);
    return *this;
  }
  Statement& bind(int i, int v) { return bind(i, static_cast<long long>(v)); }
  Statement& bind(int i, std::optional<double> v) {
    if (v)
      sqlite3_bind_double(stmt_, i, *v);
    else
      sqlite3_bind_null(stmt_, i);
    return *this;
  }
  Statement& bind_null(int i) {
    sqlite3_bind_null(stmt_, i);
    return *this;
  }
  /// True while there is a row.
  bool step() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    throw std::runtime_error(std::string("SQLite: ") + sqlite3_errmsg(db_));
  }
  void run() {
    step();
    sqlite3_reset(stmt_);
  }
  bool is_null(int c) const { return sqlite3_column_type(stmt_, c) == SQLITE_NULL; }
  std::string text(int c) const {
    const auto* p = sqlite3_column_text(stmt_, c);
    return p ? reinterpret_cast<const char*>(p) : "";
  }
  double real(int c) const { return sqlite3_column_double(stmt_, c); }
  long long integer(int c) const { return sqlite3_column_int64(stmt_, c); }

 private:
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
};

void exec(sqlite3* db, const std::string& sql) {
  char* message = nullptr;
  if (sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &message) != SQLITE_OK) {
    std::string m = message ? message : "unknown error";
    sqlite3_free(message);
    throw std::runtime_error("SQLite: " + m + " in: " + sql);
  }
}

/// BEGIN IMMEDIATE ... COMMIT, rolled back if the scope is left by an exception.
class Transaction {
 public:
  explicit Transaction(sqlite3* db) : db_(db) { exec(db_, "BEGIN IMMEDIATE"); }
  void commit() {
    exec(db_, "COMMIT");
    done_ = true;
  }
  ~Transaction() {
    if (!done_) sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
  }

 private:
  sqlite3* db_;
  bool done_ = false;
};

std::shared_ptr<Database::Impl> connect(const std::filesystem::path& file, int flags) {
  auto impl = std::make_shared<Database::Impl>();
  if (sqlite3_open_v2(file.c_str(), &impl->db, flags, nullptr) != SQLITE_OK)
    throw std::invalid_argument(file.string() + ": cannot open the campaign database: " +
                                (impl->db ? sqlite3_errmsg(impl->db) : "out of memory"));
  // WAL lets `campaign status` read while the runner writes; a reader waits rather than fails.
  sqlite3_busy_timeout(impl->db, 10000);
  exec(impl->db, "PRAGMA journal_mode = WAL");
  exec(impl->db, "PRAGMA foreign_keys = ON");
  return impl;
}

}  // namespace

std::string utc_timestamp() {
  const auto now = std::chrono::system_clock::now();
  const auto t = std::chrono::system_clock::to_time_t(now);
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000;
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[96];  // room for any int the compiler must assume, so -Wformat-truncation stays quiet
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900, tm.tm_mon + 1, tm.tm_mday,
                tm.tm_hour, tm.tm_min, tm.tm_sec, static_cast<int>(ms));
  return buf;
}

Database Database::create(const std::filesystem::path& file, const Campaign& c, const std::string& campaign_toml) {
  if (std::filesystem::exists(file))
    throw std::invalid_argument(file.string() + ": a campaign database exists already (resume it with `calbench "
                                "campaign run " + file.parent_path().string() + "`)");
  Database d;
  d.file_ = file;
  d.impl_ = connect(file, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
  sqlite3* db = d.impl_->db;
  Transaction tx(db);
  exec(db,
       "CREATE TABLE campaign (name TEXT NOT NULL, test TEXT NOT NULL, response TEXT NOT NULL, "
       "response_name TEXT NOT NULL, target REAL, verification_runs INTEGER NOT NULL, created TEXT NOT NULL, "
       "calbench_version TEXT NOT NULL, campaign_toml TEXT NOT NULL, analysis_json TEXT)");
  exec(db,
       "CREATE TABLE factors (position INTEGER PRIMARY KEY, symbol TEXT NOT NULL UNIQUE, name TEXT NOT NULL, "
       "config_key TEXT NOT NULL, low REAL NOT NULL, high REAL NOT NULL)");
  std::string columns;
  for (const auto& f : c.factors)
    columns += ", " + quoted(f.symbol + "_coded") + " REAL NOT NULL, " + quoted(f.symbol) + " REAL NOT NULL";
  exec(db,
       "CREATE TABLE runs (run_id INTEGER PRIMARY KEY, kind TEXT NOT NULL CHECK (kind IN ('design', "
       "'verification')), point INTEGER NOT NULL, std_order INTEGER NOT NULL, run_order INTEGER NOT NULL, "
       "point_type TEXT NOT NULL, replicate INTEGER NOT NULL" +
           columns +
           ", seed INTEGER NOT NULL, status TEXT NOT NULL CHECK (status IN ('pending', 'running', 'done', 'failed')), "
           "attempts INTEGER NOT NULL DEFAULT 0, response REAL, result_json TEXT, started TEXT, finished TEXT, "
           "wall_seconds REAL, artefacts TEXT, calbench_version TEXT, error TEXT)");
  Statement s(db,
              "INSERT INTO campaign (name, test, response, response_name, target, verification_runs, created, "
              "calbench_version, campaign_toml) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)");
  s.bind(1, c.name).bind(2, c.test).bind(3, c.response).bind(4, c.response_name).bind(5, c.target);
  s.bind(6, c.verification_runs).bind(7, utc_timestamp()).bind(8, std::string(calbench::version)).bind(9, campaign_toml);
  s.run();
  Statement f(db, "INSERT INTO factors (position, symbol, name, config_key, low, high) VALUES (?, ?, ?, ?, ?, ?)");
  for (std::size_t i = 0; i < c.factors.size(); ++i) {
    const auto& cf = c.factors[i];
    f.bind(1, static_cast<int>(i + 1)).bind(2, cf.symbol).bind(3, cf.name).bind(4, cf.key).bind(5, cf.low).bind(6, cf.high);
    f.run();
  }
  tx.commit();
  d.load_symbols();
  return d;
}

Database Database::open(const std::filesystem::path& file) {
  if (!std::filesystem::exists(file))
    throw std::invalid_argument(file.string() + ": no campaign database here (start one with `calbench campaign run "
                                "CAMPAIGN.toml --out DIR`)");
  Database d;
  d.file_ = file;
  d.impl_ = connect(file, SQLITE_OPEN_READWRITE);
  d.load_symbols();
  return d;
}

void Database::load_symbols() {
  symbols_.clear();
  Statement s(impl_->db, "SELECT symbol FROM factors ORDER BY position");
  while (s.step()) symbols_.push_back(s.text(0));
}

std::string Database::campaign_toml() const {
  Statement s(impl_->db, "SELECT campaign_toml FROM campaign");
  if (!s.step()) throw std::invalid_argument(file_.string() + ": the campaign table is empty");
  return s.text(0);
}

std::optional<std::string> Database::analysis_json() const {
  Statement s(impl_->db, "SELECT analysis_json FROM campaign");
  if (!s.step() || s.is_null(0)) return std::nullopt;
  return s.text(0);
}

void Database::set_analysis_json(const std::string& json) {
  Transaction tx(impl_->db);
  Statement(impl_->db, "UPDATE campaign SET analysis_json = ?").bind(1, json).run();
  tx.commit();
}

void Database::insert_runs(std::vector<RunRow> runs) {
  sqlite3* db = impl_->db;
  Transaction tx(db);
  int next = 1;
  {
    Statement m(db, "SELECT COALESCE(MAX(run_id), 0) FROM runs");
    if (m.step()) next = static_cast<int>(m.integer(0)) + 1;
  }
  std::string names, marks;
  for (const auto& s : symbols_) {
    names += ", " + quoted(s + "_coded") + ", " + quoted(s);
    marks += ", ?, ?";
  }
  Statement ins(db, "INSERT INTO runs (run_id, kind, point, std_order, run_order, point_type, replicate" + names +
                        ", seed, status, attempts) VALUES (?, ?, ?, ?, ?, ?, ?" + marks + ", ?, 'pending', 0)");
  for (auto& r : runs) {
    if (r.coded.size() != symbols_.size() || r.actual.size() != symbols_.size())
      throw std::logic_error("insert_runs: a row's factor count differs from the campaign's");
    r.run_id = next++;
    ins.bind(1, r.run_id).bind(2, r.kind).bind(3, r.point).bind(4, r.std_order).bind(5, r.run_order);
    ins.bind(6, r.point_type).bind(7, r.replicate);
    int i = 8;
    for (std::size_t f = 0; f < symbols_.size(); ++f, i += 2) ins.bind(i, r.coded[f]).bind(i + 1, r.actual[f]);
    ins.bind(i, static_cast<long long>(r.seed));
    ins.run();
  }
  tx.commit();
}

int Database::reset_running() {
  Transaction tx(impl_->db);
  Statement(impl_->db, "UPDATE runs SET status = 'pending' WHERE status = 'running'").run();
  const int n = sqlite3_changes(impl_->db);
  tx.commit();
  return n;
}

int Database::reset_failed() {
  Transaction tx(impl_->db);
  Statement(impl_->db, "UPDATE runs SET status = 'pending', error = NULL WHERE status = 'failed'").run();
  const int n = sqlite3_changes(impl_->db);
  tx.commit();
  return n;
}

std::vector<RunRow> Database::runs(const std::string& kind) const {
  std::string names;
  for (const auto& s : symbols_) names += ", " + quoted(s + "_coded") + ", " + quoted(s);
  Statement q(impl_->db, "SELECT run_id, kind, point, std_order, run_order, point_type, replicate, seed, status, "
                         "attempts, response, result_json, started, finished, wall_seconds, artefacts, "
                         "calbench_version, error" + names + " FROM runs" +
                             (kind.empty() ? "" : " WHERE kind = ?") + " ORDER BY kind, run_order, run_id");
  if (!kind.empty()) q.bind(1, kind);
  std::vector<RunRow> out;
  while (q.step()) {
    RunRow r;
    r.run_id = static_cast<int>(q.integer(0));
    r.kind = q.text(1);
    r.point = static_cast<int>(q.integer(2));
    r.std_order = static_cast<int>(q.integer(3));
    r.run_order = static_cast<int>(q.integer(4));
    r.point_type = q.text(5);
    r.replicate = static_cast<int>(q.integer(6));
    r.seed = static_cast<std::uint64_t>(q.integer(7));
    r.status = q.text(8);
    r.attempts = static_cast<int>(q.integer(9));
    if (!q.is_null(10)) r.response = q.real(10);
    r.result_json = q.text(11);
    r.started = q.text(12);
    r.finished = q.text(13);
    r.wall_seconds = q.real(14);
    r.artefacts = q.text(15);
    r.version = q.text(16);
    r.error = q.text(17);
    for (std::size_t f = 0; f < symbols_.size(); ++f) {
      r.coded.push_back(q.real(18 + 2 * static_cast<int>(f)));
      r.actual.push_back(q.real(19 + 2 * static_cast<int>(f)));
    }
    out.push_back(std::move(r));
  }
  return out;
}

StatusCounts Database::counts(const std::string& kind) const {
  Statement q(impl_->db, "SELECT status, COUNT(*) FROM runs" + std::string(kind.empty() ? "" : " WHERE kind = ?") +
                             " GROUP BY status");
  if (!kind.empty()) q.bind(1, kind);
  StatusCounts c;
  while (q.step()) {
    const std::string s = q.text(0);
    const int n = static_cast<int>(q.integer(1));
    if (s == "pending") c.pending = n;
    if (s == "running") c.running = n;
    if (s == "done") c.done = n;
    if (s == "failed") c.failed = n;
  }
  return c;
}

void Database::mark_running(int run_id, const std::string& started, const std::string& artefacts,
                            const std::string& version) {
  Transaction tx(impl_->db);
  Statement(impl_->db,
            "UPDATE runs SET status = 'running', attempts = attempts + 1, started = ?, finished = NULL, "
            "artefacts = ?, calbench_version = ?, error = NULL, response = NULL, result_json = NULL WHERE run_id = ?")
      .bind(1, started)
      .bind(2, artefacts)
      .bind(3, version)
      .bind(4, run_id)
      .run();
  tx.commit();
}

void Database::mark_finished(int run_id, const std::string& status, std::optional<double> response,
                             const std::string& result_json, const std::string& finished, double wall_seconds,
                             const std::string& error) {
  Transaction tx(impl_->db);
  Statement s(impl_->db,
              "UPDATE runs SET status = ?, response = ?, result_json = ?, finished = ?, wall_seconds = ?, error = ? "
              "WHERE run_id = ?");
  s.bind(1, status).bind(2, response);
  if (result_json.empty())
    s.bind_null(3);
  else
    s.bind(3, result_json);
  s.bind(4, finished).bind(5, wall_seconds);
  if (error.empty())
    s.bind_null(6);
  else
    s.bind(6, error);
  s.bind(7, run_id).run();
  tx.commit();
}

}  // namespace calbench::campaign
