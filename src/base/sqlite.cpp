#include "segue/base/sqlite.h"

namespace segue::sqlite {

Status Database::open(const std::string& path, int flags, std::string kind) {
  close();
  path_ = path;
  kind_ = std::move(kind);
  if (sqlite3_open_v2(path.c_str(), &db_, flags, nullptr) != SQLITE_OK) return error("cannot open");
  sqlite3_busy_timeout(db_, 5000);
  return Ok{};
}

void Database::close() {
  if (db_) sqlite3_close(db_);
  db_ = nullptr;
}

Status Database::exec(const char* sql) {
  char* err = nullptr;
  if (sqlite3_exec(db_, sql, nullptr, nullptr, &err) != SQLITE_OK) {
    const std::string m = err ? err : "unknown error";
    sqlite3_free(err);
    return Error(kind_ + ": " + m, path_);
  }
  return Ok{};
}

Error Database::error(const std::string& what) const {
  return Error(kind_ + ": " + what + (db_ ? std::string(": ") + sqlite3_errmsg(db_) : std::string()), path_);
}

}  // namespace segue::sqlite
