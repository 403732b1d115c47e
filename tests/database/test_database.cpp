// The motion database file: build, read back, query, refuse foreign files, survive kills.
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <fstream>
#include <mutex>
#include <thread>
#include <random>
#include <sstream>

#include <sqlite3.h>

#include "segue/base/file.h"
#include "segue/database/database.h"
#include "segue/io/bvh.h"
#include "segue/io/motion.h"
#include "segue/sample/locomotion.h"
#include "test_util.h"

using namespace segue;
namespace fs = std::filesystem;

namespace {
std::string sample_dir() {
  static const std::string dir = test::write_sample_clips("segue_db_samples");
  return dir;
}
std::string slurp(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
}  // namespace

// The Bandai Namco locomotion (86 clips of dataset 2: walks, runs, turning walks; 30 fps, one
// skeleton) with default parameters: most frames stay in the largest component, and every kind of
// motion has transitions to every other.
TEST(MotionDatabase, BandaiLocomotionStaysConnected) {
  const std::vector<std::string> files = test::bandai_dataset2();
  if (files.empty()) GTEST_SKIP() << "shared data absent";
  ASSERT_EQ(files.size(), 86u);
  const std::string db = test::temp_path("segue_db_bandai.sqlite");
  auto info = build_database(db, files);
  ASSERT_TRUE(info.ok()) << info.error().to_string();
  auto m = transition_matrix(db);
  ASSERT_TRUE(m.ok());
  const std::size_t C = info->clips.size();
  const auto type = [](const std::string& n) {
    return n.find("turn-left") != std::string::npos ? 2 : n.find("turn-right") != std::string::npos ? 3 : n.find("run") != std::string::npos ? 1 : 0;
  };
  long long tm[4][4] = {};
  for (std::size_t a = 0; a < C; ++a)
    for (std::size_t b = 0; b < C; ++b) tm[type(info->clips[a])][type(info->clips[b])] += (*m)[a * C + b];
  const double share = static_cast<double>(info->frames_in_largest) / info->frames;
  std::printf(
      "bandai: %d frames, %lld pairs -> %lld local minima -> %lld contacts -> %lld threshold -> %lld trivial -> %lld kept; sigma %.3g; %.1f%% in the largest "
      "SCC; %.2f s\n",
      info->frames, info->counts.pairs, info->counts.local_minima, info->counts.after_contacts, info->counts.after_threshold, info->counts.after_trivial,
      info->counts.after_dead_ends, info->sigma, 100 * share, info->times.total);
  const char* names[4] = {"walk", "run", "turn-left", "turn-right"};
  std::printf("%-11s %8s %8s %10s %10s\n", "from \\ to", names[0], names[1], names[2], names[3]);
  for (int a = 0; a < 4; ++a) std::printf("%-11s %8lld %8lld %10lld %10lld\n", names[a], tm[a][0], tm[a][1], tm[a][2], tm[a][3]);
  EXPECT_GE(share, 0.9);
  for (int a = 0; a < 4; ++a)
    for (int b = 0; b < 4; ++b) EXPECT_GT(tm[a][b], 0) << names[a] << " -> " << names[b];
}

TEST(MotionDatabase, BuildReadAndQuery) {
  const std::string db = test::temp_path("segue_db_a.sqlite");
  fs::remove(db);
  auto b = build_database(db, {sample_dir()});
  ASSERT_TRUE(b.ok()) << b.error().to_string();
  EXPECT_EQ(b->clips.size(), 5u);
  EXPECT_EQ(b->frames, 240 + 150 + 240 + 240 + 180);
  EXPECT_GT(b->transitions, 100);
  EXPECT_EQ(b->transitions, b->counts.after_dead_ends);
  EXPECT_EQ(b->definition, "humanoid");
  auto r = read_database_info(db);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->transitions, b->transitions);
  EXPECT_EQ(r->frames_in_largest, b->frames_in_largest);
  // Some frame of the walk has options, best first.
  bool found = false;
  for (int f = 0; f < 239 && !found; ++f) {
    auto t = transitions_at(db, "walk", f);
    ASSERT_TRUE(t.ok());
    if (t->empty()) continue;
    found = true;
    for (std::size_t k = 1; k < t->size(); ++k) EXPECT_GE((*t)[k - 1].probability, (*t)[k].probability);
    EXPECT_GE(t->front().probability, 0.2);
  }
  EXPECT_TRUE(found);
  EXPECT_FALSE(transitions_at(db, "moonwalk", 0).ok());
  auto bad = transitions_at(db, "walk", 9999);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("0..239"), std::string::npos);
}

TEST(MotionDatabase, ForeignFilesAreRefusedAndLeftAlone) {
  const std::string p = test::temp_path("segue_db_foreign.sqlite");
  std::ofstream(p) << "precious, not a database";
  auto b = build_database(p, {sample_dir()});
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.error().message.find("not a segue motion database"), std::string::npos);
  EXPECT_EQ(slurp(p), "precious, not a database");
  EXPECT_FALSE(read_database_info(test::temp_path("nothing.sqlite")).ok());
}

// A frame time the reader would refuse is refused by the build, naming the file, before anything
// is written (1e-288 s made every velocity inf; 2 s is beyond what the format holds).
TEST(MotionDatabase, FrameTimesOutsideTheFormatAreRefusedByTheBuild) {
  const std::string db = test::temp_path("segue_db_frame_time.sqlite");
  fs::remove(db);
  for (const char* ft : {"1.0965597163664834e-288", "2"}) {
    const std::string odd = test::temp_path(std::string("segue_db_ft_") + (ft[0] == '2' ? "slow" : "fast") + ".bvh");
    std::string t = slurp(sample_dir() + "/walk.bvh");
    const auto at = t.find("Frame Time:");
    ASSERT_NE(at, std::string::npos);
    t.replace(at, t.find('\n', at) - at, std::string("Frame Time: ") + ft);
    std::ofstream(odd) << t;
    auto r = build_database(db, {sample_dir() + "/run.bvh", odd});
    ASSERT_FALSE(r.ok()) << ft;
    EXPECT_NE(r.error().to_string().find(odd), std::string::npos) << r.error().to_string();
    EXPECT_NE(r.error().message.find("frames per second"), std::string::npos) << r.error().message;
    EXPECT_FALSE(fs::exists(db));
  }
}

// A root 1e300 units away on one frame reads as a number, but its features overflow: the writers
// refuse before anything is written, so build leaves no file and add leaves the old one as it was.
TEST(MotionDatabase, ValuesBeyondFloatRangeAreNeverWritten) {
  const std::string huge = test::temp_path("segue_db_huge.bvh");
  std::string t = slurp(sample_dir() + "/walk.bvh");
  const auto motion = t.find('\n', t.find("Frame Time:")) + 1;
  const auto line = t.find('\n', t.find('\n', motion) + 1) + 1;  // the third frame
  t.replace(line, t.find(' ', line) - line, "1e300");
  std::ofstream(huge) << t;
  const std::string db = test::temp_path("segue_db_huge.sqlite");
  fs::remove(db);
  auto b = build_database(db, {sample_dir() + "/run.bvh", huge});
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.error().message.find("not written"), std::string::npos) << b.error().to_string();
  EXPECT_NE(b.error().message.find("segue_db_huge"), std::string::npos) << b.error().to_string();
  EXPECT_FALSE(fs::exists(db));
  ASSERT_TRUE(build_database(db, {sample_dir() + "/run.bvh"}).ok());
  const std::string before = slurp(db);
  auto a = add_to_database(db, {huge});
  ASSERT_FALSE(a.ok());
  EXPECT_NE(a.error().message.find("not written"), std::string::npos) << a.error().to_string();
  EXPECT_EQ(slurp(db), before);
  EXPECT_TRUE(load_database(db).ok());
}

TEST(MotionDatabase, NoRetargetNeedsOneSkeleton) {
  const std::string db = test::temp_path("segue_db_nr.sqlite");
  fs::remove(db);
  DatabaseOptions o;
  o.retarget = false;
  auto same = build_database(db, {sample_dir() + "/walk.bvh", sample_dir() + "/run.bvh"}, o);
  ASSERT_TRUE(same.ok()) << same.error().to_string();
  EXPECT_EQ(same->definition, "");
  // A renamed joint makes another skeleton.
  const std::string odd = test::temp_path("segue_db_odd.bvh");
  std::string t = slurp(sample_dir() + "/idle.bvh");
  t.replace(t.find("JOINT Spine"), 11, "JOINT Torso");
  std::ofstream(odd) << t;
  auto r = build_database(db, {sample_dir() + "/walk.bvh", odd}, o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("'Spine' vs 'Torso'"), std::string::npos) << r.error().message;
}

TEST(MotionDatabase, AFailedOrKilledBuildLeavesTheOldDatabase) {
  const std::string db = test::temp_path("segue_db_kill.sqlite");
  for (const char* ext : {"", "-wal", "-shm"}) fs::remove(db + ext);
  DatabaseOptions old_o, new_o;
  old_o.transitions.min_probability = 0.2;
  new_o.transitions.min_probability = 0.9;
  auto old_b = build_database(db, {sample_dir()}, old_o);
  ASSERT_TRUE(old_b.ok());
  const long long old_n = old_b->transitions;
  // A build that fails on its input changes nothing.
  EXPECT_FALSE(build_database(db, {sample_dir(), test::fixture("bad/27_too_few_values.bvh")}, new_o).ok());
  EXPECT_EQ(read_database_info(db)->transitions, old_n);
  // Kill a build at random moments: the database opens and holds the old or the new state.
  const std::string other = test::temp_path("segue_db_new.sqlite");
  for (const char* ext : {"", "-wal", "-shm"}) fs::remove(other + ext);
  const long long new_n = build_database(other, {sample_dir()}, new_o)->transitions;
  ASSERT_NE(old_n, new_n);
  std::mt19937 rng(4);
  int saw_old = 0, saw_new = 0;
  for (int trial = 0; trial < 12; ++trial) {
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      auto r = build_database(db, {sample_dir()}, trial % 2 ? new_o : old_o);
      _exit(r.ok() ? 0 : 1);
    }
    usleep(static_cast<useconds_t>(std::uniform_int_distribution<int>(0, 250000)(rng)));
    kill(pid, SIGKILL);
    int status = 0;
    waitpid(pid, &status, 0);
    auto info = read_database_info(db);
    ASSERT_TRUE(info.ok()) << "trial " << trial << ": " << info.error().to_string();
    EXPECT_TRUE(info->transitions == old_n || info->transitions == new_n) << info->transitions;
    saw_old += info->transitions == old_n;
    saw_new += info->transitions == new_n;
  }
  std::printf("killed builds: %d left the old state, %d the new one\n", saw_old, saw_new);
  EXPECT_GT(saw_old + saw_new, 0);
}

namespace {
struct Row {
  long long from, to;
  double distance, probability;
  bool operator==(const Row&) const = default;
};
std::vector<Row> transitions_of(const std::string& db) {
  auto m = load_database(db);
  EXPECT_TRUE(m.ok()) << m.error().to_string();
  std::vector<Row> out;
  if (m.ok())
    for (const auto& t : m->transitions) out.push_back({t.from, t.to, t.distance, t.probability});
  return out;
}
std::string fresh(const std::string& name) {
  const std::string db = test::temp_path("") + name;
  for (const char* ext : {"", "-wal", "-shm"}) fs::remove(db + ext);
  return db;
}
}  // namespace

// add in steps equals one build of all clips; only new pairs are scanned.
TEST(MotionDatabase, AddInStepsEqualsOneBuild) {
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(sample_dir())) files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  ASSERT_EQ(files.size(), 5u);
  const std::string one = fresh("segue_db_one.sqlite"), steps = fresh("segue_db_steps.sqlite");
  auto full = build_database(one, files);
  ASSERT_TRUE(full.ok()) << full.error().to_string();
  auto b = build_database(steps, {files[0], files[1], files[2]});
  ASSERT_TRUE(b.ok()) << b.error().to_string();
  auto a1 = add_to_database(steps, {files[3]});
  ASSERT_TRUE(a1.ok()) << a1.error().to_string();
  auto a2 = add_to_database(steps, {files[4]});
  ASSERT_TRUE(a2.ok()) << a2.error().to_string();
  EXPECT_EQ(a2->clips, full->clips);
  EXPECT_EQ(a2->frames, full->frames);
  EXPECT_EQ(a2->sigma, full->sigma);
  EXPECT_EQ(a2->counts.pairs, full->counts.pairs);
  EXPECT_EQ(a2->counts.local_minima, full->counts.local_minima);
  EXPECT_EQ(a2->counts.after_dead_ends, full->counts.after_dead_ends);
  EXPECT_EQ(a2->frames_in_largest, full->frames_in_largest);
  EXPECT_TRUE(transitions_of(steps) == transitions_of(one));
  // The last add scanned only pairs with the new clip: (frames - clips) x frames minus the old square.
  const long long n_old = a1->frames, c_old = static_cast<long long>(a1->clips.size());
  std::printf("add: %lld of %lld pairs were new (%.2f s for the add's scan)\n", full->counts.pairs - (n_old - c_old) * n_old, full->counts.pairs,
              a2->times.pairs);
  // A clip already in the database is refused; a foreign file too.
  EXPECT_FALSE(add_to_database(steps, {files[4]}).ok());
  const std::string foreign = test::temp_path("segue_db_foreign2.sqlite");
  std::ofstream(foreign) << "not sqlite";
  auto f = add_to_database(foreign, {files[0]});
  ASSERT_FALSE(f.ok());
  EXPECT_EQ(slurp(foreign), "not sqlite");
}

// The threshold moves without a rebuild and lands where a build with it lands.
TEST(MotionDatabase, PruneMatchesABuildWithThatThreshold) {
  const std::string a = fresh("segue_db_pa.sqlite"), b = fresh("segue_db_pb.sqlite");
  ASSERT_TRUE(build_database(a, {sample_dir()}).ok());
  DatabaseOptions strict;
  strict.transitions.min_probability = 0.95;
  auto sb = build_database(b, {sample_dir()}, strict);
  ASSERT_TRUE(sb.ok());
  const auto loose = transitions_of(a);
  auto raised = prune_database(a, 0.95);
  ASSERT_TRUE(raised.ok()) << raised.error().to_string();
  EXPECT_EQ(raised->transitions, sb->transitions);
  EXPECT_LT(raised->transitions, static_cast<long long>(loose.size()));
  EXPECT_TRUE(transitions_of(a) == transitions_of(b));
  // And back down again, to what the first build had.
  ASSERT_TRUE(prune_database(a, 0.2).ok());
  EXPECT_TRUE(transitions_of(a) == loose);
  // Below what the candidates were kept for: refused with the reason, database untouched.
  const auto info = read_database_info(a);
  ASSERT_TRUE(info.ok());
  auto low = prune_database(a, std::exp(-2 * info->cap / info->sigma));  // needs candidates twice as far as kept
  ASSERT_FALSE(low.ok());
  EXPECT_NE(low.error().message.find("rebuild with a lower --keep"), std::string::npos) << low.error().message;
  EXPECT_TRUE(transitions_of(a) == loose);
}

// A damaged database is refused with a clear error naming the file, never a crash.
TEST(MotionDatabase, DamagedDatabasesAreRefused) {
  const std::string a = fresh("segue_db_damaged.sqlite");
  ASSERT_TRUE(build_database(a, {sample_dir()}).ok());
  // Truncated to half: SQLite notices.
  const std::string cut = fresh("segue_db_damaged_cut.sqlite");
  {
    const std::string bytes = slurp(a);
    std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  }
  auto t = load_database(cut);
  ASSERT_FALSE(t.ok());
  EXPECT_NE(t.error().to_string().find(cut), std::string::npos) << t.error().to_string();
  EXPECT_FALSE(add_to_database(cut, {sample_dir() + "/walk.bvh"}).ok());
  // Bytes flipped inside: refused or read, but no crash, and a refusal names the file.
  const std::string flip = fresh("segue_db_damaged_flip.sqlite");
  {
    std::string bytes = slurp(a);
    for (std::size_t k = bytes.size() / 2; k < bytes.size() / 2 + 4096 && k < bytes.size(); ++k) bytes[k] = static_cast<char>(bytes[k] ^ 0x5a);
    std::ofstream(flip, std::ios::binary) << bytes;
  }
  if (auto l = load_database(flip); !l.ok()) {
    EXPECT_NE(l.error().to_string().find(flip), std::string::npos) << l.error().to_string();
  }
  if (auto p = prune_database(flip, 0.3); !p.ok()) {
    EXPECT_NE(p.error().to_string().find(flip), std::string::npos) << p.error().to_string();
  }
  // A table with rows that point nowhere.
  const std::string bad = fresh("segue_db_damaged_rows.sqlite");
  fs::copy_file(a, bad);
  {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(bad.c_str(), &db), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(db, "UPDATE transitions SET to_row = 99999999 WHERE (from_row, to_row) = (SELECT from_row, to_row FROM transitions LIMIT 1)",
                           nullptr, nullptr, nullptr),
              SQLITE_OK);
    sqlite3_close(db);
  }
  auto r = load_database(bad);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("damaged transitions"), std::string::npos) << r.error().message;
}

// Crafted databases (issue 17): each edit a user could make with the sqlite3 shell is refused by
// every reader and writer with an error naming the file, never a crash, a runaway allocation or a
// silent wrong result, and the file is left byte-identical.
TEST(MotionDatabase, CraftedValuesAreRefusedByEveryReader) {
  const std::string good = fresh("segue_db_crafted.sqlite");
  ASSERT_TRUE(build_database(good, {sample_dir()}).ok());
  const char* edits[] = {
      "DELETE FROM transitions; DELETE FROM frames WHERE clip = 0; UPDATE clips SET frames = 0 WHERE id = (SELECT MIN(id) FROM clips)",
      "UPDATE clips SET frames = -5 WHERE id = (SELECT MIN(id) FROM clips)",
      "UPDATE clips SET first_row = 100000000 WHERE id = (SELECT MIN(id) + 1 FROM clips)",
      "UPDATE clips SET first_row = -1000000 WHERE id = (SELECT MIN(id) + 1 FROM clips)",
      // A consistent shift of the last clip's rows and first_row (leaves a gap).
      "UPDATE clips SET first_row = first_row + 7 WHERE id = (SELECT MAX(id) FROM clips); UPDATE frames SET row = -row - 1 WHERE clip = (SELECT COUNT(*) - 1 "
      "FROM clips);"
      "UPDATE frames SET row = -row - 1 + 7 WHERE row < 0",
      "UPDATE clips SET frames = 2000000000 WHERE id = (SELECT MIN(id) FROM clips)",
      "UPDATE clips SET frames = 'many' WHERE id = (SELECT MIN(id) FROM clips)",
      "UPDATE clips SET name = NULL WHERE id = (SELECT MIN(id) FROM clips)",
      "UPDATE clips SET frame_time = 0",
      "UPDATE clips SET frame_time = -0.1",
      "UPDATE clips SET frame_time = NULL",
      "UPDATE clips SET frame_time = 9e999",
      "UPDATE clips SET frame_time = 1.0965597163664834e-288 WHERE id = (SELECT MIN(id) FROM clips)",  // fuzz_database: prune accepted it and wrote what load refused
      "UPDATE meta SET value = NULL WHERE key = 'kind'",
      "UPDATE meta SET value = 'nan' WHERE key = 'sigma'",
      "UPDATE meta SET value = NULL WHERE key = 'counts'",
      "UPDATE meta SET value = '99999999' WHERE key = 'frames_in_largest'",
      "UPDATE transitions SET to_row = to_row + 4294967296",
      "UPDATE transitions SET probability = 5",
      "UPDATE transitions SET distance = -1",
      "UPDATE frames SET pose = zeroblob(length(pose)) WHERE row = 3",
      "UPDATE frames SET pose = x'00' WHERE row = 3",
      "UPDATE frames SET contacts = 99 WHERE row = 3",
      "UPDATE frames SET component = 99999999 WHERE row = 3",
      "UPDATE frames SET clip = 77 WHERE row = 3",
      "DELETE FROM frames WHERE row = 3",
      "~UPDATE blobs SET data = zeroblob(length(data)) WHERE name = 'clip_bests'",
      "~UPDATE blobs SET data = x'0102' WHERE name = 'clip_bests'",
      "~UPDATE candidates SET data = x'0102030405'",
      "~UPDATE candidates SET data = zeroblob(12) || x'ffffff7f' || zeroblob(8)",
      "~DROP TABLE candidates",
      "DROP TABLE frames",
      // Cells of the wrong kind were converted ('abc' -> 0, '5x' -> 5, 3.7 -> 3); a table of
      // another shape gave synth and transitions no transitions, exit 0.
      "UPDATE transitions SET from_row = 'abc' WHERE from_row = (SELECT MIN(from_row) FROM transitions)",
      "UPDATE transitions SET to_row = to_row || 'x' WHERE from_row = (SELECT MIN(from_row) FROM transitions)",
      "UPDATE transitions SET from_row = from_row + 0.7 WHERE from_row = (SELECT MIN(from_row) FROM transitions)",
      "UPDATE transitions SET probability = 'high' WHERE from_row = (SELECT MIN(from_row) FROM transitions)",
      "ALTER TABLE transitions RENAME TO t_old; CREATE TABLE transitions(a INTEGER, b INTEGER); INSERT INTO transitions SELECT from_row, to_row FROM t_old",
      // Views over endless recursive queries where tables belong: every command spun at 100% CPU.
      "ALTER TABLE meta RENAME TO meta_real; CREATE VIEW meta AS WITH RECURSIVE r(n) AS (SELECT 1 UNION ALL SELECT n + 1 FROM r) "
      "SELECT key, value FROM meta_real, r",
      "ALTER TABLE frames RENAME TO frames_real; CREATE VIEW frames AS WITH RECURSIVE r(n) AS (SELECT 1 UNION ALL SELECT n + 1 FROM r) "
      "SELECT f.* FROM frames_real f, r",
  };
  // "~": damage to what only writers read (candidates, clip-pair bests): readers may load the
  // file, prune and add must refuse it (prune with the candidates table gone rewrote the database
  // with 0 transitions).
  const std::string extra = test::temp_path("segue_db_crafted_extra");
  fs::create_directories(extra);
  fs::copy_file(sample_dir() + "/walk.bvh", extra + "/walk_again.bvh", fs::copy_options::overwrite_existing);
  int k = 0;
  for (const char* edit : edits) {
    const bool writers_only = edit[0] == '~';
    const char* sql = edit + (writers_only ? 1 : 0);
    const std::string path = fresh("segue_db_crafted_" + std::to_string(k++) + ".sqlite");
    fs::copy_file(good, path);
    {
      sqlite3* db = nullptr;
      ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
      char* err = nullptr;
      const int rc = sqlite3_exec(db, sql, nullptr, nullptr, &err);
      ASSERT_EQ(rc, SQLITE_OK) << sql << ": " << (err ? err : "");
      sqlite3_close(db);
    }
    const std::string before = std::to_string(std::hash<std::string>{}(slurp(path)));
    const auto refused = [&](const Error& e, const std::string& where, const char* who) {
      EXPECT_NE(e.to_string().find(where), std::string::npos) << who << " after " << sql << ": " << e.to_string();
    };
    // Readers refuse, naming the file, and leave it as it was.
    auto l = load_database(path);
    if (!writers_only) {
      EXPECT_FALSE(l.ok()) << "load_database accepted: " << sql;
    }
    if (!l.ok()) refused(l.error(), path, "load_database");
    if (auto i = read_database_info(path); !i.ok()) refused(i.error(), path, "read_database_info");
    if (auto m = transition_matrix(path); !m.ok()) refused(m.error(), path, "transition_matrix");
    if (auto t = transitions_at(path, "walk", 3); !t.ok()) refused(t.error(), path, "transitions_at");
    EXPECT_EQ(std::to_string(std::hash<std::string>{}(slurp(path))), before) << "a reader changed the file after: " << sql;
    // Writers (prune and add rebuild every table from the clips and candidates) refuse and leave
    // the file, or write a database that reads back whole.
    for (int w = 0; w < 2; ++w) {
      const std::string copy = path + (w ? ".add" : ".prune");
      fs::copy_file(path, copy, fs::copy_options::overwrite_existing);
      auto r = w ? add_to_database(copy, {extra + "/walk_again.bvh"}) : prune_database(copy, 0.3);
      if (writers_only) {
        EXPECT_FALSE(r.ok()) << (w ? "add" : "prune") << " accepted: " << sql;
      }
      if (!r.ok()) {
        refused(r.error(), copy, w ? "add" : "prune");
        EXPECT_EQ(std::to_string(std::hash<std::string>{}(slurp(copy))), before) << (w ? "add" : "prune") << " changed the file it refused after: " << sql;
      } else {
        EXPECT_TRUE(load_database(copy).ok()) << (w ? "add" : "prune") << " wrote a database that does not read after: " << sql;
      }
    }
  }
}

// Two writers, 20 rounds each, and readers looping meanwhile (issue 17: two `segue add` both
// reported success and the file held the clips of one): every clip a writer added is in the final
// database, and no reader ever sees a damaged or half-replaced file.
TEST(MotionDatabase, ConcurrentWritersLoseNothingAndReadersSeeWholeFiles) {
  const std::string dir = test::temp_path("segue_db_concurrent");
  fs::remove_all(dir);
  fs::create_directories(dir);
  const Skeleton skel = sample_humanoid();
  auto specs = builtin_sample_specs();
  const int rounds = 20;
  std::vector<std::string> clips[2];
  for (int w = 0; w < 2; ++w)
    for (int r = 0; r < rounds; ++r) {
      LocomotionSpec s = specs[(w * rounds + r) % static_cast<int>(specs.size())];
      s.seconds = 0.7;
      const std::string p = dir + "/w" + std::to_string(w) + "_" + std::to_string(r) + ".bvh";
      ASSERT_TRUE(save_bvh(bvh_from_motion(skel, generate_locomotion(skel, s, 15)), p).ok());
      clips[w].push_back(p);
    }
  const std::string db = dir + "/shared.sqlite";
  ASSERT_TRUE(build_database(db, {sample_dir() + "/walk.bvh", sample_dir() + "/run.bvh"}).ok());
  // The writers are processes, as two `segue add` would be.
  pid_t pids[2];
  for (int w = 0; w < 2; ++w) {
    pids[w] = ::fork();
    ASSERT_GE(pids[w], 0);
    if (pids[w] == 0) {
      int failed = 0;
      for (const auto& c : clips[w]) failed += add_to_database(db, {c}).ok() ? 0 : 1;
      ::_exit(failed);
    }
  }
  // The reader starts after the forks (a fork copies only the forking thread).
  std::atomic<bool> done{false};
  std::atomic<int> reads{0}, bad_reads{0};
  std::string first_bad;
  std::mutex mu;
  std::thread reader([&] {
    while (!done) {
      auto m = load_database(db);
      ++reads;
      if (!m.ok()) {
        ++bad_reads;
        std::lock_guard<std::mutex> l(mu);
        if (first_bad.empty()) first_bad = m.error().to_string();
      }
    }
  });
  int failures = 0;
  for (pid_t p : pids) {
    int status = 0;
    ::waitpid(p, &status, 0);
    failures += WIFEXITED(status) ? WEXITSTATUS(status) : 100;
  }
  done = true;
  reader.join();
  EXPECT_EQ(failures, 0);
  auto info = read_database_info(db);
  ASSERT_TRUE(info.ok()) << info.error().to_string();
  EXPECT_EQ(info->clips.size(), 2u + 2u * rounds);
  for (int w = 0; w < 2; ++w)
    for (int r = 0; r < rounds; ++r) {
      const std::string name = "w" + std::to_string(w) + "_" + std::to_string(r);
      EXPECT_NE(std::find(info->clips.begin(), info->clips.end(), name), info->clips.end()) << name << " was lost";
    }
  EXPECT_EQ(bad_reads, 0) << first_bad;
  std::printf("2 writers x %d adds, %d reads while they ran, %d refused\n", rounds, reads.load(), bad_reads.load());
}

// Outputs through symlinks replace the target and keep the link; devices and FIFOs are refused,
// never replaced by a regular file; a dead writer's temporary file goes on the next write.
TEST(MotionDatabase, SpecialOutputsAndStaleTemporaries) {
  const std::string dir = test::temp_path("segue_db_special");
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string real = dir + "/real.sqlite", link = dir + "/link.sqlite";
  fs::create_symlink("real.sqlite", link);
  ASSERT_TRUE(build_database(link, {sample_dir() + "/walk.bvh"}).ok());
  EXPECT_TRUE(fs::is_symlink(link));
  EXPECT_TRUE(fs::is_regular_file(real));
  EXPECT_TRUE(load_database(link).ok());
  const std::string fifo = dir + "/fifo.sqlite";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  auto f = build_database(fifo, {sample_dir() + "/walk.bvh"});
  ASSERT_FALSE(f.ok());
  EXPECT_NE(f.error().message.find("pipe"), std::string::npos) << f.error().message;
  EXPECT_TRUE(fs::is_fifo(fifo));
  // Reading one returns at once (it blocked every database command for ever).
  auto lf = load_database(fifo);
  ASSERT_FALSE(lf.ok());
  EXPECT_NE(lf.error().message.find("pipe"), std::string::npos) << lf.error().message;
  EXPECT_FALSE(read_database_info(fifo).ok());
  EXPECT_FALSE(write_file_atomic(fifo, "x").ok());
  EXPECT_TRUE(fs::is_fifo(fifo));
  if (fs::exists("/dev/full")) {
    EXPECT_FALSE(write_file_atomic("/dev/full", "x").ok());
    EXPECT_TRUE(fs::is_character_file("/dev/full"));
  }
  // A writer killed mid-write left real.sqlite.tmp-PID (PID no longer running): removed.
  pid_t gone = ::fork();
  if (gone == 0) ::_exit(0);
  ::waitpid(gone, nullptr, 0);
  const std::string stale = real + ".tmp-" + std::to_string(gone);
  std::ofstream(stale) << "half a database";
  ASSERT_TRUE(add_to_database(link, {sample_dir() + "/run.bvh"}).ok());
  EXPECT_FALSE(fs::exists(stale));
  // A private database stays private when a write replaces it (it became 0644 before).
  ASSERT_EQ(::chmod(real.c_str(), 0600), 0);
  ASSERT_TRUE(add_to_database(link, {sample_dir() + "/idle.bvh"}).ok());
  struct stat st {};
  ASSERT_EQ(::stat(real.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 07777, 0600u);
}

// A valid database on read-only media reads (issue 17: "not a segue motion database", as WAL mode
// wants DB-shm beside the file). Needs a read-only file system: a tmpfs remounted read-only, when
// this process may mount one.
TEST(MotionDatabase, ReadsFromReadOnlyMedia) {
  if (::geteuid() != 0) GTEST_SKIP() << "mounting a read-only file system needs root";
  const std::string dir = test::temp_path("segue_db_readonly");
  fs::create_directories(dir);
  if (std::system(("mount -t tmpfs -o size=32m tmpfs '" + dir + "' 2>/dev/null").c_str()) != 0) GTEST_SKIP() << "cannot mount a tmpfs here";
  const std::string db = dir + "/db.sqlite";
  const bool built = build_database(db, {sample_dir() + "/walk.bvh", sample_dir() + "/run.bvh"}).ok();
  const bool ro = std::system(("mount -o remount,ro '" + dir + "' 2>/dev/null").c_str()) == 0;
  auto m = load_database(db);
  auto i = read_database_info(db);
  auto t = transitions_at(db, "walk", 3);
  std::system(("umount '" + dir + "' 2>/dev/null").c_str());
  ASSERT_TRUE(built);
  if (!ro) GTEST_SKIP() << "cannot remount read-only here";
  EXPECT_TRUE(m.ok()) << m.error().to_string();
  EXPECT_TRUE(i.ok()) << i.error().to_string();
  EXPECT_TRUE(t.ok()) << t.error().to_string();
}

// The clip-pair state grows with the square of the clips: too many clips for the memory budget
// are refused before any file is read (100,000 clips failed after 29 s, issue 31).
TEST(MotionDatabase, TooManyClipsAreRefusedBeforeReading) {
  const std::string dir = test::temp_path("segue_db_many_clips");
  fs::create_directories(dir);
  for (int k = 0; k < 300; ++k) fs::copy_file(sample_dir() + "/walk.bvh", dir + "/w" + std::to_string(k) + ".bvh", fs::copy_options::overwrite_existing);
  ::setenv("SEGUE_MEMORY_LIMIT", "0.001", 1);  // 1 MB: 300 clips need about 5 MB of pair state
  auto r = build_database(test::temp_path("segue_db_many.sqlite"), {dir});
  ::unsetenv("SEGUE_MEMORY_LIMIT");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("300 clips"), std::string::npos) << r.error().message;
  EXPECT_FALSE(fs::exists(test::temp_path("segue_db_many.sqlite")));
}
