// Real files from ../shared/data/mocap (skipped when the folder is absent).
#include "segue/clip/fk.h"
#include "segue/io/bvh.h"
#include "segue/io/load.h"
#include "segue/io/motion.h"
#include "test_util.h"

using namespace segue;

namespace {
std::vector<std::string> bvh_files() { return test::shared_files(".bvh"); }
}  // namespace

TEST(SharedData, EveryBvhParsesAndRoundTripsBitExact) {
  const auto files = bvh_files();
  if (files.empty()) GTEST_SKIP() << "shared data absent";
  EXPECT_GE(files.size(), 117u);
  for (const auto& f : files) {
    auto a = read_bvh(f);
    ASSERT_TRUE(a.ok()) << a.error().to_string();
    EXPECT_GT(a->joints.size(), 0u);
    auto b = parse_bvh(write_bvh(*a), "rewritten");
    ASSERT_TRUE(b.ok()) << f << ": " << b.error().to_string();
    ASSERT_EQ(a->values.size(), b->values.size());
    EXPECT_EQ(std::memcmp(a->values.data(), b->values.data(), a->values.size() * sizeof(double)), 0) << f;
    EXPECT_EQ(a->frame_time, b->frame_time);
    for (std::size_t j = 0; j < a->joints.size(); ++j) {
      EXPECT_EQ(a->joints[j].name, b->joints[j].name);
      EXPECT_EQ(a->joints[j].offset, b->joints[j].offset);
      EXPECT_TRUE(a->joints[j].channels == b->joints[j].channels);
    }
    ASSERT_EQ(a->end_sites.size(), b->end_sites.size());
  }
}

TEST(SharedData, MalformedFilesAreRefusedNamingALine) {
  const auto bad = test::shared_files(".bvh", true);
  if (bad.empty()) GTEST_SKIP() << "shared data absent";
  for (const auto& f : bad) {
    auto r = read_bvh(f);
    ASSERT_FALSE(r.ok()) << f;
    EXPECT_GT(r.error().line, 0);
    EXPECT_FALSE(r.error().message.empty());
  }
}

// Required: the original Euler numbers come back (within 1e-6 degrees) from the quaternions for
// every frame of the shared data away from gimbal lock.
TEST(SharedData, EulerAnglesReproduceTheFilesNumbers) {
  const auto files = bvh_files();
  if (files.empty()) GTEST_SKIP() << "shared data absent";
  long long checked = 0, locked = 0;
  double worst = 0;
  for (const auto& f : files) {
    auto d = read_bvh(f);
    ASSERT_TRUE(d.ok());
    for (const BvhJoint& j : d->joints) {
      const auto order = j.channels.euler_order();
      if (!order) continue;
      int idx[3], n = 0;
      for (int c = 0; c < j.channels.count; ++c)
        if (is_rotation(j.channels[c])) idx[n++] = j.first_channel + c;
      for (int fr = 0; fr < d->num_frames; ++fr) {
        const double* v = d->frame(fr);
        const std::array<double, 3> e{deg_to_rad(v[idx[0]]), deg_to_rad(v[idx[1]]), deg_to_rad(v[idx[2]])};
        if (std::fabs(std::cos(e[1])) < 1e-4) {
          ++locked;
          continue;
        }
        const auto back = euler_from_quat(*order, quat_from_euler(*order, e), e);
        for (int k = 0; k < 3; ++k) worst = std::max(worst, std::fabs(rad_to_deg(back[k]) - v[idx[k]]));
        ++checked;
      }
    }
  }
  std::printf("euler: %lld joint-frames, largest difference to the file's numbers %.3g degrees (%lld in gimbal lock skipped)\n", checked, worst, locked);
  EXPECT_GT(checked, 900000);
  EXPECT_LT(worst, 1e-6) << "degrees, over " << checked << " joint-frames (" << locked << " in gimbal lock skipped)";
}

// Required: writing with another rotation order keeps FK world positions within 1e-6 of the
// file's length unit.
TEST(SharedData, ConvertedFilesKeepWorldPositionsUnderEveryRotationOrder) {
  const auto files = bvh_files();
  if (files.empty()) GTEST_SKIP() << "shared data absent";
  int file_index = 0;
  for (const auto& f : files) {
    auto lm = load_motion(f);
    ASSERT_TRUE(lm.ok()) << lm.error().to_string();
    const Motion& m = lm->motion;
    std::vector<std::optional<EulerOrder>> orders{std::nullopt, kAllEulerOrders[file_index % 6]};
    if (file_index % 10 == 0) orders.assign(kAllEulerOrders.begin(), kAllEulerOrders.end());
    ++file_index;
    for (const auto& order : orders) {
      BvhExportOptions eo;
      eo.rotation_order = order;
      auto doc = parse_bvh(write_bvh(bvh_from_motion(m.skeleton, m.clip, eo)), "converted.bvh");
      ASSERT_TRUE(doc.ok()) << doc.error().to_string();
      // The written file is unambiguous: add and replace readings agree.
      auto add = motion_from_bvh(*doc, OffsetMode::Add), rep = motion_from_bvh(*doc, OffsetMode::Replace);
      double worst = 0, ambiguity = 0;
      for (int fr = 0; fr < m.clip.num_frames(); fr += 3) {
        const auto a = fk_positions(m.skeleton, m.clip, fr);
        const auto b = fk_positions(add->skeleton, add->clip, fr);
        const auto c = fk_positions(rep->skeleton, rep->clip, fr);
        for (std::size_t j = 0; j < a.size(); ++j) {
          worst = std::max(worst, length(a[j] - b[j]));
          ambiguity = std::max(ambiguity, length(b[j] - c[j]));
        }
      }
      EXPECT_LT(worst, 1e-6) << f << " order " << (order ? euler_order_name(*order) : "own");
      EXPECT_LT(ambiguity, 1e-9) << f;
    }
  }
}

TEST(SharedData, OffsetModeDecisionsPerSource) {
  const std::string root = test::shared_data();
  if (root.empty()) GTEST_SKIP() << "shared data absent";
  struct Case {
    const char* file;
    OffsetMode mode;
  };
  const Case cases[] = {
      {"bandai-namco/dataset-2_walk_normal_001.bvh", OffsetMode::Replace},  // channels equal OFFSET
      {"cmu-iclone/001_01.bvh", OffsetMode::Add},                           // CC_Base_Hip root displacements
      {"cmu-iclone/007_04.bvh", OffsetMode::Add},
      {"mixamo-ganimator/Joe_Walk-In-Circle.bvh", OffsetMode::Replace},  // OFFSET holds hip height
      {"truebones-ganimator/Crab-dance-long.bvh", OffsetMode::Replace},
  };
  for (const Case& c : cases) {
    auto lm = load_motion(root + "/" + c.file);
    ASSERT_TRUE(lm.ok());
    EXPECT_EQ(lm->bvh.offset_mode, c.mode) << c.file << ": " << lm->bvh.reason;
    if (std::string(c.file).find("Crab") != std::string::npos) continue;  // no human feet to check
    // Humanoid feet end up near the ground (not a metre under it, not doubled bone lengths).
    const Bounds b = motion_bounds(lm->motion.skeleton, lm->motion.clip);
    const double height = b.max.y - b.min.y;
    EXPECT_GT(b.min.y, -0.1 * height) << c.file;
    EXPECT_LT(b.min.y, 0.15 * height) << c.file;
  }
}
