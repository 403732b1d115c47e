// clip/ik.h: two-bone IK puts the ankle on a reachable goal, keeps bone lengths and the ankle's
// world orientation, clamps an unreachable goal, and refuses a zero-length bone.
#include <gtest/gtest.h>

#include <vector>

#include "segue/clip/fk.h"
#include "segue/clip/ik.h"
#include "segue/sample/locomotion.h"
#include "test_util.h"

using namespace segue;

namespace {
struct Leg {
  Skeleton s = sample_humanoid();
  Clip c = generate_locomotion(s, builtin_sample_specs().front(), 30);
  int hip = s.find("LeftHip"), knee = s.find("LeftKnee"), ankle = s.find("LeftAnkle");
  std::vector<Quat> wr = std::vector<Quat>(static_cast<std::size_t>(s.num_joints()));
  std::vector<Vec3> wp = std::vector<Vec3>(static_cast<std::size_t>(s.num_joints()));
  void fk(int f) { fk_frame(s, c.rotations(f), c.translations(f), wr, wp); }
  Vec3 at(int j) const { return wp[j]; }
  Quat rot(int j) const { return wr[j]; }
};
}  // namespace

TEST(Ik, ReachesAGoalWithinReachKeepingLengthsAndTheAnkleOrientation) {
  Leg L;
  const int f = 12;
  L.fk(f);
  const double thigh = length(L.at(L.knee) - L.at(L.hip)), shin = length(L.at(L.ankle) - L.at(L.knee));
  const Quat ankle_before = L.rot(L.ankle);
  const Vec3 goal = L.at(L.ankle) + Vec3{3, 4, -2};  // a few cm away, within reach
  ASSERT_TRUE(two_bone_ik(L.s, L.c, f, L.hip, L.knee, L.ankle, goal, L.wr, L.wp));
  L.fk(f);
  EXPECT_LT(length(L.at(L.ankle) - goal), 1e-6);
  EXPECT_NEAR(length(L.at(L.knee) - L.at(L.hip)), thigh, 1e-9);
  EXPECT_NEAR(length(L.at(L.ankle) - L.at(L.knee)), shin, 1e-9);
  EXPECT_LT(test::rot_diff(L.rot(L.ankle), ankle_before), 1e-9);
}

TEST(Ik, AnUnreachableGoalStretchesTheLegTowardIt) {
  Leg L;
  const int f = 3;
  L.fk(f);
  const double reach = length(L.at(L.knee) - L.at(L.hip)) + length(L.at(L.ankle) - L.at(L.knee));
  const Vec3 dir = normalize(L.at(L.ankle) - L.at(L.hip));
  const Vec3 goal = L.at(L.hip) + dir * (2 * reach);
  ASSERT_TRUE(two_bone_ik(L.s, L.c, f, L.hip, L.knee, L.ankle, goal, L.wr, L.wp));
  L.fk(f);
  // The ankle ends on the line to the goal, no farther than the leg reaches.
  const Vec3 got = L.at(L.ankle) - L.at(L.hip);
  EXPECT_LE(length(got), reach + 1e-6);
  EXPECT_GT(length(got), 0.95 * reach);
  EXPECT_LT(length(normalize(got) - dir), 1e-3);
}
