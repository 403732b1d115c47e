// Transitions, pruning and strongly connected components.
#include "segue/graph/transitions.h"
#include "segue/io/load.h"
#include "segue/sample/locomotion.h"
#include "test_util.h"

using namespace segue;

namespace {
FrameFeatures frames(std::vector<int> clip_lengths) {
  FrameFeatures f;
  int n = 0;
  for (int len : clip_lengths) {
    f.clip_start.push_back(n);
    n += len;
  }
  f.clip_start.push_back(n);
  f.num_frames = n;
  return f;
}
}  // namespace

TEST(Scc, CycleThroughTwoClips) {
  const FrameFeatures f = frames({10, 10});
  int size = 0;
  // A5 -> B12 and B15 -> A2: the cycle A2..A5, B12..B15.
  const auto c = largest_component(f, {{5, 12, 0, 1}, {15, 2, 0, 1}}, &size);
  EXPECT_EQ(size, 8);
  for (int i = 0; i < 20; ++i) EXPECT_EQ(c[static_cast<std::size_t>(i)] == 0, (i >= 2 && i <= 5) || (i >= 12 && i <= 15)) << i;
  // No transitions: no cycle at all.
  EXPECT_EQ(largest_component(f, {}, &size)[0], -1);
  EXPECT_EQ(size, 0);
}

TEST(Scc, MillionFramesNeedNoRecursion) {
  const FrameFeatures f = frames({1000000});
  int size = 0;
  const auto c = largest_component(f, {{999999, 0, 0, 1}}, &size);
  EXPECT_EQ(size, 1000000);
  EXPECT_EQ(c[500000], 0);
}

TEST(Transitions, PrunedGraphOnSampleMotion) {
  const Skeleton s = sample_humanoid();
  std::vector<Clip> clips;
  std::vector<std::uint8_t> contacts;
  for (const auto& spec : builtin_sample_specs()) {
    clips.push_back(generate_locomotion(s, spec, 30));
    for (const auto& c : locomotion_contacts(spec, 30, clips.back().num_frames()))
      contacts.push_back(static_cast<std::uint8_t>((c[0] ? 1 : 0) | (c[1] ? 2 : 0)));
  }
  std::vector<const Clip*> ptrs;
  for (const auto& c : clips) ptrs.push_back(&c);
  const FrameFeatures f = compute_features(s, ptrs);
  TransitionOptions o;
  const TransitionGraph g = build_transitions(f, contacts, o);
  const auto& k = g.counts;
  EXPECT_EQ(k.pairs, static_cast<long long>(f.num_frames - static_cast<int>(clips.size())) * f.num_frames);  // rows i+1 of a clip's frames but its first
  EXPECT_LT(k.local_minima, k.pairs / 10);
  EXPECT_GE(k.local_minima, k.after_contacts);
  EXPECT_GE(k.after_contacts, k.after_threshold);
  EXPECT_GE(k.after_threshold, k.after_trivial);
  EXPECT_GE(k.after_trivial, k.after_dead_ends);
  EXPECT_GT(k.after_dead_ends, 20);
  EXPECT_GT(g.sigma, 0);
  for (const Transition& t : g.transitions) {
    EXPECT_EQ(g.component[static_cast<std::size_t>(t.from)], 0);
    EXPECT_EQ(g.component[static_cast<std::size_t>(t.to)], 0);
    EXPECT_GE(t.probability, o.min_probability);
    EXPECT_EQ(contacts[static_cast<std::size_t>(t.from) + 1], contacts[static_cast<std::size_t>(t.to)]);
    const double d = t.distance;
    EXPECT_NEAR(d, frame_distance_reference(f, t.from + 1, t.to), 1e-4 * (1 + d));
    if (f.clip_of(t.from) == f.clip_of(t.to)) {
      EXPECT_GT(t.to, t.from + 1 + o.trivial_frames);
    }
  }
  // Walk cycles repeat: a large share of frames can continue forever.
  EXPECT_GT(g.frames_in_largest, f.num_frames / 2);
  // The same graph with the local-maxima rule off keeps a superset of pairs.
  TransitionOptions all = o;
  all.prune_local_maxima = false;
  const TransitionGraph h = build_transitions(f, contacts, all);
  EXPECT_GE(h.counts.after_trivial, g.counts.after_trivial);
  EXPECT_DOUBLE_EQ(h.sigma, g.sigma);
}

TEST(Transitions, BandaiLocomotionStaysConnected) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "170M pairs: release builds only";
#endif
  const std::string root = test::shared_data();
  if (root.empty()) GTEST_SKIP() << "shared data absent";
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(root + "/bandai-namco"))
    if (e.path().filename().string().rfind("dataset-2_", 0) == 0) files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  ASSERT_EQ(files.size(), 86u);
  std::vector<LoadedMotion> lm;
  std::vector<const Clip*> ptrs;
  std::vector<std::uint8_t> contacts;
  std::vector<int> type;  // 0 walk, 1 run, 2 turn left, 3 turn right
  for (const auto& f : files) {
    lm.push_back(std::move(load_motion(f)).value());
    const Skeleton& s = lm.back().motion.skeleton;
    const auto c = foot_contacts(s, lm.back().motion.clip, s.find("Foot_L"), s.find("Foot_R"), 4.0, 40.0);
    contacts.insert(contacts.end(), c.begin(), c.end());
    const std::string n = std::filesystem::path(f).filename().string();
    type.push_back(n.find("turn-left") != std::string::npos ? 2 : n.find("turn-right") != std::string::npos ? 3 : n.find("run") != std::string::npos ? 1 : 0);
  }
  for (const auto& m : lm) ptrs.push_back(&m.motion.clip);
  const FrameFeatures f = compute_features(lm[0].motion.skeleton, ptrs);
  const TransitionGraph g = build_transitions(f, contacts);
  const double share = static_cast<double>(g.frames_in_largest) / f.num_frames;
  long long m[4][4] = {};
  for (const Transition& t : g.transitions) ++m[type[static_cast<std::size_t>(f.clip_of(t.from))]][type[static_cast<std::size_t>(f.clip_of(t.to))]];
  std::printf("bandai: %d frames, %lld pairs, %lld local minima, %lld after contacts, %lld after threshold, %lld after trivial, %lld kept; %.1f%% of frames in the largest SCC\n",
              f.num_frames, g.counts.pairs, g.counts.local_minima, g.counts.after_contacts, g.counts.after_threshold, g.counts.after_trivial, g.counts.after_dead_ends, 100 * share);
  const char* names[4] = {"walk", "run", "turn-left", "turn-right"};
  std::printf("%-11s %8s %8s %10s %10s\n", "from \\ to", names[0], names[1], names[2], names[3]);
  for (int a = 0; a < 4; ++a) std::printf("%-11s %8lld %8lld %10lld %10lld\n", names[a], m[a][0], m[a][1], m[a][2], m[a][3]);
  EXPECT_GE(share, 0.9);
  for (int a = 0; a < 4; ++a)
    for (int b = 0; b < 4; ++b) EXPECT_GT(m[a][b], 0) << names[a] << " -> " << names[b];
}
