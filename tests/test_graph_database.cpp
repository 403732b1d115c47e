// The motion database file: build, read back, query, refuse foreign files, survive kills.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <random>
#include <sstream>

#include "segue/graph/database.h"
#include "segue/io/bvh.h"
#include "segue/io/motion.h"
#include "segue/sample/locomotion.h"
#include "test_util.h"

using namespace segue;
namespace fs = std::filesystem;

namespace {
std::string sample_dir() {
  static const std::string dir = [] {
    const std::string d = ::testing::TempDir() + "/segue_db_samples";
    fs::remove_all(d);
    fs::create_directories(d);
    const Skeleton s = sample_humanoid();
    for (const auto& spec : builtin_sample_specs())
      if (!save_bvh(bvh_from_motion(s, generate_locomotion(s, spec, 30)), d + "/" + spec.name + ".bvh").ok()) std::abort();
    return d;
  }();
  return dir;
}
std::string slurp(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
}  // namespace

TEST(MotionDatabase, BuildReadAndQuery) {
  const std::string db = ::testing::TempDir() + "/segue_db_a.sqlite";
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
  const std::string p = ::testing::TempDir() + "/segue_db_foreign.sqlite";
  std::ofstream(p) << "precious, not a database";
  auto b = build_database(p, {sample_dir()});
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.error().message.find("not a segue motion database"), std::string::npos);
  EXPECT_EQ(slurp(p), "precious, not a database");
  EXPECT_FALSE(read_database_info(::testing::TempDir() + "/nothing.sqlite").ok());
}

TEST(MotionDatabase, NoRetargetNeedsOneSkeleton) {
  const std::string db = ::testing::TempDir() + "/segue_db_nr.sqlite";
  fs::remove(db);
  DatabaseOptions o;
  o.retarget = false;
  auto same = build_database(db, {sample_dir() + "/walk.bvh", sample_dir() + "/run.bvh"}, o);
  ASSERT_TRUE(same.ok()) << same.error().to_string();
  EXPECT_EQ(same->definition, "");
  // A renamed joint makes another skeleton.
  const std::string odd = ::testing::TempDir() + "/segue_db_odd.bvh";
  std::string t = slurp(sample_dir() + "/idle.bvh");
  t.replace(t.find("JOINT Spine"), 11, "JOINT Torso");
  std::ofstream(odd) << t;
  auto r = build_database(db, {sample_dir() + "/walk.bvh", odd}, o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("'Spine' vs 'Torso'"), std::string::npos) << r.error().message;
}

TEST(MotionDatabase, AFailedOrKilledBuildLeavesTheOldDatabase) {
  const std::string db = ::testing::TempDir() + "/segue_db_kill.sqlite";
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
  const std::string other = ::testing::TempDir() + "/segue_db_new.sqlite";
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
