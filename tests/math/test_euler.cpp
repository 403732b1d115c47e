#include <random>

#include "segue/math/euler.h"
#include "test_util.h"

using namespace segue;

namespace {
constexpr double kDeg = kPi / 180.0;
Quat ax(int a, double r) { return quat_from_axis_index(a, r); }
}  // namespace

TEST(Euler, OrderNames) {
  EXPECT_FALSE(euler_order_from_name("XY"));
  EXPECT_FALSE(euler_order_from_name("XXY"));
  EXPECT_FALSE(euler_order_from_name("ABC"));
  for (EulerOrder o : kAllEulerOrders) EXPECT_EQ(euler_order_from_name(euler_order_name(o)), o);
  EXPECT_EQ(euler_order_from_name("zxy"), EulerOrder::ZXY);
}

TEST(Euler, IntrinsicInListedOrder) {
  // ZXY (a, b, c) = Rz(a) Rx(b) Ry(c): the BVH convention.
  const std::array<double, 3> e{0.3, -0.7, 1.1};
  EXPECT_LT(quat_angle_between(quat_from_euler(EulerOrder::ZXY, e), ax(2, 0.3) * ax(0, -0.7) * ax(1, 1.1)), 1e-15);
  EXPECT_LT(quat_angle_between(quat_from_euler(EulerOrder::XYZ, e), ax(0, 0.3) * ax(1, -0.7) * ax(2, 1.1)), 1e-15);
  // 90 degrees about Z alone.
  const Vec3 v = quat_rotate(quat_from_euler(EulerOrder::ZYX, {kPi / 2, 0, 0}), {1, 0, 0});
  EXPECT_NEAR(v.y, 1.0, 1e-15);
}

// Required: Euler -> quaternion -> Euler reproduces the rotation within 1e-9 degrees over 10^6
// random rotations for every order.
TEST(Euler, RoundTripMillionRandomRotationsEveryOrder) {
  std::mt19937_64 rng(2026);
  std::uniform_real_distribution<double> u(-kPi, kPi);
  for (EulerOrder o : kAllEulerOrders) {
    double worst = 0;
    for (int i = 0; i < 1000000; ++i) {
      const std::array<double, 3> e{u(rng), u(rng) * 0.5 * (i % 2 ? 1 : 2), u(rng)};
      const Quat q = quat_from_euler(o, e);
      const Quat r = quat_from_euler(o, euler_from_quat(o, q));
      worst = std::max(worst, quat_angle_between(q, r));
    }
    std::printf("euler %s: 10^6 random rotations, largest round-trip error %.3g degrees\n", euler_order_name(o).data(), worst / kDeg);
    EXPECT_LT(worst / kDeg, 1e-9) << euler_order_name(o);
  }
}

TEST(Euler, GimbalLockReproducesRotationAndKeepsFirstAngle) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-kPi, kPi);
  for (EulerOrder o : kAllEulerOrders) {
    for (int i = 0; i < 2000; ++i) {
      const double mid = (i % 2 ? 1 : -1) * kPi / 2;
      const std::array<double, 3> e{u(rng), mid, u(rng)};
      const Quat q = quat_from_euler(o, e);
      const std::array<double, 3> ref{0.25, mid, -0.5};
      const auto got = euler_from_quat(o, q, ref);
      EXPECT_LT(quat_angle_between(q, quat_from_euler(o, got)) / kDeg, 1e-9) << euler_order_name(o);
      EXPECT_NEAR(got[0], 0.25, 1e-6) << "locked: the first angle follows the reference";
    }
  }
}

TEST(Euler, NearestToReferenceReproducesOriginalNumbers) {
  // Angles outside (-180, 180] and second-family triples come back as written when the
  // reference is the original (what a file re-export with continuity does).
  for (EulerOrder o : kAllEulerOrders) {
    const std::array<double, 3> e{350 * kDeg, 120 * kDeg, -270 * kDeg};  // middle beyond 90: second family
    const auto got = euler_from_quat(o, quat_from_euler(o, e), e);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(got[k] / kDeg, e[k] / kDeg, 1e-9);
  }
}

TEST(Euler, ContinuityAcrossHalfTurnHasNoFlips) {
  // A steady spin about Y through +-180 degrees, decomposed frame after frame. Near gimbal lock
  // (orders with Y in the middle) the outer angles legitimately move fast; a flip is ~180 degrees.
  for (EulerOrder o : kAllEulerOrders) {
    std::array<double, 3> prev{0, 0, 0};
    for (int f = 0; f <= 720; ++f) {
      const double a = f * kDeg;
      const Quat q = ax(1, a) * ax(0, 0.2) * ax(2, -0.1);
      const auto e = euler_from_quat(o, q, prev);
      if (f > 0) {
        for (int k = 0; k < 3; ++k) {
          EXPECT_LT(std::fabs(e[k] - prev[k]), 45 * kDeg) << euler_order_name(o) << " frame " << f;
        }
      }
      EXPECT_LT(quat_angle_between(q, quat_from_euler(o, e)), 1e-12);
      prev = e;
    }
  }
}
