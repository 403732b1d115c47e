#include "segue/skeleton/skeleton.h"
#include "test_util.h"

using namespace segue;

TEST(Skeleton, RejectsEmpty) {
  SkeletonBuilder b;
  auto r = b.build();
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("at least one joint"), std::string::npos);
}

TEST(Skeleton, RejectsChildBeforeParent) {
  SkeletonBuilder b;
  b.add_joint("a", -1, {});
  b.add_joint("b", 2, {});
  b.add_joint("c", 0, {});
  auto r = b.build();
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("'b'"), std::string::npos);
}

TEST(Skeleton, RejectsEndSiteBeforeItsParent) {
  SkeletonBuilder b;
  b.add_joint("a", -1, {});
  b.add_end_site(0, {}, 0);
  EXPECT_FALSE(b.build().ok());
}

TEST(Skeleton, RejectsEndSiteOutsideItsParentsBlock) {
  SkeletonBuilder b;
  b.add_joint("root", -1, {});
  b.add_joint("a", 0, {});
  b.add_joint("b", 0, {});  // sibling of a: a's block is closed before b opens
  b.add_end_site(1, {}, 3);
  EXPECT_FALSE(b.build().ok());
}

TEST(Skeleton, AccessorsAndFind) {
  SkeletonBuilder b;
  const int r = b.add_joint("Hips", -1, {0, 90, 0}, layout_position_rotation(EulerOrder::ZXY));
  const int s = b.add_joint("Spine", r, {0, 10, 0}, layout_rotation(EulerOrder::ZXY));
  b.add_end_site(s, {0, 5, 0});
  auto sk = b.build();
  ASSERT_TRUE(sk.ok());
  EXPECT_EQ(sk->num_joints(), 2);
  EXPECT_EQ(sk->find("Spine"), 1);
  EXPECT_EQ(sk->find("Nope"), -1);
  EXPECT_EQ(sk->num_channels(), 9);
  EXPECT_EQ(sk->layout(0).euler_order(), EulerOrder::ZXY);
  EXPECT_EQ(sk->end_sites()[0].slot, 2);
}

TEST(Skeleton, SignatureDependsOnNamesAndStructureOnly) {
  auto make = [](const char* second, Vec3 off, int parent) {
    SkeletonBuilder b;
    b.add_joint("Hips", -1, {});
    b.add_joint("A", 0, off);
    b.add_joint(second, parent, off);
    return std::move(b.build()).value();
  };
  EXPECT_EQ(make("B", {1, 2, 3}, 1).signature(), make("B", {4, 5, 6}, 1).signature());
  EXPECT_NE(make("B", {1, 2, 3}, 1).signature(), make("C", {1, 2, 3}, 1).signature());
  EXPECT_NE(make("B", {1, 2, 3}, 1).signature(), make("B", {1, 2, 3}, 0).signature());
}
