// clip/heading.h: the yaw of a world rotation's +Z axis on the ground.
#include <gtest/gtest.h>

#include <cmath>

#include "segue/clip/heading.h"

using namespace segue;

TEST(Heading, TiltDoesNotChangeTheHeading) {
  const Quat r = quat_from_axis_index(1, 0.7) * quat_from_axis_index(0, 0.2);
  EXPECT_NEAR(heading_of(r), 0.7, 1e-12);
  EXPECT_NEAR(heading_of(quat_from_axis_index(1, -2.5)), -2.5, 1e-12);
}

TEST(Heading, ZeroFacesPlusZAndQuarterTurnFacesPlusX) {
  EXPECT_NEAR(heading_of(Quat{}), 0.0, 1e-15);
  EXPECT_NEAR(heading_of(quat_from_axis_index(1, M_PI / 2)), M_PI / 2, 1e-12);
  // q and -q are the same rotation.
  EXPECT_NEAR(heading_of(quat_neg(quat_from_axis_index(1, 1.1))), 1.1, 1e-12);
}
