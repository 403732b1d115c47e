// Annotations (database/tags.h): sidecars at build, segue tag, exclude and no-enter in the graph,
// --tags and cost factors in synthesis and steering.
#include "segue/database/tags.h"

#include <filesystem>
#include <fstream>
#include <set>

#include <sqlite3.h>

#include "segue/synth/steering.h"
#include "segue/synth/synthesizer.h"
#include "test_util.h"

using namespace segue;
namespace fs = std::filesystem;

namespace {
// The sample clips with a sidecar for walk: frames 100..150 excluded, 200..239 no-enter.
std::string tagged_samples(const std::string& name) {
  const std::string dir = test::write_sample_clips(name);
  std::ofstream(dir + "/walk.tags.json") << R"({"tags": [{"frames": [100, 150], "tag": "exclude"}, {"frames": [200, 239], "tag": "no-enter"}]})";
  return dir;
}
int row_of(const MotionDatabase& db, const std::string& clip, int frame) { return db.info.clip_first_row[find_clip(db.info.clips, clip)] + frame; }
}  // namespace

TEST(Tags, SidecarsAreReadAtBuildAndKeptByAdd) {
  const std::string dir = tagged_samples("tags_sidecar");
  const std::string db = dir + "/db.sqlite";
  // Built from all but idle, then idle added: equal to a build of all five (tags included).
  std::vector<std::string> first;
  for (const char* c : {"run", "walk", "walk_turn_left", "walk_turn_right"}) first.push_back(dir + "/" + c + ".bvh");
  ASSERT_TRUE(build_database(db, first).ok());
  auto added = add_to_database(db, {dir + "/idle.bvh"});
  ASSERT_TRUE(added.ok()) << added.error().to_string();
  auto tags = read_tags(db);
  ASSERT_TRUE(tags.ok()) << tags.error().to_string();
  ASSERT_EQ(tags->size(), 2u);
  EXPECT_EQ((*tags)[0].clip, "walk");
  EXPECT_EQ((*tags)[0].first, 100);
  EXPECT_EQ((*tags)[0].last, 150);
  EXPECT_EQ((*tags)[0].tag, "exclude");
  EXPECT_EQ((*tags)[1].tag, "no-enter");
  const std::string full = dir + "/full.sqlite";
  std::vector<std::string> all = first;
  all.push_back(dir + "/idle.bvh");
  auto f = build_database(full, all);
  ASSERT_TRUE(f.ok());
  EXPECT_EQ(f->transitions, added->transitions);
  EXPECT_EQ(f->frames_in_largest, added->frames_in_largest);
  // The graph obeys them: nothing leaves or lands in excluded frames, nothing lands in no-enter ones,
  // and excluded frames are outside the component.
  auto m = load_database(db);
  ASSERT_TRUE(m.ok());
  const int ex0 = row_of(*m, "walk", 100), ex1 = row_of(*m, "walk", 150), ne0 = row_of(*m, "walk", 200), ne1 = row_of(*m, "walk", 239);
  for (const Transition& t : m->transitions) {
    EXPECT_FALSE(t.from >= ex0 && t.from <= ex1);
    EXPECT_FALSE(t.to >= ex0 && t.to <= ex1);
    EXPECT_FALSE(t.to >= ne0 && t.to <= ne1);
  }
  for (int r = ex0; r <= ex1; ++r) EXPECT_NE(m->component[r], 0);
  // Without the sidecar the same frames do take transitions (so the rules above are not vacuous).
  fs::remove(dir + "/walk.tags.json");
  const std::string plain = dir + "/plain.sqlite";
  ASSERT_TRUE(build_database(plain, all).ok());
  auto p = load_database(plain);
  ASSERT_TRUE(p.ok());
  int into_excluded = 0, into_no_enter_before = 0;
  for (const Transition& t : p->transitions) {
    into_excluded += t.to >= ex0 && t.to <= ex1;
    into_no_enter_before += t.to >= ne0 && t.to <= ne1;
  }
  EXPECT_GT(into_excluded, 0);
  EXPECT_GT(into_no_enter_before, 0);
}

TEST(Tags, BadSidecarsAreRefusedWithWhereAndWhat) {
  const std::string dir = test::write_sample_clips("tags_bad");
  const std::string db = dir + "/db.sqlite";
  std::ofstream(dir + "/run.tags.json") << "{\"tags\": [{\"frames\": [0, 10], \"tag\": \"a\"},\n  {\"frames\": [5 6]}]}";
  auto r = build_database(db, {dir});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().file.find("run.tags.json"), std::string::npos);
  EXPECT_EQ(r.error().line, 2);
  EXPECT_GT(r.error().column, 0);
  std::ofstream(dir + "/run.tags.json") << R"({"tags": [{"frames": [0, 1000], "tag": "a"}]})";
  r = build_database(db, {dir});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("frames 0..1000 are not in run.bvh (frames 0..149)"), std::string::npos) << r.error().message;
  std::ofstream(dir + "/run.tags.json") << R"({"tags": [{"frames": [0, 10], "tag": "no;way"}]})";
  r = build_database(db, {dir});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("only letters"), std::string::npos) << r.error().message;
  EXPECT_FALSE(fs::exists(db));
}

TEST(Tags, TagCommandAddsMergesAndRemoves) {
  const std::string dir = test::write_sample_clips("tags_command");
  const std::string db = dir + "/db.sqlite";
  ASSERT_TRUE(build_database(db, {dir}).ok());
  ASSERT_TRUE(tag_database(db, {"walk", 10, 20, "slow"}).ok());
  ASSERT_TRUE(tag_database(db, {"walk", 21, 30, "slow"}).ok());  // touching: merged
  ASSERT_TRUE(tag_database(db, {"walk.bvh", 50, 60, "slow"}).ok());
  auto t = read_tags(db);
  ASSERT_TRUE(t.ok());
  ASSERT_EQ(t->size(), 2u);
  EXPECT_EQ((*t)[0].first, 10);
  EXPECT_EQ((*t)[0].last, 30);
  ASSERT_TRUE(tag_database(db, {"walk", 15, 55, "slow"}, true).ok());  // cuts both
  t = read_tags(db);
  ASSERT_EQ(t->size(), 2u);
  EXPECT_EQ((*t)[0].last, 14);
  EXPECT_EQ((*t)[1].first, 56);
  EXPECT_EQ((*t)[1].last, 60);
  auto bad = tag_database(db, {"walk", 230, 300, "slow"});
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("frames 0:240"), std::string::npos);
  EXPECT_FALSE(tag_database(db, {"wlak", 0, 1, "slow"}).ok());
  EXPECT_FALSE(tag_database(db, {"walk", 0, 1, ""}).ok());
  // A damaged tags row is refused, naming the table.
  sqlite3* h = nullptr;
  ASSERT_EQ(sqlite3_open(db.c_str(), &h), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(h, "UPDATE tags SET last_frame = 9999", nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(h);
  auto m = load_database(db);
  ASSERT_FALSE(m.ok());
  EXPECT_NE(m.error().message.find("damaged tags table"), std::string::npos) << m.error().message;
}

// 1,000 random walks (and steering) never play an excluded frame nor jump into a no-enter one.
TEST(Tags, ThousandRandomWalksNeverEnterAnExcludedFrame) {
  const std::string dir = tagged_samples("tags_walks");
  const std::string path = dir + "/db.sqlite";
  ASSERT_TRUE(build_database(path, {dir}).ok());
  auto db = load_database(path);
  ASSERT_TRUE(db.ok());
  const int ex0 = row_of(*db, "walk", 100), ex1 = row_of(*db, "walk", 150), ne0 = row_of(*db, "walk", 200), ne1 = row_of(*db, "walk", 239);
  int near = 0, jumps = 0;
  for (std::uint64_t seed = 1; seed <= 1000; ++seed) {
    SynthOptions o;
    o.seconds = 10;
    o.seed = seed;
    auto r = synthesize(*db, o);
    ASSERT_TRUE(r.ok()) << r.error().to_string();
    for (int row : r->source_row) {
      ASSERT_FALSE(row >= ex0 && row <= ex1) << "seed " << seed << " played an excluded frame";
      near += row >= ex0 - 30 && row < ex0;
    }
    for (std::size_t k = 1; k < r->source_row.size(); ++k)
      if (r->source_row[k] != r->source_row[k - 1] + 1) {
        ++jumps;
        ASSERT_FALSE(r->source_row[k] >= ne0 && r->source_row[k] <= ne1) << "seed " << seed << " jumped into a no-enter frame";
      }
  }
  EXPECT_GT(near, 1000);  // the walks do come close: they leave before the range
  EXPECT_GT(jumps, 1000);
  SteerOptions so;
  auto s = Steering::create(*db, so);
  ASSERT_TRUE(s.ok());
  for (int k = 0; k < 3000; ++k) {
    s->step({k / 300 * 1.3, 1.3});
    const int row = s->stream().row();
    ASSERT_FALSE(row >= ex0 && row <= ex1) << "steering played an excluded frame";
  }
  // Asked to start inside, every mode refuses; base stops before.
  SynthOptions at;
  at.clip = "walk";
  at.start_frame = 120;
  EXPECT_FALSE(synthesize(*db, at).ok());
  at.mode = SynthMode::Base;
  EXPECT_FALSE(synthesize(*db, at).ok());
  at.start_frame = 60;
  auto base = synthesize(*db, at);
  ASSERT_TRUE(base.ok());
  EXPECT_EQ(base->clip.num_frames(), 40);
  EXPECT_TRUE(base->report.cropped);
}

// --tags keeps random walks inside the tagged frames; a cost factor makes a tag's frames rarer.
TEST(Tags, WalksStayInsideTheTaggedFramesAndCostsShiftThem) {
  const std::string dir = test::write_sample_clips("tags_limits");
  const std::string path = dir + "/db.sqlite";
  ASSERT_TRUE(build_database(path, {dir}).ok());
  for (const char* c : {"walk", "walk_turn_left", "walk_turn_right"}) {
    auto info = read_database_info(path);
    ASSERT_TRUE(info.ok());
    const int n = info->clip_frames[find_clip(info->clips, c)];
    ASSERT_TRUE(tag_database(path, {c, 0, n - 1, "walking"}).ok());
  }
  ASSERT_TRUE(tag_database(path, {"walk_turn_left", 0, 179, "left"}).ok());
  auto db = load_database(path);
  ASSERT_TRUE(db.ok());
  std::set<std::string> walking = {"walk", "walk_turn_left", "walk_turn_right"};
  const auto left_share = [&](const TagLimits& limits) {
    long long left = 0, all = 0;
    for (std::uint64_t seed = 1; seed <= 100; ++seed) {
      SynthOptions o;
      o.seconds = 20;
      o.seed = seed;
      o.limits = limits;
      auto r = synthesize(*db, o);
      EXPECT_TRUE(r.ok()) << r.error().to_string();
      if (!r) return -1.0;
      for (int row : r->source_row) {
        const std::string& c = db->info.clips[db->clip_of(row)];
        EXPECT_TRUE(walking.count(c)) << c << " is not tagged walking";
        left += c == "walk_turn_left";
        ++all;
      }
    }
    return static_cast<double>(left) / static_cast<double>(all);
  };
  const double plain = left_share({{"walking"}, {}}), costly = left_share({{"walking"}, {{"left", 20.0}}});
  std::printf("share of frames in walk_turn_left: %.3f; with cost factor 20 on it: %.3f\n", plain, costly);
  EXPECT_LT(costly, plain * 0.7);
  SynthOptions o;
  o.limits.tags = {"runing"};
  auto r = synthesize(*db, o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("no frame of the database has the tag 'runing'"), std::string::npos) << r.error().message;
}
