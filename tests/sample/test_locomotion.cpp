// The built-in sample motions: valid skeleton, feet that really plant, plausible heights.
#include "segue/clip/fk.h"
#include "segue/io/bvh.h"
#include "segue/io/motion.h"
#include "segue/sample/locomotion.h"
#include "test_util.h"

using namespace segue;

TEST(Sample, HumanoidSkeleton) {
  const Skeleton s = sample_humanoid();
  EXPECT_EQ(s.num_joints(), 21);
  EXPECT_EQ(s.num_end_sites(), 5);
  for (const char* n : {"Hips", "Spine", "Chest", "Neck", "Head", "LeftShoulder", "RightElbow", "LeftHip", "RightKnee", "LeftAnkle", "RightToe"})
    EXPECT_GE(s.find(n), 0) << n;
}

TEST(Sample, PlantedFeetDoNotSlideAndStayOnTheGround) {
  const Skeleton s = sample_humanoid();
  const double fps = 30;
  for (const auto& spec : builtin_sample_specs()) {
    const Clip c = generate_locomotion(s, spec, fps);
    ASSERT_EQ(c.num_frames(), static_cast<int>(std::lround(spec.seconds * fps)));
    const auto contacts = locomotion_contacts(spec, fps, c.num_frames());
    int planted_pairs = 0;
    double worst_slide = 0, lowest = 1e9;
    for (int f = 0; f < c.num_frames(); ++f) {
      const auto p = fk_positions(s, c, f);
      for (const Vec3& q : p) lowest = std::min(lowest, q.y);
      if (f == 0) continue;
      const auto prev = fk_positions(s, c, f - 1);
      for (int side = 0; side < 2; ++side) {
        if (!contacts[f][side] || !contacts[f - 1][side]) continue;
        const int ankle = s.find(side == 0 ? "LeftAnkle" : "RightAnkle");
        const int toe = s.find(side == 0 ? "LeftToe" : "RightToe");
        worst_slide = std::max({worst_slide, length(p[ankle] - prev[ankle]), length(p[toe] - prev[toe])});
        ++planted_pairs;
      }
    }
    EXPECT_GT(planted_pairs, c.num_frames() / 3) << spec.name;
    EXPECT_LT(worst_slide, 1e-6) << spec.name << ": a planted foot moved (cm per frame)";
    EXPECT_GT(lowest, -1e-6) << spec.name << ": a joint went below the ground";
    EXPECT_LT(lowest, 0.5) << spec.name << ": the toes should touch the ground";
  }
}

TEST(Sample, TravelsAtTheRequestedSpeedAndTurns) {
  const Skeleton s = sample_humanoid();
  for (const auto& spec : builtin_sample_specs()) {
    const Clip c = generate_locomotion(s, spec, 30);
    const Vec3 a = c.translation(0, 0), b = c.translation(c.num_frames() - 1, 0);
    const double chord = length(Vec3{b.x - a.x, 0, b.z - a.z});
    if (spec.speed == 0) {
      EXPECT_LT(chord, 10) << spec.name;
    } else if (spec.turn_rate == 0) {
      EXPECT_NEAR(chord / c.duration(), spec.speed, 0.05 * spec.speed) << spec.name;
    } else {
      // Left turns curve toward +X (left of +Z), right turns toward -X.
      EXPECT_GT((b.x - a.x) * spec.turn_rate, 0) << spec.name;
    }
  }
}

TEST(Sample, WritesReadableBvh) {
  const Skeleton s = sample_humanoid();
  const auto specs = builtin_sample_specs();
  const Clip c = generate_locomotion(s, specs[0], 30);
  auto d = parse_bvh(write_bvh(bvh_from_motion(s, c)), "walk.bvh");
  ASSERT_TRUE(d.ok()) << d.error().to_string();
  auto m = motion_from_bvh(*d);
  ASSERT_TRUE(m.ok());
  for (int f = 0; f < c.num_frames(); f += 17) {
    const auto a = fk_positions(s, c, f), b = fk_positions(m->skeleton, m->clip, f);
    for (std::size_t j = 0; j < a.size(); ++j) EXPECT_LT(length(a[j] - b[j]), 1e-9);
  }
}
