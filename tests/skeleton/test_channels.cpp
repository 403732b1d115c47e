// skeleton/channels.h: channel names, layouts and the Euler order they declare.
#include <gtest/gtest.h>

#include "segue/skeleton/channels.h"

using namespace segue;

TEST(Channels, NamesRoundTripAndAreCaseInsensitive) {
  for (int i = 0; i <= static_cast<int>(Channel::Zscale); ++i) {
    const Channel c = static_cast<Channel>(i);
    EXPECT_EQ(channel_from_name(channel_name(c)), c);
  }
  EXPECT_EQ(channel_from_name("xROTATION"), Channel::Xrotation);
  EXPECT_FALSE(channel_from_name("Wrotation").has_value());
  EXPECT_FALSE(channel_from_name("").has_value());
  EXPECT_EQ(channel_axis(Channel::Zposition), 2);
  EXPECT_EQ(channel_axis(Channel::Yrotation), 1);
}

TEST(Channels, LayoutsDeclareTheirEulerOrder) {
  const ChannelLayout pr = layout_position_rotation(EulerOrder::ZXY);
  ASSERT_EQ(pr.count, 6);
  EXPECT_TRUE(pr.has_position());
  EXPECT_TRUE(pr.has_rotation());
  EXPECT_FALSE(pr.has_scale());
  EXPECT_EQ(pr[3], Channel::Zrotation);
  EXPECT_EQ(pr[4], Channel::Xrotation);
  EXPECT_EQ(pr[5], Channel::Yrotation);
  EXPECT_EQ(pr.euler_order(), EulerOrder::ZXY);
  const ChannelLayout r = layout_rotation(EulerOrder::XYZ);
  EXPECT_EQ(r.count, 3);
  EXPECT_FALSE(r.has_position());
  EXPECT_EQ(r.num_rotations(), 3);
  EXPECT_EQ(r.euler_order(), EulerOrder::XYZ);
  EXPECT_FALSE(pr == r);
}

TEST(Channels, ARepeatedOrMissingAxisHasNoEulerOrder) {
  ChannelLayout two;
  two.push(Channel::Xrotation);
  two.push(Channel::Yrotation);
  EXPECT_FALSE(two.euler_order().has_value());
  ChannelLayout repeated = two;
  repeated.push(Channel::Xrotation);
  EXPECT_EQ(repeated.num_rotations(), 3);
  EXPECT_FALSE(repeated.euler_order().has_value());
}
