// base/sqlite.h: messages name the kind of file, binds and columns round-trip, NULL reads safely.
#include <gtest/gtest.h>

#include <string>

#include "segue/base/sqlite.h"
#include "test_util.h"

using namespace segue;

TEST(Sqlite, AMissingFileOpenedReadOnlyIsRefusedNamingItsKind) {
  sqlite::Database db;
  const std::string path = test::temp_path("none.db");
  const Status s = db.open(path, SQLITE_OPEN_READONLY, "motion database");
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().file, path);
  EXPECT_NE(s.error().message.find("motion database: cannot open"), std::string::npos) << s.error().message;
}

TEST(Sqlite, BindsAndColumnsRoundTrip) {
  sqlite::Database db;
  const std::string path = test::temp_path("t.db");
  ASSERT_TRUE(db.open(path, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, "catalog").ok());
  ASSERT_TRUE(db.exec("DROP TABLE IF EXISTS t; CREATE TABLE t(a TEXT, b INTEGER, c REAL, d BLOB)").ok());
  {
    sqlite::Statement ins(db, "INSERT INTO t VALUES(?, ?, ?, ?)");
    ASSERT_TRUE(ins.ok());
    const std::string bytes("a\0b", 3);
    EXPECT_TRUE(ins.text(1, "x'y").integer(2, 1LL << 40).real(3, 0.25).blob(4, bytes.data(), 3).done());
    ins.reset();
    EXPECT_TRUE(ins.done());  // all NULL
  }
  sqlite::Statement q(db, "SELECT a, b, c, d FROM t ORDER BY rowid");
  ASSERT_TRUE(q.row());
  EXPECT_EQ(q.col_text(0), "x'y");
  EXPECT_EQ(q.col_int(1), 1LL << 40);
  EXPECT_EQ(q.col_real(2), 0.25);
  EXPECT_EQ(q.col_blob(3), std::string_view("a\0b", 3));
  ASSERT_TRUE(q.row());
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(q.col_null(i));
  EXPECT_EQ(q.col_text(0), "");
  EXPECT_TRUE(q.col_blob(3).empty());
  EXPECT_FALSE(q.row());
}

TEST(Sqlite, BadSqlIsAnErrorNamingTheKind) {
  sqlite::Database db;
  ASSERT_TRUE(db.open(test::temp_path("u.db"), SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, "catalog").ok());
  const Status s = db.exec("SELEKT 1");
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().message.rfind("catalog: ", 0), 0u) << s.error().message;
  sqlite::Statement bad(db, "SELECT * FROM no_such_table");
  EXPECT_FALSE(bad.ok());
  EXPECT_NE(db.error("query").message.find("no such table"), std::string::npos);
}
