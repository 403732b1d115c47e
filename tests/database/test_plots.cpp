// database/plots.h: chart data from a database agrees with its transitions; joint curves are
// continuous in time (no +-180 degree flips).
#include <gtest/gtest.h>

#include <cmath>

#include "segue/database/database.h"
#include "segue/database/plots.h"
#include "segue/math/euler.h"
#include "test_util.h"

using namespace segue;

TEST(Plots, CountsAndJumpsAgreeWithTheTransitions) {
  const std::string dir = test::write_sample_clips("plots");
  ASSERT_TRUE(build_database(dir + "/db.sqlite", {dir}).ok());
  auto db = load_database(dir + "/db.sqlite");
  ASSERT_TRUE(db.ok());
  const int clips = static_cast<int>(db->clips.size());
  long long total = 0, jumps = 0;
  for (int c = 0; c < clips; ++c) {
    const auto per = transitions_per_frame(*db, c, 0.0);
    ASSERT_EQ(per.size(), static_cast<std::size_t>(db->clips[c].num_frames()));
    for (const int n : per) total += n;
    for (int d = 0; d < clips; ++d) jumps += static_cast<long long>(jumps_between(*db, c, d, 0.0).size());
  }
  EXPECT_EQ(total, static_cast<long long>(db->transitions.size()));
  EXPECT_EQ(jumps, total);
  // A higher threshold keeps fewer.
  long long high = 0;
  for (int c = 0; c < clips; ++c)
    for (const int n : transitions_per_frame(*db, c, 0.9)) high += n;
  EXPECT_LE(high, total);
}

TEST(Plots, JointCurvesAreContinuousThroughPlusMinus180) {
  // One joint turning steadily about Y past 180 degrees.
  Clip c(1, 90, 1.0 / 30);
  for (int f = 0; f < 90; ++f) c.rotation(f, 0) = quat_from_axis_index(1, f * 4.0 * M_PI / 180);
  const auto curves = joint_curves(c, 0, EulerOrder::ZXY);
  ASSERT_EQ(curves[2].size(), 90u);
  for (int f = 1; f < 90; ++f)
    for (int k = 0; k < 3; ++k) EXPECT_LT(std::abs(curves[k][f] - curves[k][f - 1]), 10.0) << f;
}
