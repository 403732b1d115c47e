// Mirroring (retarget/mirror.h): a reflection of every pose, not a swap of names.
#include "segue/retarget/mirror.h"

#include <cmath>

#include "segue/clip/contacts.h"
#include "segue/clip/fk.h"
#include "segue/clip/heading.h"
#include "segue/database/database.h"
#include "segue/io/load.h"
#include "segue/sample/locomotion.h"
#include "test_util.h"

using namespace segue;

namespace {
const LocomotionSpec& spec_named(const std::string& name) {
  static const std::vector<LocomotionSpec> specs = builtin_sample_specs();
  for (const auto& s : specs)
    if (s.name == name) return s;
  std::abort();
}
// Heading change over a clip (radians, unwrapped frame to frame).
double total_turn(const Clip& c) {
  double sum = 0;
  for (int f = 1; f < c.num_frames(); ++f) sum += std::remainder(heading_of(c.rotation(f, 0)) - heading_of(c.rotation(f - 1, 0)), 2 * kPi);
  return sum;
}
}  // namespace

TEST(Mirror, PairsAndAxisOfTheHumanoid) {
  const Skeleton s = sample_humanoid();
  auto m = mirror_map(s);
  ASSERT_TRUE(m.ok()) << m.error().to_string();
  EXPECT_EQ(m->axis, 0);  // left is +X
  EXPECT_GE(m->pairs, 8);
  EXPECT_EQ(m->partner[s.find("LeftAnkle")], s.find("RightAnkle"));
  EXPECT_EQ(m->partner[s.find("Hips")], s.find("Hips"));
}

// Every joint's world position in the mirror is the reflection of its partner's in the original,
// and mirroring twice gives the clip back.
TEST(Mirror, PositionsAreReflectedAndTwiceIsTheClip) {
  const Skeleton s = sample_humanoid();
  const Clip c = generate_locomotion(s, spec_named("walk_turn_left"), 30);
  auto m = mirror_map(s);
  ASSERT_TRUE(m.ok());
  const Clip once = mirror_clip(c, *m), twice = mirror_clip(once, *m);
  double worst = 0, back = 0;
  for (int f = 0; f < c.num_frames(); f += 7) {
    const auto p = fk_positions(s, c, f), q = fk_positions(s, once, f);
    for (int j = 0; j < s.num_joints(); ++j) {
      const Vec3 a = p[j], b = q[m->partner[static_cast<std::size_t>(j)]];
      worst = std::max(worst, length(Vec3{-a.x, a.y, a.z} - b));
    }
  }
  for (int f = 0; f < c.num_frames(); ++f)
    for (int j = 0; j < s.num_joints(); ++j) {
      const Quat a = c.rotation(f, j), b = twice.rotation(f, j);
      back = std::max({back, std::fabs(a.w - b.w), std::fabs(a.x - b.x), std::fabs(a.y - b.y), std::fabs(a.z - b.z),
                       length(c.translation(f, j) - twice.translation(f, j))});
    }
  std::printf("mirror: worst joint off its reflected partner %.3g cm; twice vs the clip %.3g\n", worst, back);
  EXPECT_LT(worst, 1e-9);
  EXPECT_EQ(back, 0.0);
}

TEST(Mirror, ALeftTurnTurnsRightByTheSameAngleAndContactsSwapFeet) {
  const Skeleton s = sample_humanoid();
  const Clip c = generate_locomotion(s, spec_named("walk_turn_left"), 30);
  auto m = mirror_map(s);
  ASSERT_TRUE(m.ok());
  const Clip mc = mirror_clip(c, *m);
  const double left = total_turn(c), right = total_turn(mc);
  std::printf("turn: original %.2f degrees, mirrored %.2f degrees\n", left * 180 / kPi, right * 180 / kPi);
  EXPECT_GT(left, 0.5);  // a left turn (positive about +Y)
  EXPECT_NEAR(right, -left, 1e-9);
  const int lf = s.find("LeftAnkle"), rf = s.find("RightAnkle");
  const ContactThresholds th = contact_thresholds(leg_length(s, lf));
  const auto a = foot_contacts(s, c, lf, rf, th), b = foot_contacts(s, mc, lf, rf, th);
  ASSERT_EQ(a.size(), b.size());
  int differ = 0, one_foot = 0;
  for (std::size_t f = 0; f < a.size(); ++f) {
    differ += mirror_contacts(a[f]) != b[f];
    one_foot += a[f] == 1 || a[f] == 2;
  }
  EXPECT_GT(one_foot, 10);  // frames where the swap shows
  EXPECT_EQ(differ, 0);
}

TEST(Mirror, ASkeletonWithoutPairsIsRefused) {
  SkeletonBuilder b;
  b.add_joint("Root", -1, {0, 0, 0});
  b.add_joint("Tail", 0, {0, 0, -10});
  auto s = b.build();
  ASSERT_TRUE(s.ok());
  auto m = mirror_map(*s);
  ASSERT_FALSE(m.ok());
  EXPECT_NE(m.error().message.find("no left/right joint pairs"), std::string::npos);
}

// --mirror at build: each clip and its mirror (NAME_mirror) right after it, contacts swapped, and
// `add` still equals a full build.
TEST(Mirror, DatabaseBuildStoresMirroredClips) {
  const std::string dir = test::write_sample_clips("mirror_db");
  DatabaseOptions o;
  o.mirror = true;
  const std::string db = dir + "/db.sqlite";
  auto b = build_database(db, {dir + "/run.bvh", dir + "/walk_turn_left.bvh"}, o);
  ASSERT_TRUE(b.ok()) << b.error().to_string();
  ASSERT_EQ(b->clips.size(), 4u);
  EXPECT_EQ(b->clips[1], "run_mirror");
  EXPECT_EQ(b->clips[3], "walk_turn_left_mirror");
  auto added = add_to_database(db, {dir + "/walk.bvh"});
  ASSERT_TRUE(added.ok()) << added.error().to_string();
  EXPECT_EQ(added->clips.size(), 6u);
  const std::string full = dir + "/full.sqlite";
  auto f = build_database(full, {dir + "/run.bvh", dir + "/walk_turn_left.bvh", dir + "/walk.bvh"}, o);
  ASSERT_TRUE(f.ok());
  EXPECT_EQ(f->transitions, added->transitions);
  auto m = load_database(db);
  ASSERT_TRUE(m.ok());
  const int a = m->info.clip_first_row[2], mb = m->info.clip_first_row[3];
  for (int k = 0; k < m->info.clip_frames[2]; ++k) EXPECT_EQ(mirror_contacts(m->contacts[a + k]), m->contacts[mb + k]) << "frame " << k;
  // The mirrored left turn turns right.
  EXPECT_LT(total_turn(m->clips[3]), -0.5);
}

// On captured data: the Bandai left turns, mirrored, turn right by the same angle and have
// transitions to the captured right turns. (Not closer ones than the captured left turns have: the
// performer is not symmetric. Mirrored walks are 0.072 from captured walks on average, captured
// walks 0.035 from each other.)
TEST(Mirror, MirroredBandaiLeftTurnsMeetTheRightTurns) {
  const std::vector<std::string> files = test::bandai_dataset2();
  if (files.empty()) GTEST_SKIP() << "shared data absent";
  std::vector<std::string> set;
  for (const auto& f : files)
    if ((f.find("walk-turn-left_normal_00") != std::string::npos || f.find("walk-turn-right_normal_00") != std::string::npos) && set.size() < 40)
      set.push_back(f);
  DatabaseOptions o;
  o.mirror = true;
  const std::string db = test::temp_path("mirror_bandai.sqlite");
  auto b = build_database(db, set, o);
  ASSERT_TRUE(b.ok()) << b.error().to_string();
  auto m = load_database(db);
  ASSERT_TRUE(m.ok());
  long long mirrored_left_to_right = 0, left_to_right = 0;
  double d_mirrored = 0, d_captured = 0;
  for (const Transition& t : m->transitions) {
    const std::string& a = m->info.clips[m->clip_of(t.from)];
    const std::string& c = m->info.clips[m->clip_of(t.to)];
    const bool right_to = c.find("turn-right") != std::string::npos && c.find("_mirror") == std::string::npos;
    if (!right_to || a.find("turn-left") == std::string::npos) continue;
    const bool mirrored = a.find("_mirror") != std::string::npos;
    (mirrored ? mirrored_left_to_right : left_to_right) += 1;
    (mirrored ? d_mirrored : d_captured) += static_cast<double>(t.distance);
  }
  for (std::size_t k = 0; k + 1 < m->clips.size(); k += 2) {
    ASSERT_EQ(m->info.clips[k + 1], m->info.clips[k] + "_mirror");
    EXPECT_NEAR(total_turn(m->clips[k + 1]), -total_turn(m->clips[k]), 1e-9) << m->info.clips[k];
  }
  ASSERT_GT(mirrored_left_to_right, 0);
  ASSERT_GT(left_to_right, 0);
  d_mirrored /= static_cast<double>(mirrored_left_to_right);
  d_captured /= static_cast<double>(left_to_right);
  std::printf("transitions into captured right turns: from mirrored left turns %lld (mean distance %.4f), from captured left turns %lld (%.4f)\n",
              mirrored_left_to_right, d_mirrored, left_to_right, d_captured);
  EXPECT_GT(mirrored_left_to_right, 1000);
  EXPECT_LT(d_mirrored, 2 * d_captured);
}
