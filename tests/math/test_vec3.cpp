// math/vec3.h: the small value type's arithmetic, with the edge cases of normalize.
#include <gtest/gtest.h>

#include "segue/math/vec3.h"

using namespace segue;

TEST(Vec3, ArithmeticAndProducts) {
  constexpr Vec3 a{1, 2, 3}, b{-2, 0.5, 4};
  static_assert(a + b == Vec3{-1, 2.5, 7});
  static_assert(a - b == Vec3{3, 1.5, -1});
  static_assert(2.0 * a == a * 2.0);
  static_assert(cross(Vec3{1, 0, 0}, Vec3{0, 1, 0}) == Vec3{0, 0, 1});  // right-handed
  EXPECT_DOUBLE_EQ(dot(a, b), -2 + 1 + 12);
  EXPECT_DOUBLE_EQ(dot(cross(a, b), a), 0);
  EXPECT_DOUBLE_EQ(length(Vec3{3, 4, 0}), 5);
  EXPECT_EQ(lerp(a, b, 0.5), (a + b) / 2.0);
  EXPECT_EQ(a[1], 2);
}

TEST(Vec3, NormalizeUsesTheFallbackForZeroLength) {
  EXPECT_NEAR(length(normalize(Vec3{0, 7, 0})), 1, 1e-15);
  EXPECT_EQ(normalize(Vec3{}), Vec3{});
  EXPECT_EQ(normalize(Vec3{1e-20, 0, 0}, Vec3{0, 1, 0}), (Vec3{0, 1, 0}));
}
