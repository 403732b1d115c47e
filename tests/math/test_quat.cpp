#include <random>

#include "segue/math/quat.h"
#include "test_util.h"

using namespace segue;

TEST(Quat, IdentityAndNormalizeOfZero) {
  EXPECT_EQ(quat_normalize(Quat{0, 0, 0, 0}), quat_identity());
  const Quat q = quat_normalize({2, 0, 0, 0});
  EXPECT_DOUBLE_EQ(q.w, 1.0);
}

TEST(Quat, HamiltonProductAndActiveRotation) {
  // i * j = k
  const Quat i{0, 1, 0, 0}, j{0, 0, 1, 0};
  const Quat k = i * j;
  EXPECT_EQ(k, (Quat{0, 0, 0, 1}));
  // 90 degrees about +Z takes +X to +Y (right-handed, active).
  const Quat rz = quat_from_axis_angle({0, 0, 1}, kPi / 2);
  const Vec3 v = quat_rotate(rz, {1, 0, 0});
  EXPECT_NEAR(v.x, 0, 1e-15);
  EXPECT_NEAR(v.y, 1, 1e-15);
  // (a * b) v = a (b v)
  const Quat rx = quat_from_axis_angle({1, 0, 0}, 0.3);
  const Vec3 p{0.2, -1.5, 3};
  const Vec3 l = quat_rotate(rz * rx, p), r = quat_rotate(rz, quat_rotate(rx, p));
  EXPECT_NEAR(length(l - r), 0, 1e-14);
}

TEST(Quat, AngleBetweenTreatsNegationAsEqual) {
  const Quat q = quat_from_axis_angle(normalize(Vec3{1, 2, 3}), 1.0);
  EXPECT_NEAR(quat_angle_between(q, quat_neg(q)), 0, 1e-15);
  EXPECT_NEAR(quat_angle_between(quat_identity(), q), 1.0, 1e-14);
  // Tiny angles stay accurate (no acos).
  const Quat t = quat_from_axis_angle({0, 1, 0}, 1e-12);
  EXPECT_NEAR(quat_angle_between(quat_identity(), t), 1e-12, 1e-24);
}

TEST(Quat, MatrixRoundTrip) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n;
  for (int i = 0; i < 10000; ++i) {
    const Quat q = quat_normalize({n(rng), n(rng), n(rng), n(rng)});
    EXPECT_LT(quat_angle_between(q, quat_from_mat3(quat_to_mat3(q))), 1e-14);
  }
}

TEST(Quat, SlerpEndpointsAndMidpoint) {
  const Quat a = quat_identity(), b = quat_from_axis_angle({0, 0, 1}, 2.0);
  EXPECT_LT(quat_angle_between(quat_slerp(a, b, 0), a), 1e-15);
  EXPECT_LT(quat_angle_between(quat_slerp(a, b, 1), b), 1e-14);
  EXPECT_LT(quat_angle_between(quat_slerp(a, b, 0.5), quat_from_axis_angle({0, 0, 1}, 1.0)), 1e-14);
  // Takes the short way when the inputs are in opposite hemispheres.
  EXPECT_LT(quat_angle_between(quat_slerp(a, quat_neg(b), 0.5), quat_from_axis_angle({0, 0, 1}, 1.0)), 1e-14);
}

TEST(Quat, Between) {
  const Vec3 a = normalize(Vec3{1, 0.2, -0.3}), b = normalize(Vec3{-0.4, 1, 0.5});
  EXPECT_LT(length(quat_rotate(quat_between(a, b), a) - b), 1e-14);
  EXPECT_LT(length(quat_rotate(quat_between(a, -a), a) + a), 1e-14);
}
