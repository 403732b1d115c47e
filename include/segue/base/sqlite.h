#pragma once
// The one SQLite wrapper, shared by the motion database and the archive catalog: an owned
// connection that names its kind of file in every message, and prepared statements with chained
// binds and NULL-safe column reads. Indexes are SQLite's: binds from 1, columns from 0.
#include <sqlite3.h>

#include <chrono>
#include <initializer_list>
#include <string>
#include <string_view>

#include "segue/base/error.h"

namespace segue::sqlite {

// What a file is, for messages that refuse it ("it is a segue archive catalog"): a segue motion
// database, a segue archive catalog, another SQLite database, a BVH, ASF or AMC file (by their
// first words), a folder, an empty file; "" when none of these. Reads at most the file's header
// and its meta table, never writes.
std::string describe_file(const std::string& path);
// The size an SQLite file's header says it has (page size x the in-header page count), or 0 when
// the header does not say (not SQLite, or a count older writers left stale).
long long header_size(const std::string& path);

class Database {
 public:
  Database() = default;
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;
  ~Database() { close(); }

  // `kind` names the file in messages ("motion database", "catalog"); `flags` are
  // sqlite3_open_v2's. Waits up to 5 s for another connection's lock. Refuses what is not a
  // regular file (a FIFO would block the open for ever). Every step of a statement is bounded
  // (step_limit_seconds): a crafted file cannot make a query spin.
  Status open(const std::string& path, int flags, std::string kind);
  // Each named schema object that exists is a real table (not a view, which may hide an endless
  // recursive query, nor a virtual table): files segue wrote hold only tables.
  Status require_tables(std::initializer_list<const char*> names);
  // The longest one step of a statement may run before SQLite interrupts it. A real table's step
  // yields a row or ends in microseconds; the bound only stops what a crafted file set spinning.
  double step_limit_seconds_ = 60;
  void begin_step() { step_started_ = std::chrono::steady_clock::now(); }
  bool step_overdue() const;
  void close();
  // Runs SQL without results; the error names the kind of file and SQLite's reason.
  Status exec(const char* sql);
  bool try_exec(const char* sql) {
    begin_step();
    return sqlite3_exec(db_, sql, nullptr, nullptr, nullptr) == SQLITE_OK;
  }
  // "<kind>: <what>: <SQLite's last message>", with the path.
  Error error(const std::string& what) const;

  sqlite3* get() const { return db_; }
  const std::string& path() const { return path_; }

 private:
  void bound_steps();
  sqlite3* db_ = nullptr;
  std::string path_, kind_;
  std::chrono::steady_clock::time_point step_started_ = std::chrono::steady_clock::now();
};

class Statement {
 public:
  Statement(Database& db, const char* sql) : db_(&db) { sqlite3_prepare_v2(db.get(), sql, -1, &s_, nullptr); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  ~Statement() { sqlite3_finalize(s_); }
  bool ok() const { return s_ != nullptr; }  // false when the SQL did not prepare (no such table, ...)

  Statement& text(int i, const std::string& v) {
    sqlite3_bind_text(s_, i, v.c_str(), static_cast<int>(v.size()), SQLITE_TRANSIENT);
    return *this;
  }
  Statement& integer(int i, long long v) {
    sqlite3_bind_int64(s_, i, v);
    return *this;
  }
  Statement& real(int i, double v) {
    sqlite3_bind_double(s_, i, v);
    return *this;
  }
  Statement& blob(int i, const void* p, int bytes) {
    sqlite3_bind_blob(s_, i, p, bytes, SQLITE_TRANSIENT);
    return *this;
  }

  int step() {  // SQLITE_ROW, SQLITE_DONE or an error code (SQLITE_INTERRUPT: over the step limit)
    db_->begin_step();
    return sqlite3_step(s_);
  }
  bool row() { return step() == SQLITE_ROW; }  // the next row is there
  // Steps once and resets, keeping the bindings: true when the statement completed.
  bool done() {
    const bool ok = step() == SQLITE_DONE;
    sqlite3_reset(s_);
    return ok;
  }
  void reset() {
    sqlite3_reset(s_);
    sqlite3_clear_bindings(s_);
  }

  bool col_null(int i) const { return sqlite3_column_type(s_, i) == SQLITE_NULL; }
  std::string col_text(int i) const {  // "" for NULL
    const auto* t = sqlite3_column_text(s_, i);
    return t ? std::string(reinterpret_cast<const char*>(t), static_cast<std::size_t>(sqlite3_column_bytes(s_, i))) : std::string();
  }
  long long col_int(int i) const { return sqlite3_column_int64(s_, i); }
  double col_real(int i) const { return sqlite3_column_double(s_, i); }
  std::string_view col_blob(int i) const {  // valid until the next step; empty for NULL
    const void* p = sqlite3_column_blob(s_, i);
    return p ? std::string_view(static_cast<const char*>(p), static_cast<std::size_t>(sqlite3_column_bytes(s_, i))) : std::string_view();
  }
  sqlite3_stmt* get() const { return s_; }

 private:
  Database* db_;
  sqlite3_stmt* s_ = nullptr;
};

}  // namespace segue::sqlite
