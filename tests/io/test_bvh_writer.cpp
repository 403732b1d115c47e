#include <random>

#include "segue/clip/fk.h"
#include <cmath>
#include <limits>

#include "segue/io/bvh.h"
#include "segue/base/file.h"
#include "segue/io/motion.h"
#include "test_util.h"

using namespace segue;

namespace {
bool same(const BvhDocument& a, const BvhDocument& b) {
  if (a.joints.size() != b.joints.size() || a.end_sites.size() != b.end_sites.size()) return false;
  for (std::size_t j = 0; j < a.joints.size(); ++j) {
    const auto &x = a.joints[j], &y = b.joints[j];
    if (x.name != y.name || x.parent != y.parent || !(x.offset == y.offset) || !(x.channels == y.channels) || x.first_channel != y.first_channel) return false;
  }
  for (std::size_t e = 0; e < a.end_sites.size(); ++e)
    if (a.end_sites[e].parent != b.end_sites[e].parent || !(a.end_sites[e].offset == b.end_sites[e].offset) || a.end_sites[e].slot != b.end_sites[e].slot)
      return false;
  if (a.num_frames != b.num_frames || a.num_channels != b.num_channels) return false;
  // Bit for bit, so -0.0 and 0.0 differ and NaN cannot sneak through.
  if (std::memcmp(&a.frame_time, &b.frame_time, sizeof(double)) != 0) return false;
  return a.values.size() == b.values.size() && std::memcmp(a.values.data(), b.values.data(), a.values.size() * sizeof(double)) == 0;
}
}  // namespace

TEST(BvhWriter, ParseWriteParseIsBitExactIncludingAwkwardNumbers) {
  const std::string text =
      "HIERARCHY\nROOT a b:c\n{\nOFFSET 0.1 -0 1e-300\nCHANNELS 3 Yrotation Xposition Zscale\n"
      "End Site\n{\nOFFSET 0 0 0\n}\nJOINT k\n{\nOFFSET 0.30000000000000004 2 3\nCHANNELS 0\n}\n}\n"
      "ROOT second\n{\nOFFSET 1 1 1\nCHANNELS 1 Xrotation\n}\n"
      "MOTION\nFrames: 3\nFrame Time: .0083333\n"
      "-0 123456789.123456789 5e-324 7\n1.7976931348623157e308 -2.2250738585072014e-308 0.1 0.2\n1 2 3 4\n";
  auto a = parse_bvh(text, "a.bvh");
  ASSERT_TRUE(a.ok()) << a.error().to_string();
  EXPECT_EQ(a->end_sites[0].slot, 1);  // the End Site comes before JOINT k: kept in place
  auto b = parse_bvh(write_bvh(*a), "b.bvh");
  ASSERT_TRUE(b.ok()) << b.error().to_string();
  EXPECT_TRUE(same(*a, *b));
  EXPECT_TRUE(std::signbit(b->values[0]));
}

TEST(BvhWriter, RandomDocumentsRoundTrip) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(-400, 400);
  for (int trial = 0; trial < 20; ++trial) {
    BvhDocument d;
    const int nj = 1 + trial % 7;
    for (int j = 0; j < nj; ++j) {
      BvhJoint bj;
      bj.name = "j" + std::to_string(j);
      bj.parent = j == 0 ? -1 : static_cast<int>(rng() % static_cast<unsigned>(j));
      // Keep pre-order: a parent must be the previous joint or one of its ancestors.
      if (j > 0) {
        int p = j - 1;
        for (int up = static_cast<int>(rng() % 3); up > 0 && d.joints[p].parent >= 0; --up) p = d.joints[p].parent;
        bj.parent = p;
      }
      bj.offset = {u(rng), u(rng), u(rng)};
      bj.channels = j == 0 ? layout_position_rotation(EulerOrder::ZYX) : layout_rotation(kAllEulerOrders[j % 6]);
      bj.first_channel = d.num_channels;
      d.num_channels += bj.channels.count;
      d.joints.push_back(bj);
    }
    d.end_sites.push_back({nj - 1, {u(rng), 0, 1}, nj});
    d.num_frames = 1 + trial;
    d.frame_time = 1.0 / (24 + trial);
    for (int i = 0; i < d.num_frames * d.num_channels; ++i) d.values.push_back(u(rng) * std::pow(10.0, static_cast<double>(static_cast<int>(rng() % 9) - 4)));
    auto r = parse_bvh(write_bvh(d), "r.bvh");
    ASSERT_TRUE(r.ok()) << r.error().to_string();
    EXPECT_TRUE(same(d, *r)) << "trial " << trial;
  }
}

TEST(BvhWriter, AtomicSaveLeavesNoTemporaryAndReplaces) {
  const std::string dir = test::temp_path("segue_writer");
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/out.bvh";
  auto d = parse_bvh("HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n}\nMOTION\nFrames: 1\nFrame Time: 1\n5\n", "x");
  ASSERT_TRUE(d.ok());
  ASSERT_TRUE(save_bvh(*d, path).ok());
  ASSERT_TRUE(save_bvh(*d, path).ok());
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) files += e.is_regular_file();
  EXPECT_EQ(files, 1);
  auto r = read_bvh(path);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->values[0], 5.0);
  EXPECT_FALSE(save_bvh(*d, dir + "/no/such/dir/x.bvh").ok());
  // What no reader takes is never written: "nan" values, a frame time of 0 or inf.
  BvhDocument bad = *d;
  bad.values.data()[0] = std::nan("");
  auto nan = save_bvh(bad, dir + "/nan.bvh");
  ASSERT_FALSE(nan.ok());
  EXPECT_NE(nan.error().message.find("frame 0, channel 0"), std::string::npos) << nan.error().message;
  bad = *d;
  bad.frame_time = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(save_bvh(bad, dir + "/inf.bvh").ok());
  bad.frame_time = 0;
  EXPECT_FALSE(save_bvh(bad, dir + "/zero.bvh").ok());
  EXPECT_FALSE(std::filesystem::exists(dir + "/nan.bvh") || std::filesystem::exists(dir + "/inf.bvh") || std::filesystem::exists(dir + "/zero.bvh"));
}

TEST(File, Fnv1a64KnownValues) {
  EXPECT_EQ(fnv1a64_hex(""), "cbf29ce484222325");
  EXPECT_EQ(fnv1a64_hex("a"), "af63dc4c8601ec8c");
  EXPECT_EQ(fnv1a64_hex("foobar"), "85944171f73967e8");
}
