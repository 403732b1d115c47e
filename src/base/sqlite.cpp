#include "segue/base/sqlite.h"

#include <sys/stat.h>

#include <chrono>

#include "segue/base/text.h"

#include <unistd.h>

#include <cctype>
#include <cstdio>
#include <filesystem>
#include <cstdint>
#include <cstring>
#include <fstream>

namespace segue::sqlite {

std::string describe_file(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_directory(path, ec)) return "a folder";
  if (!fs::is_regular_file(path, ec)) return "";  // devices and FIFOs are not opened here: a FIFO would block
  std::ifstream in(path, std::ios::binary);
  char head[64] = {};
  in.read(head, sizeof head);
  const std::string h(head, static_cast<std::size_t>(in.gcount()));
  if (h.empty()) return "an empty file";
  if (h.rfind("SQLite format 3", 0) == 0) {
    Database d;
    if (!d.open(path, SQLITE_OPEN_READONLY, "file") || !d.require_tables({"meta", "files"})) return "an SQLite database";
    Statement kind(d, "SELECT value FROM meta WHERE key = 'kind'");
    if (kind.ok() && kind.row() && kind.col_text(0).find("motion database") != std::string::npos) return "a segue motion database";
    Statement version(d, "SELECT value FROM meta WHERE key = 'schema_version'");
    Statement files(d, "SELECT 1 FROM files LIMIT 1");
    if (version.ok() && files.ok()) return "a segue archive catalog";
    return "an SQLite database";
  }
  std::size_t k = 0;
  while (k < h.size() && std::isspace(static_cast<unsigned char>(h[k]))) ++k;
  const std::string word = h.substr(k, h.find_first_of(" \t\r\n", k) - k);
  if (word == "HIERARCHY") return "a BVH motion file";
  if (word == ":version" || word == "#" || word.rfind(":name", 0) == 0) {
    const std::string ext = fs::path(path).extension().string();
    return ext == ".asf" || ext == ".ASF" ? "an ASF skeleton file" : "an Acclaim file";
  }
  if (word == ":FULLY-SPECIFIED" || word == ":DEGREES") return "an AMC motion file";
  const std::string ext = fs::path(path).extension().string();
  if (ext == ".amc" || ext == ".AMC") return "an AMC motion file";
  return "";
}

long long header_size(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  unsigned char h[100] = {};
  in.read(reinterpret_cast<char*>(h), sizeof h);
  if (in.gcount() != 100 || std::memcmp(h, "SQLite format 3", 16) != 0) return 0;
  const auto be32 = [&h](int at) { return (std::uint32_t{h[at]} << 24) | (std::uint32_t{h[at + 1]} << 16) | (std::uint32_t{h[at + 2]} << 8) | h[at + 3]; };
  const std::uint32_t page = (std::uint32_t{h[16]} << 8 | h[17]) == 1 ? 65536u : (std::uint32_t{h[16]} << 8 | h[17]);
  // The in-header page count is valid only when "version-valid-for" equals the change counter.
  if (be32(92) != be32(24)) return 0;
  return static_cast<long long>(page) * be32(28);
}

namespace {
// "file:" URI of a path, with the characters URIs reserve percent-encoded.
std::string file_uri(const std::string& path) {
  std::string out = "file:";
  for (const unsigned char c : std::filesystem::absolute(path).string()) {
    if (std::isalnum(c) || c == '/' || c == '.' || c == '-' || c == '_' || c == '~') {
      out += static_cast<char>(c);
    } else {
      char b[4];
      std::snprintf(b, sizeof b, "%%%02X", c);
      out += b;
    }
  }
  return out;
}
}  // namespace

Status Database::open(const std::string& path, int flags, std::string kind) {
  close();
  path_ = path;
  kind_ = std::move(kind);
  // Only regular files: SQLite's open() of a FIFO blocks for ever (holding a writer's lock
  // meanwhile), and a device or folder is no database.
  if (struct stat st{}; ::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode))
    return Error(kind_ + ": cannot open: it is " +
                     (S_ISFIFO(st.st_mode)       ? std::string("a pipe (FIFO)")
                          : S_ISDIR(st.st_mode)  ? std::string("a folder")
                          : S_ISSOCK(st.st_mode) ? std::string("a socket")
                                                 : std::string("a device")) +
                     ", not a file",
                 path);
  // Reading from read-only media (or a file or folder this user may not write): a database in
  // WAL mode needs to create DB-shm beside it, which fails there, so it is opened immutable
  // (nobody can be writing it), which needs no side files.
  if ((flags & SQLITE_OPEN_READONLY) != 0) {
    const std::filesystem::path dir =
        std::filesystem::path(path).parent_path().empty() ? std::filesystem::path(".") : std::filesystem::path(path).parent_path();
    if (::access(path.c_str(), F_OK) == 0 && (::access(path.c_str(), W_OK) != 0 || ::access(dir.c_str(), W_OK) != 0)) {
      const std::string uri = file_uri(path) + "?immutable=1";
      if (sqlite3_open_v2(uri.c_str(), &db_, flags | SQLITE_OPEN_URI, nullptr) != SQLITE_OK) return error("cannot open (read-only)");
      sqlite3_busy_timeout(db_, 5000);
      bound_steps();
      return Ok{};
    }
  }
  if (sqlite3_open_v2(path.c_str(), &db_, flags, nullptr) != SQLITE_OK) return error("cannot open");
  sqlite3_busy_timeout(db_, 5000);
  bound_steps();
  return Ok{};
}

namespace {
// The progress handler: true (interrupt) once the current step has run past its limit.
int past_step_limit(void* self) { return static_cast<const Database*>(self)->step_overdue() ? 1 : 0; }
}  // namespace

void Database::bound_steps() { sqlite3_progress_handler(db_, 1 << 16, past_step_limit, this); }

bool Database::step_overdue() const { return std::chrono::steady_clock::now() - step_started_ > std::chrono::duration<double>(step_limit_seconds_); }

Status Database::require_tables(std::initializer_list<const char*> names) {
  for (const char* n : names) {
    Statement q(*this, "SELECT type, sql FROM sqlite_master WHERE name = ?1");
    q.text(1, n);
    if (!q.ok() || !q.row()) continue;  // missing: the caller's own check says what is missing
    const std::string type = q.col_text(0), sql = ascii_lowercase(q.col_text(1));
    if (type != "table" || sql.rfind("create virtual table", 0) == 0)
      return Error(kind_ + ": '" + n + "' is " + (type == "table" ? std::string("a virtual table") : "a " + type) + ", not a table: not a file segue wrote",
                   path_);
  }
  return Ok{};
}

void Database::close() {
  // _v2: a statement still open (finalized later by its destructor) keeps the connection alive
  // until then, where sqlite3_close would fail with SQLITE_BUSY and leak it.
  if (db_) sqlite3_close_v2(db_);
  db_ = nullptr;
}

Status Database::exec(const char* sql) {
  begin_step();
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
