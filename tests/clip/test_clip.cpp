// clip/clip.h: frames x joints arrays, frame-major and contiguous; duration; the assert on
// out-of-range indexes (a programmer mistake) where asserts are on.
#include <gtest/gtest.h>

#include "segue/base/allocator.h"
#include "segue/base/assert.h"
#include "segue/clip/clip.h"

using namespace segue;

TEST(Clip, FramesAreContiguousAndFrameMajor) {
  Clip c(3, 4, 0.04);
  EXPECT_EQ(c.num_joints(), 3);
  EXPECT_EQ(c.num_frames(), 4);
  EXPECT_DOUBLE_EQ(c.duration(), 0.12);
  // Joint k of frame f sits right after joint k-1; frame f+1 right after frame f's last joint.
  EXPECT_EQ(&c.rotation(1, 0), &c.rotation(0, 2) + 1);
  EXPECT_EQ(&c.translation(2, 1), c.translations(2).data() + 1);
  EXPECT_EQ(c.rotations(3).size(), 3u);
  c.translation(2, 1) = Vec3{1, 2, 3};
  EXPECT_EQ(c.translations(2)[1], (Vec3{1, 2, 3}));
  EXPECT_EQ(c.byte_size(), 12 * (sizeof(Quat) + sizeof(Vec3)));
  EXPECT_EQ(Clip(3, 1, 0.04).duration(), 0.0);
  EXPECT_EQ(Clip().num_frames(), 0);
}

#if defined(SEGUE_ENABLE_ASSERTS) && GTEST_HAS_DEATH_TEST
TEST(ClipDeathTest, AnOutOfRangeFrameIsAProgrammerMistake) {
  const Clip c(2, 2, 0.1);
  EXPECT_DEATH((void)c.rotation(2, 0), "clip index out of range");
}
#endif

TEST(Allocator, KeepingFreedMemoryLeavesAllocationWorking) {
  keep_freed_memory();
  std::vector<Clip> clips;
  for (int i = 0; i < 4; ++i) clips.emplace_back(50, 2000, 1.0 / 30);  // ~19 MB each, under the 32 MiB heap limit
  clips.clear();
  Clip again(50, 2000, 1.0 / 30);
  again.rotation(1999, 49) = Quat{};
  EXPECT_EQ(again.num_frames(), 2000);
}
