// clip/units.h: rest height, the file's unit, and the standard-body scale.
#include <gtest/gtest.h>

#include "segue/clip/edit.h"
#include "segue/clip/units.h"
#include "segue/sample/locomotion.h"

using namespace segue;

TEST(Units, AFlatOrEmptySkeletonHasNoHeight) {
  EXPECT_EQ(rest_height(Skeleton{}), 0.0);
  EXPECT_EQ(standard_metres_per_unit(Skeleton{}), 1.0);
}

TEST(Units, TheSampleIsInCentimetres) {
  const Skeleton s = sample_humanoid();
  const double h = rest_height(s);
  EXPECT_GT(h, 150);
  EXPECT_LT(h, 200);
  EXPECT_EQ(guess_metres_per_unit(s), 0.01);
  EXPECT_DOUBLE_EQ(standard_metres_per_unit(s) * h, kStandardBodyHeight);
}

TEST(Units, EachCommonUnitIsRecognised) {
  const Skeleton cm = sample_humanoid();
  for (const double u : {1.0, 0.0254, 0.1, 0.001}) {
    // The same body written in unit u: lengths are cm * 0.01 / u.
    const Skeleton s = skeleton_scaled(cm, 0.01 / u);
    EXPECT_DOUBLE_EQ(guess_metres_per_unit(s), u) << u;
    // The standard scale does not care which unit the file used.
    EXPECT_NEAR(standard_metres_per_unit(s) * rest_height(s), kStandardBodyHeight, 1e-12);
  }
}

TEST(Units, ABodyOfNoHumanSizeIsScaledToTheStandardHeight) {
  const Skeleton giant = skeleton_scaled(sample_humanoid(), 0.05);  // 9 cm in metres, 900 in cm, ...
  const double h = rest_height(giant);
  EXPECT_NEAR(guess_metres_per_unit(giant) * h, kStandardBodyHeight, 1e-12);
}
