// Frame features and distances: invariances, and the fast kernel against the per-pair reference.
#include <random>

#include "segue/graph/distance.h"
#include "segue/graph/features.h"
#include "segue/io/load.h"
#include "segue/sample/locomotion.h"
#include "test_util.h"

using namespace segue;

namespace {
// Relative agreement within 1e-5, measured against max(D, floor) where floor is 1% of the median
// pair distance: frames closer than that (a fraction of a degree per joint: neighbours in time)
// are compared in absolute terms, since float32 inputs cannot resolve them to 1e-5 relative.
void expect_kernel_matches_reference(const FrameFeatures& f, int stride) {
  const DistanceKernel k(f);
  const int n = f.num_frames;
  std::vector<int> rows;
  for (int i = 0; i < n; i += stride) rows.push_back(i);
  std::vector<double> all;
  for (int i : rows)
    for (int j = 0; j < n; j += 7) all.push_back(frame_distance_reference(f, i, j));
  std::nth_element(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(all.size() / 2), all.end());
  const double floor = 0.01 * all[all.size() / 2];
  std::vector<float> out(static_cast<std::size_t>(n));
  double worst = 0, worst_above = 0;
  long long pairs = 0, below = 0;
  for (int i : rows) {
    k.block(i, i + 1, 0, n, out);
    for (int j = 0; j < n; j += 1 + (j % 3)) {
      const double ref = frame_distance_reference(f, i, j);
      const double got = out[j];
      const double err = std::fabs(got - ref) / std::max(ref, floor);
      worst = std::max(worst, err);
      if (ref >= floor) worst_above = std::max(worst_above, std::fabs(got - ref) / ref);
      below += ref < floor;
      ++pairs;
      ASSERT_LE(err, 1e-5) << "pair " << i << ", " << j << ": fast " << got << " reference " << ref << " (floor " << floor << ")";
    }
  }
  std::printf("distance kernel vs reference: %lld pairs, largest relative difference %.2g (%lld pairs closer than %.3g compared against it: %.2g)\n", pairs,
              worst_above, below, floor, worst);
}
}  // namespace

TEST(Distance, BlocksOfAnyShapeAgreeWithSingleRows) {
  const Skeleton s = sample_humanoid();
  const Clip a = generate_locomotion(s, builtin_sample_specs()[0], 30), b = generate_locomotion(s, builtin_sample_specs()[4], 30);
  const FrameFeatures f = compute_features(s, {&a, &b});
  const DistanceKernel k(f);
  const int n = f.num_frames;
  std::vector<float> row(static_cast<std::size_t>(n)), blk(static_cast<std::size_t>(n) * 11);
  for (const auto& [i0, i1, j0, j1] : std::vector<std::array<int, 4>>{{0, 7, 3, 40}, {5, 16, 0, n}, {n - 3, n, n - 17, n}, {100, 101, 50, 51}}) {
    k.block(i0, i1, j0, j1, blk);
    for (int i = i0; i < i1; ++i) {
      k.block(i, i + 1, 0, n, row);
      for (int j = j0; j < j1; ++j)
        ASSERT_EQ(blk[static_cast<std::size_t>(i - i0) * static_cast<std::size_t>(j1 - j0) + static_cast<std::size_t>(j - j0)], row[j]) << i << "," << j;
    }
  }
}

TEST(Features, PlaceAndHeadingAreFactoredOut) {
  const Skeleton s = sample_humanoid();
  const Clip a = generate_locomotion(s, builtin_sample_specs()[2], 30);  // turning walk
  Clip b = a;
  const Quat turn = quat_from_axis_index(1, 1.3);
  for (int f = 0; f < b.num_frames(); ++f) {
    b.rotation(f, 0) = turn * b.rotation(f, 0);
    b.translation(f, 0) = quat_rotate(turn, b.translation(f, 0)) + Vec3{250, 0, -80};
  }
  const FrameFeatures f = compute_features(s, {&a, &b});
  ASSERT_EQ(f.num_frames, 2 * a.num_frames());
  EXPECT_EQ(f.clip_of(a.num_frames()), 1);
  for (int i = 0; i < a.num_frames(); i += 7) {
    EXPECT_LT(frame_distance_reference(f, i, a.num_frames() + i), 1e-12);
    EXPECT_LT(frame_distance_reference(f, i, i), 1e-12);  // acos(1 - eps): the reference is plain, not exact at 0
    EXPECT_DOUBLE_EQ(frame_distance_reference(f, i, i + 3), frame_distance_reference(f, i + 3, i));
  }
  // A run is far from a walk; a walk is near a later cycle of itself.
  const Clip run = generate_locomotion(s, builtin_sample_specs()[1], 30);
  const FrameFeatures g = compute_features(s, {&a, &run});
  EXPECT_GT(frame_distance_reference(g, 10, a.num_frames() + 10), 10 * frame_distance_reference(g, 10, 11));
}

TEST(Distance, KernelMatchesReferenceOnSampleMotion) {
  const Skeleton s = sample_humanoid();
  std::vector<Clip> clips;
  for (const auto& spec : builtin_sample_specs()) clips.push_back(generate_locomotion(s, spec, 30));
  std::vector<const Clip*> ptrs;
  for (const auto& c : clips) ptrs.push_back(&c);
  std::vector<double> jw(21, 1.0);
  jw.at(3) = 0.0;  // a zero weight is skipped by the kernel and must still agree
  FeatureWeights w;
  w.joint = jw;
  expect_kernel_matches_reference(compute_features(s, ptrs, w), 37);
}

TEST(Distance, KernelMatchesReferenceOnRandomPoses) {
  SkeletonBuilder b;
  b.add_joint("root", -1, {0, 90, 0});
  for (int j = 1; j < 12; ++j) b.add_joint("j" + std::to_string(j), j - 1, {0, 10, 0});
  const Skeleton s = std::move(b.build()).value();
  std::mt19937_64 rng(9);
  std::normal_distribution<double> n;
  Clip c(12, 400, 1.0 / 30);
  for (int f = 0; f < 400; ++f)
    for (int j = 0; j < 12; ++j) {
      c.rotation(f, j) = quat_normalize({n(rng), n(rng), n(rng), n(rng)});
      c.translation(f, j) = j == 0 ? Vec3{n(rng) * 100, 90 + n(rng) * 10, n(rng) * 100} : Vec3{0, 10, 0};
    }
  expect_kernel_matches_reference(compute_features(s, {&c}), 13);
}

TEST(Distance, KernelMatchesReferenceOnRealFrames) {
  const std::string root = test::shared_data();
  if (root.empty()) GTEST_SKIP() << "shared data absent";
  std::vector<LoadedMotion> lm;
  for (const char* f : {"dataset-2_walk_normal_001.bvh", "dataset-2_run_normal_001.bvh", "dataset-2_walk-turn-left_normal_001.bvh"})
    lm.push_back(std::move(load_motion(root + "/bandai-namco/" + f)).value());
  std::vector<const Clip*> ptrs;
  for (const auto& m : lm) ptrs.push_back(&m.motion.clip);
  expect_kernel_matches_reference(compute_features(lm[0].motion.skeleton, ptrs), 11);
}
