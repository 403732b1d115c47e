// synth/ground.h: placements on the ground form a group (compose, inverse), rotate about a point,
// and a jump's placement carries the root to where the motion was going.
#include <gtest/gtest.h>

#include <cmath>

#include "segue/database/database.h"
#include "segue/synth/ground.h"
#include "test_util.h"

using namespace segue;

namespace {
void expect_near(const Ground& a, const Ground& b, double eps = 1e-12) {
  EXPECT_NEAR(std::remainder(a.yaw - b.yaw, 2 * M_PI), 0.0, eps);
  EXPECT_NEAR(a.x, b.x, eps);
  EXPECT_NEAR(a.z, b.z, eps);
}
}  // namespace

TEST(Ground, ComposeAndInverseFormAGroup) {
  const Ground a{0.7, 3, -2}, b{-2.1, 0.5, 4};
  expect_near(compose(a, inverse(a)), Ground{});
  expect_near(compose(inverse(a), a), Ground{});
  const Vec3 p{1, 5, 2};
  const Vec3 ab = apply(compose(a, b), p), a_b = apply(a, apply(b, p));
  EXPECT_NEAR(ab.x, a_b.x, 1e-12);
  EXPECT_NEAR(ab.z, a_b.z, 1e-12);
  EXPECT_EQ(apply(a, p).y, 5);  // height is never touched
}

TEST(Ground, RotationAboutAPointKeepsThePoint) {
  const Ground r = rotation_about(2, 3, 1.1);
  const Vec3 c = apply(r, Vec3{2, 0, 3});
  EXPECT_NEAR(c.x, 2, 1e-12);
  EXPECT_NEAR(c.z, 3, 1e-12);
  const Vec3 q = apply(r, Vec3{3, 0, 3});  // one unit away stays one unit away
  EXPECT_NEAR(std::hypot(q.x - 2, q.z - 3), 1, 1e-12);
}

TEST(Ground, AJumpPlacesTheTargetFrameWhereTheMotionWasGoing) {
  const std::string dir = test::write_sample_clips("ground");
  ASSERT_TRUE(build_database(dir + "/db.sqlite", {dir}).ok());
  auto db = load_database(dir + "/db.sqlite");
  ASSERT_TRUE(db.ok()) << db.error().to_string();
  const DatabaseRows rows(*db);
  const Ground m{0.4, 10, -5};
  const int from = rows.first(0) + 20, to = rows.first(1) + 7;
  const Ground j = rows.jump(m, from, to);
  // The target row, placed by the jump, sits where `from`'s next frame would have been.
  expect_near(compose(j, rows.ground(to)), compose(m, rows.ground_after(from)), 1e-9);
  // Playing on is a jump from a row to its successor with no change of placement.
  ASSERT_TRUE(rows.next_in_clip(from));
  expect_near(rows.jump(m, from, from + 1), m, 1e-9);
}
