// One malformed fixture per error path of the BVH reader: the message says what was expected,
// and the error names the file, line and column.
#include <sys/stat.h>

#include "segue/io/bvh.h"
#include "test_util.h"

using namespace segue;

namespace {
struct Case {
  const char* file;
  const char* message;  // a part of the message that must appear
  int line, column;     // column 0: not checked
};

const Case kCases[] = {
    {"00_empty.bvh", "the file is empty: expected HIERARCHY", 1, 1},
    {"01_no_hierarchy.bvh", "expected HIERARCHY at the start of the file, found 'HIERARCHX'", 1, 1},
    {"02_no_root.bvh", "expected ROOT after HIERARCHY, found 'BONE'", 2, 1},
    {"03_no_motion.bvh", "expected ROOT or MOTION after the hierarchy, found 'MOTIONS'", 16, 1},
    {"04_joint_without_name.bvh", "expected a joint name after JOINT", 6, 0},
    {"05_missing_brace.bvh", "expected '{' after JOINT 'Spine', found 'OFFSET'", 7, 3},
    {"06_second_offset.bvh", "a second OFFSET in joint 'Spine'", 9, 3},
    {"07_second_channels.bvh", "a second CHANNELS in joint 'Spine'", 10, 3},
    {"08_offset_not_a_number.bvh", "expected a number for OFFSET in joint 'Spine', found 'abc'", 8, 12},
    {"09_offset_too_few.bvh", "expected a number for OFFSET in joint 'Spine', found 'CHANNELS'", 9, 3},
    {"10_joint_before_offset.bvh", "expected OFFSET before JOINT in joint 'Hips'", 5, 2},
    {"11_unknown_keyword.bvh", "expected JOINT, End Site or '}' in joint 'Spine', found 'LIMITS'", 10, 3},
    {"12_truncated_hierarchy.bvh", "unexpected end of file in joint 'Spine': expected '}'", 10, 1},
    {"13_close_without_offset.bvh", "expected OFFSET before '}' in joint 'Spine'", 8, 2},
    {"14_bad_channel_count.bvh", "expected a channel count after CHANNELS in joint 'Spine', found 'three'", 9, 12},
    {"15_too_many_channels.bvh", "CHANNELS 12 in joint 'Spine': at most 9 channels", 9, 12},
    {"16_bad_channel_name.bvh", "expected channel 2 of 3 in joint 'Spine' (Xposition ... Zrotation), found 'Xrot'", 9, 24},
    {"17_duplicate_channel.bvh", "channel Xposition appears twice in joint 'Hips'", 5, 23},
    {"18_end_without_site.bvh", "expected 'Site' after 'End' in joint 'Spine', found 'Sight'", 10, 12},
    {"19_end_site_missing_brace.bvh", "expected '{' after End Site in joint 'Spine', found 'OFFSET'", 11, 10},
    {"20_end_site_not_closed.bvh", "expected '}' to close the End Site in joint 'Spine', found 'OFFSET'", 13, 4},
    {"21_no_frames.bvh", "expected 'Frames:' after MOTION, found 'Frame:'", 17, 1},
    {"22_bad_frame_count.bvh", "expected a frame count after 'Frames:', found '-2'", 17, 11},
    {"23_no_frame_time.bvh", "expected 'Frame Time:' after the frame count, found 'FrameTime:'", 18, 1},
    {"24_bad_frame_time.bvh", "expected a number after 'Frame Time:', found 'fast'", 18, 17},
    {"25_zero_frame_time.bvh", "expected a positive frame time, found 0", 18, 13},
    {"26_junk_after_frame_time.bvh", "expected the end of the 'Frame Time:' line, found 's'", 18, 23},
    {"27_too_few_values.bvh", "frame 2: expected 9 values, found 8 (missing joint 'Spine' Yrotation)", 20, 24},
    {"28_too_many_values.bvh", "frame 1: expected 9 values (the hierarchy's channel count), found more", 19, 19},
    {"29_value_not_a_number.bvh", "frame 2: expected a number for joint 'Hips' Zrotation (value 4 of 9), found '-'", 20, 10},
    {"30_nan_value.bvh", "frame 2: expected a number for joint 'Hips' Zposition (value 3 of 9), found 'nan'", 20, 7},
    {"31_fewer_frames_than_header.bvh", "'Frames:' says 3 but the motion section has 2 data lines", 17, 1},
    {"32_more_frames_than_header.bvh", "'Frames:' says 1 but the motion section has 2 data lines", 17, 1},
    {"33_no_channels_but_data.bvh", "expected no motion values: the hierarchy declares no channels", 10, 1},
    {"34_merge_conflict.bvh", "frame 2: expected a number for joint 'Hips' Xposition (value 1 of 9), found '<<<<<<<'", 20, 1},
    {"35_channels_after_child.bvh", "CHANNELS after a child JOINT in joint 'Hips': a joint's channels must come before its children", 14, 2},
    {"36_empty_frames_wide_skeleton.bvh",
     "without any channels: the hierarchy declares no motion data (at most 333333 empty frames are accepted for 3 joint(s))", 18, 1},
};
}  // namespace

TEST(BvhErrors, EveryFixtureIsRefusedWithFileLineColumnAndWhatWasExpected) {
  for (const Case& c : kCases) {
    const std::string path = test::fixture(std::string("bad/") + c.file);
    for (int threads : {1, 2}) {
      BvhReadOptions opt;
      opt.threads = threads;
      auto r = read_bvh(path, opt);
      ASSERT_FALSE(r.ok()) << c.file;
      const Error& e = r.error();
      EXPECT_NE(e.message.find(c.message), std::string::npos) << c.file << ": " << e.message;
      EXPECT_EQ(e.file, path);
      EXPECT_EQ(e.line, c.line) << c.file << ": " << e.to_string();
      if (c.column) {
        EXPECT_EQ(e.column, c.column) << c.file << ": " << e.to_string();
      }
      EXPECT_NE(e.to_string().find(": line " + std::to_string(c.line)), std::string::npos);
    }
  }
}

TEST(BvhErrors, FixtureSetCoversTheFolder) {
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(test::fixture("bad"))) n += e.path().extension() == ".bvh";
  EXPECT_EQ(n, static_cast<int>(std::size(kCases)));
}

TEST(BvhErrors, MissingFileAndDirectory) {
  auto r = read_bvh("/nonexistent/x.bvh");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("cannot open"), std::string::npos);
  auto d = read_bvh(test::fixture("bad"));
  ASSERT_FALSE(d.ok());
  EXPECT_NE(d.error().message.find("is a folder, not a file"), std::string::npos) << d.error().message;
  // A FIFO with no writer is refused at once, not waited on for ever.
  const std::string fifo = test::temp_path("no_writer.bvh");
  std::filesystem::remove(fifo);
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  auto f = read_bvh(fifo);
  ASSERT_FALSE(f.ok());
  EXPECT_NE(f.error().message.find("pipe"), std::string::npos) << f.error().message;
  std::filesystem::remove(fifo);
}

TEST(BvhErrors, TruncationAtEveryByteNeverCrashes) {
  // Every prefix of a valid file is either accepted or refused with a line number.
  const std::string text =
      "HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 90 0\n\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
      "\tEnd Site\n\t{\n\t\tOFFSET 0 5 0\n\t}\n}\nMOTION\nFrames: 1\nFrame Time: 0.5\n1 2 3 4 5 6\n";
  for (std::size_t n = 0; n < text.size(); ++n) {
    auto r = parse_bvh(text.substr(0, n), "cut.bvh");
    if (!r.ok()) {
      EXPECT_GT(r.error().line, 0) << n;
    } else {
      EXPECT_GE(n, text.size() - 2) << "only the last newline or value digit may be cut";
    }
  }
}
