// io/bvh_document.h: the import form keeps what the file says: declaration order, offsets and
// channel layouts as written, each joint's first value, frame-major values.
#include <gtest/gtest.h>

#include "segue/io/bvh.h"
#include "segue/io/bvh_document.h"

using namespace segue;

TEST(BvhDocument, KeepsTheFilesOwnLayout) {
  const char* text =
      "HIERARCHY\nROOT Hips\n{\n OFFSET 1 2 3\n CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
      " JOINT Chest\n {\n  OFFSET 0 10 0\n  CHANNELS 3 Xrotation Yrotation Zrotation\n  End Site\n  {\n   OFFSET 0 5 0\n  }\n }\n"
      " JOINT Leg\n {\n  OFFSET 4 -10 0\n  CHANNELS 2 Zrotation Xrotation\n  End Site\n  {\n   OFFSET 0 -9 0\n  }\n }\n}\n"
      "MOTION\nFrames: 2\nFrame Time: 0.04\n"
      "1 2 3 10 20 30 1 2 3 7 8\n"
      "4 5 6 40 50 60 4 5 6 9 10\n";
  auto d = parse_bvh(text, "doc.bvh");
  ASSERT_TRUE(d.ok()) << d.error().to_string();
  ASSERT_EQ(d->joints.size(), 3u);
  EXPECT_EQ(d->joints[1].name, "Chest");
  EXPECT_EQ(d->joints[2].parent, 0);
  EXPECT_EQ(d->joints[0].offset.z, 3);
  EXPECT_EQ(d->joints[2].channels.count, 2);
  EXPECT_EQ(d->joints[2].channels[0], Channel::Zrotation);
  EXPECT_EQ(d->joints[0].first_channel, 0);
  EXPECT_EQ(d->joints[1].first_channel, 6);
  EXPECT_EQ(d->joints[2].first_channel, 9);
  EXPECT_EQ(d->num_channels, 11);
  EXPECT_EQ(d->num_frames, 2);
  EXPECT_DOUBLE_EQ(d->frame_time, 0.04);
  ASSERT_EQ(d->end_sites.size(), 2u);
  EXPECT_EQ(d->end_sites[1].parent, 2);
  EXPECT_EQ(d->end_sites[1].offset.y, -9);
  EXPECT_EQ(d->frame(1)[0], 4);  // frame-major
  EXPECT_EQ(d->frame(1)[10], 10);
}
