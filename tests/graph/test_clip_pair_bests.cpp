#include "segue/graph/clip_pair_bests.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <random>
#include <set>
#include <tuple>
#include <vector>

namespace segue {
namespace {

// Random candidates over `clips` clips of 10 frames each (frame f is in clip f / 10), with
// repeated distances so that ties between pairs are decided by position.
std::vector<Candidate> random_candidates(int clips, int n, std::mt19937& rng) {
  std::uniform_int_distribution<int> frame(0, clips * 10 - 1), level(0, 40);
  std::vector<Candidate> v;
  while (static_cast<int>(v.size()) < n) {
    const Candidate c{frame(rng), frame(rng), static_cast<float>(level(rng)) * 0.25f};
    if (c.from / 10 != c.to / 10) v.push_back(c);
  }
  return v;
}

// The definition: each ordered pair's best (better()), then per clip the `keep` best pairs as
// source and as target, and per clip and group of kGroup clips the best pair from the clip into
// the group and from the group into the clip; the union of all, sorted by position.
std::vector<Candidate> plain(const std::vector<Candidate>& all, int clips, int keep) {
  std::map<std::pair<int, int>, Candidate> best;
  for (const Candidate& c : all) {
    const auto key = std::make_pair(c.from / 10, c.to / 10);
    const auto it = best.find(key);
    if (it == best.end() || better(c, it->second)) best[key] = c;
  }
  std::set<std::pair<int, int>> chosen;
  for (int side = 0; side < 2; ++side)
    for (int k = 0; k < clips; ++k) {
      std::vector<Candidate> mine;
      for (const auto& [key, c] : best)
        if ((side == 0 ? key.first : key.second) == k) mine.push_back(c);
      std::sort(mine.begin(), mine.end(), better);
      for (int q = 0; q < std::min<int>(keep, static_cast<int>(mine.size())); ++q) chosen.insert({mine[q].from, mine[q].to});
    }
  std::map<std::tuple<int, int, int>, Candidate> group;  // (side, clip, group)
  for (const auto& [key, c] : best)
    for (int side = 0; side < 2; ++side) {
      const auto k =
          side == 0 ? std::make_tuple(0, key.first, key.second / ClipPairBests::kGroup) : std::make_tuple(1, key.second, key.first / ClipPairBests::kGroup);
      const auto it = group.find(k);
      if (it == group.end() || better(c, it->second)) group[k] = c;
    }
  for (const auto& [k, c] : group) chosen.insert({c.from, c.to});
  std::vector<Candidate> out;
  for (const auto& [key, c] : best)
    if (chosen.count({c.from, c.to})) out.push_back(c);
  std::sort(out.begin(), out.end(), by_position);
  return out;
}

void expect_equal(const std::vector<Candidate>& a, const std::vector<Candidate>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].from, b[k].from);
    EXPECT_EQ(a[k].to, b[k].to);
    EXPECT_EQ(a[k].distance, b[k].distance);
  }
}

const auto clip_of = [](int frame) { return frame / 10; };

// Any order of offers, any split into parts merged, and a rebuild from the entries all give the
// definition's lists.
TEST(ClipPairBests, EqualTheDefinitionUnderAnySplitAndOrder) {
  std::mt19937 rng(3);
  for (const int clips : {2, 5, 40, 200}) {
    for (const int keep : {1, 3, 64}) {
      std::vector<Candidate> all = random_candidates(clips, clips > 100 ? 30000 : 3000, rng);
      const std::vector<Candidate> want = plain(all, clips, keep);
      ClipPairBests whole(clips, keep);
      for (const Candidate& c : all) whole.offer(clip_of(c.from), clip_of(c.to), c);
      expect_equal(whole.entries(), want);
      std::shuffle(all.begin(), all.end(), rng);
      ClipPairBests parts[3] = {ClipPairBests(clips, keep), ClipPairBests(clips, keep), ClipPairBests(clips, keep)};
      for (std::size_t k = 0; k < all.size(); ++k) parts[k % 3].offer(clip_of(all[k].from), clip_of(all[k].to), all[k]);
      ClipPairBests merged;
      for (const ClipPairBests& p : parts) merged.merge(p);
      expect_equal(merged.entries(), want);
      ClipPairBests again(clips, keep);
      again.assign(clips, merged.entries(), clip_of);
      expect_equal(again.entries(), want);
    }
  }
}

// A list's limit is its keep-th best once full: what the scan's bounds stop above.
TEST(ClipPairBests, LimitsAreTheKeepthBest) {
  ClipPairBests b(4, 2);
  EXPECT_GT(b.out_limit(0), 1e38f);
  b.offer(0, 1, {0, 10, 3.0f});
  EXPECT_GT(b.out_limit(0), 1e38f);
  b.offer(0, 2, {1, 20, 5.0f});
  EXPECT_EQ(b.out_limit(0), 5.0f);
  b.offer(0, 3, {2, 30, 4.0f});  // replaces the pair at 5
  EXPECT_EQ(b.out_limit(0), 4.0f);
  b.offer(0, 1, {3, 11, 1.0f});  // a better candidate of a held pair
  EXPECT_EQ(b.out_limit(0), 4.0f);
  EXPECT_GT(b.in_limit(2), 1e38f);    // one source so far: room for more
  EXPECT_EQ(b.entries().size(), 3u);  // (0, 2) stays: clip 2's list as a target still holds it
}

// Growing keeps the lists (clips added at the end, as `segue add` does).
TEST(ClipPairBests, GrowKeepsTheLists) {
  std::mt19937 rng(9);
  const std::vector<Candidate> all = random_candidates(70, 5000, rng);  // two groups, then three
  ClipPairBests b(70, 2);
  for (const Candidate& c : all) b.offer(clip_of(c.from), clip_of(c.to), c);
  const auto before = b.entries();
  b.grow(140);
  EXPECT_EQ(b.clips(), 140);
  EXPECT_EQ(b.groups(), 3);
  expect_equal(b.entries(), before);
  b.offer(130, 0, {1305, 1, 0.0f});  // a clip of the new group: its cells and lists take it
  const auto after = b.entries();
  EXPECT_TRUE(std::any_of(after.begin(), after.end(), [](const Candidate& c) { return c.from == 1305 && c.to == 1; }));
  EXPECT_EQ(b.out_group(130, 0).from, 1305);
  EXPECT_EQ(b.in_group(2, 0).from, 1305);
}

}  // namespace
}  // namespace segue
