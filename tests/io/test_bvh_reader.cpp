// What the wild writes, one case each, asserting the values read.
#include <random>

#include <cstdlib>

#include "segue/io/bvh.h"
#include "test_util.h"

using namespace segue;

namespace {
BvhDocument parse_ok(const std::string& text, BvhReadOptions opt = {}) {
  auto r = parse_bvh(text, "test.bvh", opt);
  EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().to_string());
  return r.ok() ? std::move(r).value() : BvhDocument{};
}

const char* kSimple =
    "HIERARCHY\n"
    "ROOT Hips\n"
    "{\n"
    "\tOFFSET 0 90 0\n"
    "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    "\tJOINT Spine\n"
    "\t{\n"
    "\t\tOFFSET 0 10 0\n"
    "\t\tCHANNELS 3 Zrotation Xrotation Yrotation\n"
    "\t\tEnd Site\n"
    "\t\t{\n"
    "\t\t\tOFFSET 0 5 0\n"
    "\t\t}\n"
    "\t}\n"
    "}\n"
    "MOTION\n"
    "Frames: 2\n"
    "Frame Time: 0.033333\n"
    "1 2 3 4 5 6 7 8 9\n"
    "-1 -2 -3 -4 -5 -6 -7 -8 -9\n";

std::string replace_all(std::string s, const std::string& a, const std::string& b) {
  for (std::size_t p = 0; (p = s.find(a, p)) != std::string::npos; p += b.size()) s.replace(p, a.size(), b);
  return s;
}
}  // namespace

TEST(BvhReader, Simple) {
  const BvhDocument d = parse_ok(kSimple);
  ASSERT_EQ(d.joints.size(), 2u);
  EXPECT_EQ(d.joints[0].name, "Hips");
  EXPECT_EQ(d.joints[1].parent, 0);
  EXPECT_EQ(d.joints[1].first_channel, 6);
  EXPECT_EQ(d.joints[0].channels.euler_order(), EulerOrder::ZXY);
  EXPECT_EQ(d.joints[0].offset.y, 90.0);
  ASSERT_EQ(d.end_sites.size(), 1u);
  EXPECT_EQ(d.end_sites[0].offset.y, 5.0);
  EXPECT_EQ(d.num_channels, 9);
  EXPECT_EQ(d.num_frames, 2);
  EXPECT_EQ(d.frame_time, 0.033333);
  EXPECT_EQ(d.frame(1)[8], -9.0);
}

TEST(BvhReader, LineEndingsCrLfMixedLoneCrAndNoFinalNewline) {
  const BvhDocument base = parse_ok(kSimple);
  for (const std::string& nl : {std::string("\r\n"), std::string("\r")}) {
    const BvhDocument d = parse_ok(replace_all(kSimple, "\n", nl));
    EXPECT_EQ(d.values, base.values);
    EXPECT_EQ(d.joints.size(), 2u);
  }
  // Mixed: CRLF in the header, LF in the data, no final newline.
  std::string mixed = kSimple;
  const auto motion = mixed.find("MOTION");
  mixed = replace_all(mixed.substr(0, motion), "\n", "\r\n") + mixed.substr(motion);
  mixed.pop_back();
  const BvhDocument d = parse_ok(mixed);
  EXPECT_EQ(d.values, base.values);
}

TEST(BvhReader, IndentationBlankLinesTabsInOffsets) {
  std::string t = replace_all(kSimple, "\t", "    ");
  t = replace_all(t, "OFFSET 0 10 0", "OFFSET\t0\t10\t0");
  t = replace_all(t, "{\n", "{\n\n   \n");
  t = replace_all(t, "Frames: 2", "Frames:\t2");
  t = replace_all(t, "Frame Time: 0.033333", "Frame Time:\t.033333");
  t = replace_all(t, "1 2 3", "\n1\t2  3");  // a blank line before the first data line
  const BvhDocument d = parse_ok(t);
  EXPECT_EQ(d.joints[1].offset.y, 10.0);
  EXPECT_EQ(d.frame_time, 0.033333);
  EXPECT_EQ(d.frame(0)[2], 3.0);
}

TEST(BvhReader, NamesWithSpacesColonsDotsAndBraceOnTheSameLine) {
  std::string t = replace_all(kSimple, "ROOT Hips", "ROOT mixamorig:Hips");
  t = replace_all(t, "JOINT Spine\n\t{", "JOINT Spine 01.L {");
  const BvhDocument d = parse_ok(t);
  EXPECT_EQ(d.joints[0].name, "mixamorig:Hips");
  EXPECT_EQ(d.joints[1].name, "Spine 01.L");
}

TEST(BvhReader, ChannelCountsZeroToNineAnyOrderPositionsOnAnyJoint) {
  const std::string t =
      "HIERARCHY\nROOT R\n{\nOFFSET 0 0 0\nCHANNELS 0\n"
      "JOINT A\n{\nOFFSET 1 0 0\nCHANNELS 9 Yrotation Zposition Xscale Xrotation Yposition Zscale Zrotation Xposition Yscale\n"
      "JOINT B\n{\nOFFSET 0 1 0\nEnd Site\n{\nOFFSET 0 0 0\n}\n}\n}\n}\n"
      "MOTION\nFrames: 1\nFrame Time: 0.01\n1 2 3 4 5 6 7 8 9\n";
  const BvhDocument d = parse_ok(t);
  ASSERT_EQ(d.joints.size(), 3u);
  EXPECT_EQ(d.joints[0].channels.count, 0);
  EXPECT_EQ(d.joints[1].channels.count, 9);
  EXPECT_EQ(d.joints[1].channels[1], Channel::Zposition);
  EXPECT_EQ(d.joints[2].channels.count, 0);  // no CHANNELS line at all
  EXPECT_EQ(d.num_channels, 9);
}

TEST(BvhReader, MixedRotationOrdersExponentsAndSigns) {
  std::string t = replace_all(kSimple, "CHANNELS 3 Zrotation Xrotation Yrotation", "CHANNELS 3 Xrotation Yrotation Zrotation");
  t = replace_all(t, "1 2 3 4 5 6 7 8 9", "1e-05 +2 -3.5E+2 2.64474e-13 5 6 7 8 9");
  const BvhDocument d = parse_ok(t);
  EXPECT_EQ(d.joints[0].channels.euler_order(), EulerOrder::ZXY);
  EXPECT_EQ(d.joints[1].channels.euler_order(), EulerOrder::XYZ);
  EXPECT_EQ(d.frame(0)[0], 1e-05);
  EXPECT_EQ(d.frame(0)[1], 2.0);
  EXPECT_EQ(d.frame(0)[2], -350.0);
  EXPECT_EQ(d.frame(0)[3], 2.64474e-13);
}

TEST(BvhReader, NumbersAreCorrectlyRounded) {
  // Clinger fast path and from_chars fallback must both give the nearest double.
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1000, 1000);
  std::string data;
  std::vector<double> expected;
  for (int i = 0; i < 900; ++i) {
    char buf[64];
    const double v = u(rng);
    std::snprintf(buf, sizeof buf, i % 3 == 0 ? "%.17g" : (i % 3 == 1 ? "%.6f" : "%.3e"), v);
    expected.push_back(std::strtod(buf, nullptr));
    data += buf;
    data += (i % 9 == 8) ? "\n" : " ";
  }
  const std::string t = replace_all(kSimple, "Frames: 2", "Frames: 100");
  const BvhDocument d = parse_ok(t.substr(0, t.find("1 2 3")) + data);
  ASSERT_EQ(d.values.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) ASSERT_EQ(d.values[i], expected[i]) << i;
}

TEST(BvhReader, ZeroLengthEndSitesZeroFramesAndSeveralRoots) {
  std::string t = replace_all(kSimple, "OFFSET 0 5 0", "OFFSET 0 0 0");
  t = t.substr(0, t.find("MOTION"));
  const std::string second = "ROOT Prop\n{\nOFFSET 5 0 0\nCHANNELS 3 Xposition Yposition Zposition\n}\n";
  const BvhDocument d = parse_ok(t + second + "MOTION\nFrames: 0\nFrame Time: 0.0083333\n");
  EXPECT_EQ(d.num_frames, 0);
  EXPECT_EQ(d.joints.size(), 3u);
  EXPECT_EQ(d.joints[2].parent, -1);
  EXPECT_EQ(d.end_sites[0].offset, (Vec3{0, 0, 0}));
  EXPECT_TRUE(d.values.empty());
}

TEST(BvhReader, VeryLongLines) {
  // One joint with 3 channels repeated 2000 times: a 6003-value frame line.
  std::string t = "HIERARCHY\nROOT J0\n{\nOFFSET 0 0 0\nCHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation\n";
  for (int i = 1; i < 2000; ++i) t += "JOINT J" + std::to_string(i) + "\n{\nOFFSET 0 1 0\nCHANNELS 3 Zrotation Yrotation Xrotation\n";
  t += "End Site\n{\nOFFSET 0 1 0\n}\n";
  for (int i = 0; i < 2000; ++i) t += "}\n";
  t += "MOTION\nFrames: 2\nFrame Time: 0.01\n";
  for (int f = 0; f < 2; ++f) {
    for (int c = 0; c < 6003; ++c) t += std::to_string(c % 97) + ".125 ";
    t += "\n";
  }
  const BvhDocument d = parse_ok(t);
  EXPECT_EQ(d.joints.size(), 2000u);
  EXPECT_EQ(d.num_channels, 6003);
  EXPECT_EQ(d.frame(1)[6002], (6002 % 97) + 0.125);
}

TEST(BvhReader, ThreadsDoNotChangeTheResult) {
  std::string t = std::string(kSimple).substr(0, std::string(kSimple).find("Frames:"));
  const int frames = 60000;  // ~2.5 MB of data: split over threads
  t += "Frames: " + std::to_string(frames) + "\nFrame Time: 0.01\n";
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-180, 180);
  for (int f = 0; f < frames; ++f) {
    for (int c = 0; c < 9; ++c) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.6f ", u(rng));
      t += buf;
    }
    t += f % 1000 == 0 ? "\r\n\n" : "\n";
  }
  BvhReadOptions one, many;
  one.threads = 1;
  many.threads = 4;
  const BvhDocument a = parse_ok(t, one), b = parse_ok(t, many);
  EXPECT_EQ(a.num_frames, frames);
  EXPECT_EQ(a.values, b.values);
}

TEST(BvhReader, AcceptFrameCountMismatchWithWarning) {
  const std::string t = replace_all(kSimple, "Frames: 2", "Frames: 5");
  BvhReadOptions opt;
  opt.accept_frame_count_mismatch = true;
  std::vector<std::string> warnings;
  auto r = parse_bvh(t, "x.bvh", opt, &warnings);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->num_frames, 2);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("says 5"), std::string::npos);
  // Without the option the error says how to read it anyway (issue 30).
  auto refused = parse_bvh(t, "x.bvh", BvhReadOptions{}, nullptr);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message.find("--accept-frame-count-mismatch"), std::string::npos) << refused.error().message;
}

TEST(BvhReader, DeepNestingDoesNotExhaustTheStack) {
  // 50,000 nested joints: the hierarchy parser keeps its own stack.
  std::string t = "HIERARCHY\nROOT J0\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n";
  const int depth = 50000;
  for (int i = 1; i < depth; ++i) t += "JOINT J" + std::to_string(i) + "\n{\nOFFSET 0 1 0\n";
  for (int i = 0; i < depth; ++i) t += "}\n";
  t += "MOTION\nFrames: 1\nFrame Time: 0.01\n7\n";
  const BvhDocument d = parse_ok(t);
  EXPECT_EQ(d.joints.size(), static_cast<std::size_t>(depth));
  EXPECT_EQ(d.joints.back().parent, depth - 2);
  EXPECT_FALSE(write_bvh(d).empty());
}

TEST(BvhReader, NoChannelsAndAHugeFrameCountIsRefused) {
  // Found by fuzz_bvh: 43 million frames of nothing would have become a 2.4 GB clip.
  auto r = parse_bvh("HIERARCHY\nROOT *{\nOFFSET 1 0 0\n}\nMOTION\nFrames:43333334\nFrame Time: 9", "x.bvh");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().line, 6);
  EXPECT_NE(r.error().message.find("without any channels"), std::string::npos);
  auto small = parse_bvh("HIERARCHY\nROOT a\n{\nOFFSET 1 0 0\n}\nMOTION\nFrames: 3\nFrame Time: 0.5\n", "y.bvh");
  ASSERT_TRUE(small.ok());
  EXPECT_EQ(small->num_frames, 3);
}

// Numbers with many significant digits (found by fuzz_bvh: the digit accumulator wrapped to 0,
// stopped counting, and the fast path returned a wrong value) are read correctly rounded.
TEST(BvhReader, LongNumbersAreReadCorrectlyRounded) {
  const std::string text =
      "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 3 Zrotation Xrotation Yrotation\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n"
      "000000000000000000000000000000000000018446744073709551614.9999999999999999999999 123456789012345678901234567890 "
      "0.0000000000000000000000000012345678901234567890123\n";
  auto d = parse_bvh(text, "long.bvh");
  ASSERT_TRUE(d.ok()) << d.error().to_string();
  EXPECT_EQ(d->values[0], std::strtod("18446744073709551614.9999999999999999999999", nullptr));
  EXPECT_EQ(d->values[1], std::strtod("123456789012345678901234567890", nullptr));
  EXPECT_EQ(d->values[2], std::strtod("0.0000000000000000000000000012345678901234567890123", nullptr));
}
