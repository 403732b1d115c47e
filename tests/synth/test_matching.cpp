// Motion matching: the feature schema, features, the exact search, the feature table in the
// database and the controller.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "segue/database/database.h"
#include "segue/base/sqlite.h"
#include "segue/clip/units.h"
#include "segue/database/tags.h"
#include "segue/match/features.h"
#include "segue/match/schema.h"
#include "segue/match/search.h"
#include "segue/synth/matching.h"
#include "segue/synth/synthesizer.h"
#include "test_util.h"

namespace segue {
namespace {

// Rows of smooth features (a random walk per dimension, as consecutive frames are), with blocked
// runs, and queries near rows or anywhere.
struct Synthetic {
  int rows = 0, values = 0;
  std::vector<float> f;
  std::vector<std::uint8_t> allowed;
};
Synthetic synthetic(int rows, int values, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> step(0, 0.08f);
  Synthetic s{rows, values, std::vector<float>(static_cast<std::size_t>(rows) * static_cast<std::size_t>(values)),
              std::vector<std::uint8_t>(static_cast<std::size_t>(rows), 1)};
  std::vector<float> x(static_cast<std::size_t>(values), 0);
  for (int r = 0; r < rows; ++r) {
    if (rng() % 400 == 0)  // a new clip: somewhere else
      for (auto& v : x) v = std::normal_distribution<float>(0, 1)(rng);
    for (int j = 0; j < values; ++j) {
      x[j] += step(rng);
      s.f[static_cast<std::size_t>(r) * static_cast<std::size_t>(values) + static_cast<std::size_t>(j)] = x[j];
    }
    if (rng() % 97 == 0)  // a blocked run (a clip's end, an excluded range)
      for (int k = 0; k < 1 + static_cast<int>(rng() % 40) && r + k < rows; ++k) s.allowed[r + k] = 0;
  }
  return s;
}

TEST(MatchIndex, SameAnswerAsBruteForceOnThousandsOfQueries) {
  for (const int values : {5, 27, 40}) {
    const Synthetic s = synthetic(12000, values, 11 + static_cast<std::uint64_t>(values));
    const MatchIndex idx(s.f, values, s.allowed);
    std::mt19937_64 rng(5);
    int jumped = 0;
    for (int q = 0; q < 2000; ++q) {
      const int near = static_cast<int>(rng() % static_cast<std::uint64_t>(s.rows));
      std::vector<float> query(static_cast<std::size_t>(values));
      for (int j = 0; j < values; ++j)
        query[j] = q % 3 == 0 ? std::normal_distribution<float>(0, 1.5f)(rng)
                              : s.f[static_cast<std::size_t>(near) * static_cast<std::size_t>(values) + static_cast<std::size_t>(j)] +
                std::normal_distribution<float>(0, 0.1f)(rng);
      const int cur = static_cast<int>(rng() % static_cast<std::uint64_t>(s.rows));
      const float bias = q % 4 == 0 ? 0.0f : 0.05f;
      const MatchIndex::Match inc = q % 5 == 0 ? MatchIndex::Match{} : MatchIndex::Match{cur, idx.cost(cur, query)};
      const auto a = idx.search(query, bias, cur - 10, cur + 10, inc);
      const auto b = idx.brute_force(query, bias, cur - 10, cur + 10, inc);
      ASSERT_EQ(a.row, b.row) << "query " << q << " values " << values;
      ASSERT_EQ(a.cost, b.cost) << "query " << q;
      if (a.row != inc.row) ++jumped;
      if (a.row >= 0 && a.row != inc.row) {
        EXPECT_TRUE(idx.allowed(a.row));
        EXPECT_TRUE(a.row < cur - 10 || a.row > cur + 10);
      }
    }
    EXPECT_GT(jumped, 700);  // the searches found other rows, not only the incumbent
  }
}

const MotionDatabase& sample_db() {
  static const MotionDatabase db = [] {
    const std::string dir = test::write_sample_clips("segue_match_samples");
    if (!build_database(dir + "/db.sqlite", {dir}).ok()) std::abort();
    return std::move(load_database(dir + "/db.sqlite")).value();
  }();
  return db;
}

TEST(MatchSchema, DefaultJsonRoundTripAndErrors) {
  const MatchSchema d = default_match_schema();
  EXPECT_EQ(d.values(), 27);
  auto back = schema_from_json(schema_to_json(d), "round trip");
  ASSERT_TRUE(back.ok()) << back.error().to_string();
  EXPECT_EQ(*back, d);
  for (const char* bad :
       {R"({"channels": []})", R"({"channels": [{"kind": "pose", "joint": "Hips"}]})", R"({"channels": [{"kind": "position"}]})",
        R"({"channels": [{"kind": "velocity", "joint": "Hips", "weight": -1}]})", R"({"channels": [{"kind": "trajectory_position", "times": [0]}]})",
        R"({"channels": [{"kind": "trajectory_position", "times": [1], "joint": "Hips"}]})", R"({"chanels": []})"}) {
    auto r = schema_from_text(bad, "s.json");
    EXPECT_FALSE(r.ok()) << bad;
    if (!r.ok()) {
      EXPECT_EQ(r.error().file, "s.json");
    }
  }
  auto syntax = schema_from_text("{\n  \"channels\": [,]\n}", "s.json");
  ASSERT_FALSE(syntax.ok());
  EXPECT_EQ(syntax.error().line, 2);
  EXPECT_GT(syntax.error().column, 1);
  MatchSchema typo = d;
  typo.channels[0].joint = "LeftFot";
  auto j = schema_joints(typo, sample_db().skeleton);
  ASSERT_FALSE(j.ok());
  EXPECT_NE(j.error().message.find("LeftFoot"), std::string::npos) << j.error().message;  // the closest name
}

TEST(MatchFeatures, StoredByTheDatabaseAndKeptInStepByAdd) {
  const MotionDatabase& db = sample_db();
  const std::size_t V = static_cast<std::size_t>(db.match_schema.values());
  ASSERT_EQ(db.match_features.size(), static_cast<std::size_t>(db.info.frames) * V);
  // What is stored is what the clips give.
  std::vector<float> fresh;
  const auto joints = std::move(schema_joints(db.match_schema, db.skeleton)).value();
  for (const Clip& c : db.clips) clip_match_features(db.skeleton, c, db.match_schema, joints, fresh);
  EXPECT_EQ(fresh, db.match_features);
  // A straight walk: the trajectory 1 s ahead lies ahead (+Z in the character's frame), facing on.
  const int walk = find_clip(db.info.clips, "walk");
  ASSERT_GE(walk, 0);
  const std::size_t row = static_cast<std::size_t>(db.info.clip_first_row[walk] + 5);
  const float* f = db.match_features.data() + row * V;
  EXPECT_GT(f[15 + 5], 50.0f);  // trajectory position z at 1 s (cm)
  EXPECT_LT(std::fabs(f[15 + 4]), 0.2f * f[15 + 5]);
  EXPECT_NEAR(f[21 + 5], 1.0f, 0.05f);  // facing z at 1 s
  // A file from before the table: the same features, computed on load.
  {
    const std::string old = test::temp_path("match_old.sqlite");
    const std::string dir0 = test::write_sample_clips("segue_match_old");
    ASSERT_TRUE(build_database(old, {dir0}).ok());
    {
      sqlite::Database d;
      ASSERT_TRUE(d.open(old, SQLITE_OPEN_READWRITE, "test").ok());
      ASSERT_TRUE(d.try_exec("DROP TABLE match_features"));
    }
    auto o = load_database(old);
    ASSERT_TRUE(o.ok()) << o.error().to_string();
    EXPECT_EQ(o->match_features, db.match_features);
  }
  // add = build, features too.
  const std::string dir = test::write_sample_clips("segue_match_add");
  std::vector<std::string> all, first;
  for (const auto& e : std::filesystem::directory_iterator(dir)) all.push_back(e.path().string());
  std::sort(all.begin(), all.end());
  first.assign(all.begin(), all.begin() + 2);
  ASSERT_TRUE(build_database(dir + "/a.sqlite", first).ok());
  ASSERT_TRUE(add_to_database(dir + "/a.sqlite", std::vector<std::string>(all.begin() + 2, all.end())).ok());
  ASSERT_TRUE(build_database(dir + "/b.sqlite", all).ok());
  auto a = load_database(dir + "/a.sqlite");
  auto b = load_database(dir + "/b.sqlite");
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->match_features, b->match_features);
  // On demand under another schema: the transitions stay, the features change.
  MatchSchema two;
  two.channels = {{ChannelKind::Velocity, "Hips", {}, 1.0}, {ChannelKind::TrajectoryDirection, "", {-0.5, 0.5}, 2.0}};
  ASSERT_TRUE(set_match_schema(dir + "/b.sqlite", two).ok());
  auto c = load_database(dir + "/b.sqlite");
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->match_schema, two);
  EXPECT_EQ(c->match_features.size(), static_cast<std::size_t>(c->info.frames) * 7);
  EXPECT_EQ(c->transitions.size(), b->transitions.size());
  // add keeps the stored schema.
  ASSERT_TRUE(add_to_database(dir + "/b.sqlite", {test::write_sample_clips("segue_match_add2") + "/walk.bvh"}).ok());
  auto d = load_database(dir + "/b.sqlite");
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d->match_schema, two);
  EXPECT_EQ(d->match_features.size(), static_cast<std::size_t>(d->info.frames) * 7);
  EXPECT_GT(d->info.frames, c->info.frames);
}

TEST(Matching, DeterministicAndNeverPlaysExcludedFrames) {
  const std::string dir = test::write_sample_clips("segue_match_tags");
  const std::string path = dir + "/db.sqlite";
  ASSERT_TRUE(build_database(path, {dir}).ok());
  auto info = read_database_info(path);
  ASSERT_TRUE(info.ok());
  const int walk = find_clip(info->clips, "walk");
  ASSERT_TRUE(tag_database(path, {"walk", 40, 80, "exclude"}, false).ok());
  auto db = load_database(path);
  ASSERT_TRUE(db.ok());
  SynthOptions o;
  o.mode = SynthMode::Match;
  o.seconds = 40;
  for (int k = 0; k < 20; ++k) o.steer.push_back({2.0 * k, (k * 97 % 360) * kPi / 180, k % 3 == 0 ? 3.0 : 1.3});
  auto r1 = synthesize(*db, o), r2 = synthesize(*db, o);
  ASSERT_TRUE(r1.ok()) << r1.error().to_string();
  ASSERT_TRUE(r2.ok());
  EXPECT_EQ(r1->source_row, r2->source_row);
  EXPECT_GT(r1->report.transitions.size(), 10u);
  EXPECT_GT(r1->report.match_searches, 300);
  const int first = info->clip_first_row[walk];
  int near = 0;
  for (const int row : r1->source_row) {
    EXPECT_FALSE(row >= first + 40 && row <= first + 80) << "played excluded row " << row;
    if (row >= first + 20 && row < first + 40) ++near;
  }
  EXPECT_GT(near, 0);  // it came up to the excluded range and jumped away
}

// Switching between graph steering and matching goes on from the same stream: no cut.
TEST(Matching, ContinuesSeamlesslyFromGraphSteering) {
  const MotionDatabase& db = sample_db();
  auto st = Steering::create(db, SteerOptions{});
  ASSERT_TRUE(st.ok()) << st.error().to_string();
  for (int k = 0; k < 60; ++k) st->step({0.5, 1.3});
  auto mm = Matching::create(db, MatchOptions{});
  ASSERT_TRUE(mm.ok()) << mm.error().to_string();
  mm->continue_from(st->stream());
  EXPECT_EQ(mm->stream().row(), st->stream().row());
  const auto root = [](const MotionStream& s) { return s.translations()[0]; };
  const Vec3 before = root(st->stream());
  double largest = 0;
  Vec3 prev = before;
  for (int k = 0; k < 30; ++k) {
    mm->step({1.5, 1.3});
    const Vec3 p = root(mm->stream());
    largest = std::max(largest, length(Vec3{p.x - prev.x, 0, p.z - prev.z}));
    prev = p;
  }
  // At 1.3 m/s and 30 fps a frame moves the root ~4.3 cm (units here: cm); a cut to the origin
  // would move it metres.
  EXPECT_LT(largest, 10.0);
  EXPECT_GT(length(prev - before), 20.0);
}

// The issue's targets, on the shared Bandai set: the scripted requests.
TEST(Matching, BandaiScriptedRequestsSettleFast) {
  const std::vector<std::string> files = test::bandai_dataset2();
  if (files.empty()) GTEST_SKIP() << "shared data absent";
  const std::string path = test::temp_path("match_bandai.sqlite");
  ASSERT_TRUE(build_database(path, files).ok());
  auto db = load_database(path);
  ASSERT_TRUE(db.ok());
  SynthOptions o;
  o.mode = SynthMode::Match;
  o.clip = "dataset-2_walk_normal_001";
  const int turns[] = {45, 90, 135, 180, -45, -90, -135, 180, 90, -90, 45, -45, 135, -135, 90, -90, 180, 45, -135, 90};
  std::vector<int> turn_of = {0};
  double yaw = 0;
  o.steer.push_back({0, 0, 1.3});
  for (const int d : turns) {
    yaw += d * kPi / 180;
    o.steer.push_back({3.0 * static_cast<double>(o.steer.size()), yaw, 1.3});
    turn_of.push_back(std::abs(d));
  }
  for (const double v : {3.5, 1.3}) {  // speed changes: run, then walk again
    o.steer.push_back({3.0 * static_cast<double>(o.steer.size()), yaw, v});
    turn_of.push_back(-1);
  }
  o.seconds = 3.0 * static_cast<double>(o.steer.size());
  for (const bool lock : {false, true}) {
    o.lock_feet = lock;
    auto r = synthesize(*db, o);
    ASSERT_TRUE(r.ok()) << r.error().to_string();
    const SynthReport& p = r->report;
    if (lock) {
      std::printf("locked foot skate %.2f cm/frame\n", p.foot_skate_mean_cm);
      EXPECT_LT(p.foot_skate_mean_cm, 0.5);
      continue;
    }
    // The root's speed over 1/3 s reaches each new speed within 20% in under a second.
    const Clip& out = r->clip;
    const double dt = out.frame_time(), u = standard_metres_per_unit(db->skeleton);
    for (std::size_t i = 1; i < o.steer.size(); ++i) {
      if (turn_of[i] >= 0) continue;
      const int a = static_cast<int>(std::lround(o.steer[i].time / dt)),
                b = i + 1 < o.steer.size() ? static_cast<int>(std::lround(o.steer[i + 1].time / dt)) : out.num_frames();
      int settle = b;
      for (int k = b - 1; k >= a; --k) {
        const Vec3 step = out.translation(k, 0) - out.translation(k - 10, 0);
        if (std::fabs(std::hypot(step.x, step.z) * u / (10 * dt) - o.steer[i].speed) > 0.2 * o.steer[i].speed) break;
        settle = k;
      }
      std::printf("to %.1f m/s: within 20%% after %.2f s\n", o.steer[i].speed, (settle - a) * dt);
      EXPECT_LT((settle - a) * dt, 1.0) << "to " << o.steer[i].speed << " m/s";
    }
    std::vector<double> at90, at180;
    for (std::size_t i = 1; i < p.steer_settle_s.size(); ++i) {
      if (turn_of[i] == 90) at90.push_back(p.steer_settle_s[i]);
      if (turn_of[i] == 180) at180.push_back(p.steer_settle_s[i]);
    }
    std::sort(at90.begin(), at90.end());
    std::sort(at180.begin(), at180.end());
    const double m90 = at90[at90.size() / 2], m180 = at180[at180.size() / 2];
    int over = 0;
    for (const auto& t : p.transitions) over += t.discontinuity > 1.0;
    std::printf("90 degrees: %.2f s median; 180: %.2f s; heading error %.1f deg; %d of %zu switches over 1.0; query %.1f us mean\n", m90, m180,
                p.steer_heading_error_deg, over, p.transitions.size(), p.match_query_us_mean);
    EXPECT_LT(m90, 0.45);
    EXPECT_LT(m180, 0.9);
    EXPECT_LT(p.steer_heading_error_deg, 5);
    EXPECT_LE(over, static_cast<int>(p.transitions.size() / 100));
  }
}

}  // namespace
}  // namespace segue
