#include "segue/clip/edit.h"
#include "segue/clip/fk.h"
#include "test_util.h"

using namespace segue;

namespace {
Skeleton chain() {
  SkeletonBuilder b;
  const int r = b.add_joint("root", -1, {0, 0, 0});
  const int a = b.add_joint("a", r, {0, 10, 0});
  b.add_joint("b", a, {0, 5, 0});
  b.add_end_site(2, {1, 0, 0});
  return std::move(b.build()).value();
}
}  // namespace

TEST(Fk, ChainWorldPositionsAndEndSite) {
  const Skeleton s = chain();
  Clip c(3, 1, 1.0 / 30);
  c.translation(0, 0) = {1, 2, 3};
  c.translation(0, 1) = {0, 10, 0};
  c.translation(0, 2) = {0, 5, 0};
  c.rotation(0, 1) = quat_from_axis_angle({0, 0, 1}, kPi / 2);  // +Y -> -X below joint a
  std::vector<Quat> wr(3);
  std::vector<Vec3> wp(3), ep(1);
  fk_frame(s, c.rotations(0), c.translations(0), wr, wp);
  fk_end_sites(s, wr, wp, ep);
  EXPECT_NEAR(length(wp[1] - Vec3{1, 12, 3}), 0, 1e-12);
  EXPECT_NEAR(length(wp[2] - Vec3{-4, 12, 3}), 0, 1e-12);
  EXPECT_NEAR(length(ep[0] - Vec3{-4, 13, 3}), 0, 1e-12);  // end site offset +X turned to +Y
}

TEST(Fk, BoundsCoverEndSites) {
  const Skeleton s = chain();
  Clip c(3, 0, 1.0 / 30);
  const Bounds b = motion_bounds(s, c);  // rest pose
  EXPECT_DOUBLE_EQ(b.max.y, 15.0);
  EXPECT_DOUBLE_EQ(b.max.x, 1.0);
}

TEST(ClipEdit, SliceResampleScale) {
  Clip c(1, 5, 0.1);
  for (int f = 0; f < 5; ++f) {
    c.rotation(f, 0) = quat_from_axis_angle({0, 1, 0}, 0.1 * f);
    c.translation(f, 0) = {static_cast<double>(f), 0, 0};
  }
  const Clip s = clip_slice(c, 1, 4);
  ASSERT_EQ(s.num_frames(), 3);
  EXPECT_EQ(s.translation(0, 0).x, 1.0);
  const Clip r = clip_resample(c, 0.05);  // 0.4 s span at 20 fps: 9 frames
  ASSERT_EQ(r.num_frames(), 9);
  EXPECT_NEAR(r.translation(1, 0).x, 0.5, 1e-12);
  EXPECT_LT(quat_angle_between(r.rotation(3, 0), quat_from_axis_angle({0, 1, 0}, 0.15)), 1e-12);
  EXPECT_NEAR(r.translation(8, 0).x, 4.0, 1e-12);
  const Clip down = clip_resample(c, 0.2);
  ASSERT_EQ(down.num_frames(), 3);
  EXPECT_NEAR(down.translation(2, 0).x, 4.0, 1e-12);
  Clip k = c;
  clip_scale(k, 2.0);
  EXPECT_EQ(k.translation(3, 0).x, 6.0);
}
