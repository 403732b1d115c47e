// Transitions, pruning and strongly connected components.
#include <map>
#include <random>
#include <set>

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
  for (int i = 0; i < 20; ++i) EXPECT_EQ(c[i] == 0, (i >= 2 && i <= 5) || (i >= 12 && i <= 15)) << i;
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
  const TransitionGraph g = build_transitions(f, contacts, o).graph;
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
    EXPECT_EQ(g.component[t.from], 0);
    EXPECT_EQ(g.component[t.to], 0);
    // Below the threshold only the best transition of a pair of clips (the connect rule).
    if (static_cast<double>(t.probability) < o.min_probability) {
      EXPECT_NE(f.clip_of(t.from), f.clip_of(t.to));
      EXPECT_GE(t.probability, std::exp(-o.connect_factor) * 0.999);
    }
    EXPECT_EQ(contacts[static_cast<std::size_t>(t.from) + 1], contacts[t.to]);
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
  const TransitionGraph h = build_transitions(f, contacts, all).graph;
  EXPECT_GE(h.counts.after_trivial, g.counts.after_trivial);
  EXPECT_DOUBLE_EQ(h.sigma, g.sigma);
}

namespace {
// The reference path: every D_{r,j} by the plain double formula (windowed), local minima by the
// definition, the contacts rule, then the same pruning. Near ties (a neighbour within 1e-6
// relative) may be decided either way by float and double; they are returned in `ties`.
CandidateScan reference_scan(const FrameFeatures& f, const std::vector<std::uint8_t>& contacts, int window, std::vector<std::pair<int, int>>* ties) {
  const int n = f.num_frames;
  std::vector<double> D(static_cast<std::size_t>(n) * static_cast<std::size_t>(n));
  for (int r = 0; r < n; ++r)
    for (int j = 0; j < n; ++j)
      D[static_cast<std::size_t>(r) * static_cast<std::size_t>(n) + static_cast<std::size_t>(j)] = window_distance_reference(f, r, j, window);
  const auto at = [&](int r, int j) { return D[static_cast<std::size_t>(r) * static_cast<std::size_t>(n) + static_cast<std::size_t>(j)]; };
  CandidateScan s;
  s.grow(static_cast<int>(f.clip_start.size()) - 1);
  for (int r = 1; r < n; ++r) {
    const int ci = f.clip_of(r);
    if (f.clip_of(r - 1) != ci) continue;
    for (int j = 0; j < n; ++j) {
      ++s.pairs;
      if (j == r) continue;
      const int cj = f.clip_of(j);
      const double d = at(r, j);
      bool minimum = true, tie = false;
      for (int dr = -1; dr <= 1; ++dr)
        for (int dj = -1; dj <= 1; ++dj) {
          const int rr = r + dr, jj = j + dj;
          if ((dr == 0 && dj == 0) || rr < 1 || rr >= n || jj < 0 || jj >= n || f.clip_of(rr) != ci || f.clip_of(rr - 1) != ci || f.clip_of(jj) != cj) continue;
          const double e = at(rr, jj);
          const bool earlier = dr < 0 || (dr == 0 && dj < 0);
          if (e < d || (earlier && e == d)) minimum = false;
          if (std::fabs(e - d) <= 1e-6 * std::max(d, 1e-9)) tie = true;
        }
      if (tie && ties) ties->push_back({r - 1, j});
      if (!minimum) continue;
      ++s.local_minima;
      if (!contacts.empty() && contacts[r] != contacts[j]) continue;
      ++s.after_contacts;
      s.histogram.add(static_cast<float>(d));
      if (ci != cj) s.pair_best.offer(ci, cj, {r - 1, j, static_cast<float>(d)});
      s.candidates.push_back({r - 1, j, static_cast<float>(d)});
    }
  }
  s.sort();
  return s;
}

void expect_same_pair_bests(const ClipPairBests& a, const ClipPairBests& b) {
  const std::vector<Candidate> x = a.entries(), y = b.entries();
  ASSERT_EQ(x.size(), y.size());
  for (std::size_t k = 0; k < x.size(); ++k) {
    EXPECT_EQ(x[k].from, y[k].from);
    EXPECT_EQ(x[k].to, y[k].to);
    EXPECT_EQ(x[k].distance, y[k].distance);
  }
}

struct SampleSet {
  std::vector<Clip> clips;
  std::vector<std::uint8_t> contacts;
  FrameFeatures features;
};
// The sample motions, optionally with a little capture-like noise (rotations jittered by up to
// `jitter` radians), which breaks their exact repeats and so the ties between them.
SampleSet sample_set(double fps, double jitter = 0) {
  SampleSet s;
  const Skeleton sk = sample_humanoid();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  for (const auto& spec : builtin_sample_specs()) {
    s.clips.push_back(generate_locomotion(sk, spec, fps));
    if (jitter > 0)
      for (int f = 0; f < s.clips.back().num_frames(); ++f)
        for (int j = 0; j < sk.num_joints(); ++j) {
          Quat& q = s.clips.back().rotation(f, j);
          q = quat_normalize(q * quat_from_axis_index(static_cast<int>(rng() % 3), jitter * u(rng)));
        }
    for (const auto& c : locomotion_contacts(spec, fps, s.clips.back().num_frames()))
      s.contacts.push_back(static_cast<std::uint8_t>((c[0] ? 1 : 0) | (c[1] ? 2 : 0)));
  }
  std::vector<const Clip*> ptrs;
  for (const auto& c : s.clips) ptrs.push_back(&c);
  FeatureWeights w;
  w.length_unit = 0.01;  // the sample skeleton is in centimetres
  s.features = compute_features(sk, ptrs, w);
  return s;
}
}  // namespace

// The fast path (tiled float kernel, vectorized local-minimum scan, blocks over threads) against
// the plain double reference on every pair of the sample motions: the same candidates, the same
// counts, the same pruned graph.
TEST(Transitions, ScanEqualsTheReferencePath) {
  const SampleSet set = sample_set(15, 0.01);  // 525 frames: 275k pairs by the reference formula
  for (const int window : {1, 4}) {
    std::vector<std::pair<int, int>> ties;
    const CandidateScan ref = reference_scan(set.features, set.contacts, window, &ties);
    ScanOptions so;
    so.window = window;
    so.threads = 2;
    const PairScan scan(set.features, set.contacts, so);
    CandidateScan fast = scan.run_all();
    fast.sort();
    EXPECT_EQ(fast.pairs, ref.pairs);
    // Candidates equal, but for near ties.
    std::set<std::pair<int, int>> tie_set(ties.begin(), ties.end()), a, b;
    for (const auto& c : fast.candidates) a.insert({c.from, c.to});
    for (const auto& c : ref.candidates) b.insert({c.from, c.to});
    int differ = 0;
    for (const auto& p : a)
      if (!b.count(p)) {
        ++differ;
        EXPECT_TRUE(tie_set.count(p)) << "fast-only candidate " << p.first << " -> " << p.second;
      }
    for (const auto& p : b)
      if (!a.count(p)) {
        ++differ;
        EXPECT_TRUE(tie_set.count(p)) << "reference-only candidate " << p.first << " -> " << p.second;
      }
    std::size_t k = 0;
    for (const auto& c : fast.candidates) {
      while (k < ref.candidates.size() && (ref.candidates[k].from < c.from || (ref.candidates[k].from == c.from && ref.candidates[k].to < c.to))) ++k;
      if (k < ref.candidates.size() && ref.candidates[k].from == c.from && ref.candidates[k].to == c.to) {
        EXPECT_NEAR(c.distance, ref.candidates[k].distance, 1e-5 * std::max(0.05, static_cast<double>(ref.candidates[k].distance)));
      }
    }
    EXPECT_LE(differ, 2);
    std::printf("window %d: %zu candidates (reference %zu), %d decided differently, all near ties (%zu ties in the reference)\n", window,
                fast.candidates.size(), ref.candidates.size(), differ, ties.size());
    if (differ == 0) {
      // Local minima whose feet disagree are not candidates: a near tie among them may go either
      // way (the kernel sums the heaviest terms first, the reference in the formula's order).
      EXPECT_LE(std::abs(fast.local_minima - ref.local_minima), 4);
      EXPECT_EQ(fast.after_contacts, ref.after_contacts);
      const TransitionOptions o;
      const TransitionGraph gf = prune_candidates(set.features, fast, o), gr = prune_candidates(set.features, ref, o);
      EXPECT_NEAR(gf.sigma, gr.sigma, 1e-5 * gr.sigma);
      ASSERT_EQ(gf.transitions.size(), gr.transitions.size());
      for (std::size_t t = 0; t < gf.transitions.size(); ++t) {
        EXPECT_EQ(gf.transitions[t].from, gr.transitions[t].from);
        EXPECT_EQ(gf.transitions[t].to, gr.transitions[t].to);
      }
      EXPECT_EQ(gf.frames_in_largest, gr.frames_in_largest);
    }
  }
}

// Any split of the blocks merges to the same scan (what --mpi and add rely on).
TEST(Transitions, BlockSplitsMergeToTheSameScan) {
  const SampleSet set = sample_set(30);
  ScanOptions so;
  const PairScan scan(set.features, set.contacts, so);
  CandidateScan whole = scan.run_all();
  whole.sort();
  std::vector<int> even, odd;
  for (int b = 0; b < scan.num_blocks(); ++b) (b % 2 ? odd : even).push_back(b);
  CandidateScan parts = scan.run(even);
  parts.merge(scan.run(odd));
  parts.limit_per_frame(so.keep_per_frame);
  ASSERT_EQ(parts.candidates.size(), whole.candidates.size());
  for (std::size_t k = 0; k < whole.candidates.size(); ++k) {
    EXPECT_EQ(parts.candidates[k].from, whole.candidates[k].from);
    EXPECT_EQ(parts.candidates[k].to, whole.candidates[k].to);
    EXPECT_EQ(parts.candidates[k].distance, whole.candidates[k].distance);
  }
  expect_same_pair_bests(parts.pair_best, whole.pair_best);
  EXPECT_EQ(parts.histogram.to_sparse(), whole.histogram.to_sparse());
  // Pairs involving the last clip only, plus the rest's own pairs, make the whole.
  const int first_new = set.features.clip_start[4];
  std::vector<int> all;
  for (int b = 0; b < scan.num_blocks(); ++b) all.push_back(b);
  CandidateScan added = scan.run(all, first_new);
  EXPECT_EQ(added.pairs, static_cast<long long>(whole.pairs) - static_cast<long long>(first_new - 4) * first_new);
}

TEST(Transitions, HistogramQuantiles) {
  DistanceHistogram h;
  for (int i = 1; i <= 1000; ++i) h.add(static_cast<float>(i));
  EXPECT_NEAR(h.quantile(0.5), 500, 500 * 0.003);  // bins are 0.3% wide
  EXPECT_NEAR(h.quantile(0.1), 100, 100 * 0.003);
  const auto sparse = h.to_sparse();
  const DistanceHistogram back = DistanceHistogram::from_sparse(sparse);
  EXPECT_EQ(back.total(), 1000);
  EXPECT_EQ(back.quantile(0.9), h.quantile(0.9));
}

// limit_per_frame (counting sort by source frame, then each frame's best) against the plain
// definition: sort everything, keep each frame's `keep` best by better(), order by position. On
// narrow and wide ranges of source frames (the wide one takes std::sort), with ties in distance.
TEST(Transitions, LimitPerFrameMatchesThePlainDefinition) {
  std::mt19937 rng(5);
  for (int range : {1, 7, 256, 13037, 5000000}) {
    for (int keep : {0, 1, 3, 64}) {
      CandidateScan s;
      std::uniform_int_distribution<int> from(100, 100 + range - 1), to(0, 20000), dist(0, 50);
      std::set<std::pair<int, int>> seen;  // a scan never yields a pair twice
      while (s.candidates.size() < 4000) {
        const Candidate c{from(rng), to(rng), static_cast<float>(dist(rng)) * 0.25f};
        if (seen.insert({c.from, c.to}).second) s.candidates.push_back(c);
      }
      std::vector<Candidate> want = s.candidates;
      std::map<int, std::vector<Candidate>> by_frame;
      for (const Candidate& c : want) by_frame[c.from].push_back(c);
      want.clear();
      for (auto& [f, v] : by_frame) {
        std::sort(v.begin(), v.end(), better);
        if (keep > 0 && v.size() > static_cast<std::size_t>(keep)) v.resize(keep);
        std::sort(v.begin(), v.end(), [](const Candidate& a, const Candidate& b) { return a.to < b.to; });
        want.insert(want.end(), v.begin(), v.end());
      }
      s.limit_per_frame(keep);
      ASSERT_EQ(s.candidates.size(), want.size()) << range << " " << keep;
      for (std::size_t k = 0; k < want.size(); ++k) {
        EXPECT_EQ(s.candidates[k].from, want[k].from);
        EXPECT_EQ(s.candidates[k].to, want[k].to);
        EXPECT_EQ(s.candidates[k].distance, want[k].distance);
      }
    }
  }
}

// A clip's natural variation (what sigma per pair of clips is made of) is a property of the
// motion, not of its frame rate; a run varies more than a walk; a held pose gets the floor.
TEST(Transitions, VariationIsTheMotionsNotTheFrameRates) {
  const Skeleton s = sample_humanoid();
  const auto specs = builtin_sample_specs();
  const Clip walk30 = generate_locomotion(s, specs[0], 30), walk120 = generate_locomotion(s, specs[0], 120), walk24 = generate_locomotion(s, specs[0], 24);
  const Clip run30 = generate_locomotion(s, specs[1], 30);
  Clip held(s.num_joints(), 40, 1.0 / 30);
  for (int f = 0; f < 40; ++f)
    for (int j = 0; j < s.num_joints(); ++j) {
      held.rotation(f, j) = walk30.rotation(0, j);
      held.translation(f, j) = walk30.translation(0, j);
    }
  const FrameFeatures f = compute_features(s, {&walk30, &walk120, &walk24, &run30, &held});
  ASSERT_EQ(f.variation.size(), 5u);
  std::printf("variation: walk at 30 fps %.4g, 120 fps %.4g, 24 fps %.4g; run %.4g; held pose %.3g\n", f.variation[0], f.variation[1], f.variation[2],
              f.variation[3], f.variation[4]);
  // Within 15% (velocities are central differences over two frames, smoother at 30 fps than at
  // 120); distances of neighbouring frames alone would differ 16 times.
  EXPECT_NEAR(f.variation[1], f.variation[0], 0.15 * f.variation[0]);
  EXPECT_NEAR(f.variation[2], f.variation[0], 0.15 * f.variation[0]);
  EXPECT_GT(f.variation[3], 2 * f.variation[0]);
  EXPECT_EQ(f.variation[4], kMinVariation);
  // sigma of a pair: the factor times the mean of the two.
  TransitionOptions o;
  const SigmaModel m = sigma_of(f, CandidateScan{}, o);
  EXPECT_TRUE(m.per_pair());
  EXPECT_DOUBLE_EQ(m.of(0, 3), kVariationFactor * 0.5 * (f.variation[0] + f.variation[3]));
  EXPECT_DOUBLE_EQ(m.of(0, 3), m.of(3, 0));
  EXPECT_DOUBLE_EQ(m.largest(), kVariationFactor * f.variation[3]);
  o.sigma = 0.5;
  EXPECT_DOUBLE_EQ(sigma_of(f, CandidateScan{}, o).of(0, 3), 0.5);
}
