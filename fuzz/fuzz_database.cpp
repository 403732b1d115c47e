// A small valid motion database (two short sample clips, built once), edited by the input: each
// 12-byte record picks a table, a column, a row and a new value (an integer, a real, NULL, text,
// or one byte of a blob changed), applied with SQL to a copy. Every reader and writer of
// database.h then either refuses the copy with an error naming it or reads it whole; none may
// crash, hang or allocate what the file does not hold (ASan's allocation limit catches that).
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>

#include <sqlite3.h>

#include "segue/database/database.h"
#include "segue/io/bvh.h"
#include "segue/io/motion.h"
#include "segue/sample/locomotion.h"

namespace fs = std::filesystem;
namespace {
std::string g_dir, g_pristine, g_extra;

struct Column {
  const char* table;
  const char* column;
  const char* key;  // how rows are picked
};
// Every column a reader uses.
constexpr Column kColumns[] = {
    {"clips", "name", "id"},
    {"clips", "path", "id"},
    {"clips", "first_row", "id"},
    {"clips", "frames", "id"},
    {"clips", "frame_time", "id"},
    {"frames", "row", "row"},
    {"frames", "clip", "row"},
    {"frames", "frame", "row"},
    {"frames", "contacts", "row"},
    {"frames", "component", "row"},
    {"frames", "pose", "row"},
    {"transitions", "from_row", "from_row"},
    {"transitions", "to_row", "from_row"},
    {"transitions", "distance", "from_row"},
    {"transitions", "probability", "from_row"},
    {"candidates", "data", "clip"},
    {"blobs", "data", "name"},
    {"meta", "value", "key"},
};

void edit(sqlite3* db, const std::uint8_t* r) {
  const Column& c = kColumns[r[0] % (sizeof kColumns / sizeof kColumns[0])];
  const int which = r[1];
  const std::string pick = std::string("SELECT ") + c.key + " FROM " + c.table + " ORDER BY " + c.key + " LIMIT 1 OFFSET " + std::to_string(which);
  const std::string where = std::string(" WHERE ") + c.key + " = (" + pick + ")";
  std::int64_t iv;
  std::memcpy(&iv, r + 3, 8);
  sqlite3_stmt* s = nullptr;
  switch (r[2] % 6) {
    case 0: {  // a small integer near the usual values, or any 64-bit one
      const std::string sql = std::string("UPDATE ") + c.table + " SET " + c.column + " = ?" + where;
      sqlite3_prepare_v2(db, sql.c_str(), -1, &s, nullptr);
      sqlite3_bind_int64(s, 1, r[11] & 1 ? iv : static_cast<std::int8_t>(r[3]));
      break;
    }
    case 1: {
      double d;
      std::memcpy(&d, r + 3, 8);
      const std::string sql = std::string("UPDATE ") + c.table + " SET " + c.column + " = ?" + where;
      sqlite3_prepare_v2(db, sql.c_str(), -1, &s, nullptr);
      sqlite3_bind_double(s, 1, d);
      break;
    }
    case 2: {
      const std::string sql = std::string("UPDATE ") + c.table + " SET " + c.column + " = NULL" + where;
      sqlite3_prepare_v2(db, sql.c_str(), -1, &s, nullptr);
      break;
    }
    case 3: {  // text: a number as text, or bytes
      const std::string sql = std::string("UPDATE ") + c.table + " SET " + c.column + " = ?" + where;
      sqlite3_prepare_v2(db, sql.c_str(), -1, &s, nullptr);
      const std::string t = r[11] & 1 ? std::to_string(iv) : std::string(reinterpret_cast<const char*>(r + 3), 8);
      sqlite3_bind_text(s, 1, t.c_str(), static_cast<int>(t.size()), SQLITE_TRANSIENT);
      break;
    }
    case 4: {  // one byte of a blob (or text) changed, or the value cut short
      const std::string sql = std::string("UPDATE ") + c.table + " SET " + c.column + " = CASE WHEN length(" + c.column + ") > 0 THEN substr(CAST(" + c.column +
          " AS BLOB), 1, ?1) || ?2 || substr(CAST(" + c.column + " AS BLOB), ?1 + 2) ELSE " + c.column + " END" + where;
      sqlite3_prepare_v2(db, sql.c_str(), -1, &s, nullptr);
      sqlite3_bind_int(s, 1, static_cast<int>(static_cast<std::uint32_t>(iv) % 4096));
      sqlite3_bind_blob(s, 2, r + 11, r[10] & 1 ? 1 : 0, SQLITE_TRANSIENT);
      break;
    }
    default: {  // a row gone
      const std::string sql = std::string("DELETE FROM ") + c.table + where;
      sqlite3_prepare_v2(db, sql.c_str(), -1, &s, nullptr);
      break;
    }
  }
  if (s) sqlite3_step(s);  // constraint failures and type errors are fine: that edit is not made
  sqlite3_finalize(s);
}

void refused_or_whole(const segue::Error& e, const std::string& path) {
  if (e.message.empty() || e.to_string().find(path) == std::string::npos) std::abort();  // errors name the file
}
}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  g_dir = (fs::temp_directory_path() / ("segue_fuzz_db_" + std::to_string(::getpid()))).string();
  fs::create_directories(g_dir);
  const segue::Skeleton skel = segue::sample_humanoid();
  auto specs = segue::builtin_sample_specs();
  std::vector<std::string> clips;
  for (std::size_t k = 0; k < 3 && k < specs.size(); ++k) {
    specs[k].seconds = 1.0;
    const std::string p = g_dir + "/" + specs[k].name + ".bvh";
    if (!segue::save_bvh(segue::bvh_from_motion(skel, segue::generate_locomotion(skel, specs[k], 15)), p)) std::abort();
    if (k < 2)
      clips.push_back(p);
    else
      g_extra = p;
  }
  g_pristine = g_dir + "/pristine.db";
  if (!segue::build_database(g_pristine, clips).ok()) std::abort();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = g_dir + "/edited.db";
  for (const char* ext : {"", "-wal", "-shm"}) fs::remove(path + ext);
  fs::copy_file(g_pristine, path);
  {
    sqlite3* db = nullptr;
    if (sqlite3_open(path.c_str(), &db) != SQLITE_OK) std::abort();
    for (std::size_t k = 0; k + 12 <= size && k < 12 * 8; k += 12) edit(db, data + k);
    sqlite3_close(db);
  }
  if (auto m = segue::load_database(path); !m) refused_or_whole(m.error(), path);
  if (auto i = segue::read_database_info(path); !i) refused_or_whole(i.error(), path);
  if (auto t = segue::transition_matrix(path); !t) refused_or_whole(t.error(), path);
  if (auto t = segue::transitions_at(path, "walk", 2); !t) (void)t;  // may name the clip instead
  if (size > 0 && (data[size - 1] & 1)) {
    if (auto p = segue::prune_database(path, 0.3); !p)
      refused_or_whole(p.error(), path);
    else if (!segue::load_database(path).ok())
      std::abort();  // a write reads back whole
  } else if (size > 0) {
    if (auto a = segue::add_to_database(path, {g_extra}); a.ok() && !segue::load_database(path).ok()) std::abort();
  }
  return 0;
}
