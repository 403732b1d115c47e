// BVH document <-> Skeleton + Clip: offset modes, unambiguous output, rotation-order changes.
#include "segue/clip/fk.h"
#include "segue/io/bvh.h"
#include "segue/io/motion.h"
#include "test_util.h"

using namespace segue;

namespace {
BvhDocument doc(const std::string& text) {
  auto r = parse_bvh(text, "m.bvh");
  EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().to_string());
  return r.ok() ? std::move(r).value() : BvhDocument{};
}
const char* kHeader =
    "HIERARCHY\nROOT Hips\n{\nOFFSET 0 100 0\nCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    "JOINT Leg\n{\nOFFSET 10 0 0\nCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    "End Site\n{\nOFFSET 0 -40 0\n}\n}\n}\nMOTION\n";
}  // namespace

TEST(Motion, ReplaceChosenWhenChannelsRepeatOffsets) {
  // Bandai Namco style: every joint's position channels equal its OFFSET.
  const BvhDocument d = doc(std::string(kHeader) + "Frames: 2\nFrame Time: 0.1\n0 99 0 0 0 0 10 0 0 0 0 0\n5 101 0 0 0 0 10 0 0 0 0 0\n");
  BvhImportInfo info;
  auto m = motion_from_bvh(d, OffsetMode::Auto, &info);
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(info.offset_mode, OffsetMode::Replace);
  EXPECT_NE(info.reason.find("replace"), std::string::npos);
  EXPECT_EQ(m->clip.translation(1, 0), (Vec3{5, 101, 0}));
  EXPECT_EQ(m->clip.translation(1, 1), (Vec3{10, 0, 0}));
}

TEST(Motion, AddChosenWhenChannelsAreDisplacements) {
  // Character Creator style: root OFFSET at hip height, small root displacements.
  const BvhDocument d = doc(std::string(kHeader) + "Frames: 2\nFrame Time: 0.1\n0 5 0 0 0 0 0 0 0 0 0 0\n1 -3 2 0 0 0 0 0 0 0 0 0\n");
  BvhImportInfo info;
  auto m = motion_from_bvh(d, OffsetMode::Auto, &info);
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(info.offset_mode, OffsetMode::Add);
  EXPECT_EQ(m->clip.translation(1, 0), (Vec3{1, 97, 2}));
  // Forcing the other reading is honoured.
  auto forced = motion_from_bvh(d, OffsetMode::Replace, &info);
  EXPECT_EQ(info.offset_mode, OffsetMode::Replace);
  EXPECT_EQ(forced->clip.translation(1, 0), (Vec3{1, -3, 2}));
}

TEST(Motion, WrittenDocumentReadsTheSameUnderAddAndReplace) {
  const BvhDocument d = doc(std::string(kHeader) + "Frames: 2\nFrame Time: 0.1\n0 5 0 10 20 30 10 0 0 5 6 7\n1 -3 2 11 21 31 10 0 0 8 9 10\n");
  auto m = motion_from_bvh(d, OffsetMode::Add);
  ASSERT_TRUE(m.ok());
  const BvhDocument out = bvh_from_motion(m->skeleton, m->clip);
  // Root: OFFSET 0 with its full translation in the channels; Leg: constant translation
  // (OFFSET 10 + channel 10 under add) folded into OFFSET.
  EXPECT_EQ(out.joints[0].offset, (Vec3{0, 0, 0}));
  EXPECT_TRUE(out.joints[0].channels.has_position());
  EXPECT_FALSE(out.joints[1].channels.has_position());
  EXPECT_EQ(out.joints[1].offset, (Vec3{20, 0, 0}));
  auto add = motion_from_bvh(out, OffsetMode::Add), rep = motion_from_bvh(out, OffsetMode::Replace);
  for (int f = 0; f < 2; ++f) {
    const auto a = fk_positions(add->skeleton, add->clip, f), r = fk_positions(rep->skeleton, rep->clip, f), o = fk_positions(m->skeleton, m->clip, f);
    for (std::size_t j = 0; j < a.size(); ++j) {
      EXPECT_LT(length(a[j] - r[j]), 1e-12);
      EXPECT_LT(length(a[j] - o[j]), 1e-9);
    }
  }
}

TEST(Motion, AnimatedNonRootTranslationKeepsChannelsWithZeroOffset) {
  const BvhDocument d = doc(std::string(kHeader) + "Frames: 2\nFrame Time: 0.1\n0 100 0 0 0 0 10 0 0 0 0 0\n0 100 0 0 0 0 12 1 0 0 0 0\n");
  auto m = motion_from_bvh(d);
  const BvhDocument out = bvh_from_motion(m->skeleton, m->clip);
  EXPECT_EQ(out.joints[1].offset, (Vec3{0, 0, 0}));
  EXPECT_TRUE(out.joints[1].channels.has_position());
  EXPECT_EQ(out.frame(1)[out.joints[1].first_channel], 12.0);
}

TEST(Motion, ChangingRotationOrderKeepsWorldPositions) {
  // Non-trivial rotations on both joints, including a large one.
  const BvhDocument d = doc(std::string(kHeader) +
                            "Frames: 3\nFrame Time: 0.1\n"
                            "0 100 0 170 -80 95 10 0 0 45 60 -120\n"
                            "1 99 2 -179 89.9 -10 10 0 0 -30 10 200\n"
                            "2 98 4 30 -30 360 10 0 0 0 90 0\n");
  auto m = motion_from_bvh(d);
  for (EulerOrder o : kAllEulerOrders) {
    BvhExportOptions eo;
    eo.rotation_order = o;
    const BvhDocument out = bvh_from_motion(m->skeleton, m->clip, eo);
    EXPECT_EQ(out.joints[1].channels.euler_order(), o);
    auto back = motion_from_bvh(*parse_bvh(write_bvh(out), "o.bvh"));
    for (int f = 0; f < 3; ++f) {
      const auto a = fk_positions(m->skeleton, m->clip, f), b = fk_positions(back->skeleton, back->clip, f);
      for (std::size_t j = 0; j < a.size(); ++j) EXPECT_LT(length(a[j] - b[j]), 1e-6) << euler_order_name(o);
      for (int j = 0; j < 2; ++j) EXPECT_LT(quat_angle_between(m->clip.rotation(f, j), back->clip.rotation(f, j)), 1e-12);
    }
  }
}

TEST(Motion, RotationsComposeIntrinsicallyInChannelOrder) {
  const BvhDocument d = doc(std::string(kHeader) + "Frames: 1\nFrame Time: 0.1\n0 100 0 30 40 50 10 0 0 0 0 0\n");
  auto m = motion_from_bvh(d);
  const Quat expect = quat_from_axis_index(2, deg_to_rad(30)) * quat_from_axis_index(0, deg_to_rad(40)) * quat_from_axis_index(1, deg_to_rad(50));
  EXPECT_LT(quat_angle_between(m->clip.rotation(0, 0), expect), 1e-15);
}
