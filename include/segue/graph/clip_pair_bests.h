#pragma once
// The connect rule's state, two parts (better() order throughout: distance, then position):
//   nearest  for each clip, the best candidate to each of its `keep` nearest other clips (out)
//            and from each of its `keep` nearest (in), "nearest" ranking clip pairs by their best
//            candidate: the weak links within a kind of motion;
//   groups   for each clip and each group of kGroup consecutive clips (clip / kGroup), the best
//            candidate from the clip into the group and from the group into the clip: links to
//            every part of the database, so that kinds whose frames are never close (a walk and a
//            run) stay joined however many clips of its own kind a clip has (nearest clips alone
//            left the benchmark's hour, 684 clips of mirrored and time-warped copies, with 79% of
//            its frames in the largest component; docs/motion_database.md).
// Groups are fixed by clip index, so clips added at the end never regroup the old ones.
//
// Memory: nearest is clips x 2 x keep entries (16 bytes), linear in the clips; groups are
// clips^2 / kGroup x 2 candidates (12 bytes): the best of every ordered pair of clips was
// clips^2 x 12 bytes per scan and per thread (38 GB at forty hours), groups divide it by 64. A
// scan's threads keep lists only (grouped() false) and share one copy of the groups.
//
// Exact under any split of the work: a part's lists hold, per clip, the best `keep` among the
// clip pairs it saw, each at its best so far. The true best `keep` of a clip are each the best of
// their pair in some part, and no part can rank more than keep - 1 pairs above them (a part's
// value of a pair is never below the true one), so the merged lists are the whole's. The same
// argument makes incremental builds (merge the stored lists with the new clips' pairs) equal a
// full build, and reloading the stored entries rebuild the lists.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "segue/graph/candidate.h"

namespace segue {

class ClipPairBests {
 public:
  static constexpr int kKeep = 128;  // nearest clips kept per clip and direction
  static constexpr int kGroup = 64;  // clips per group
  ClipPairBests() = default;
  explicit ClipPairBests(int clips, int keep = kKeep) { reset(clips, keep); }
  // grouped false: the nearest-clip lists only (a scan's threads share one copy of the groups,
  // PairScanRun, and merge their lists into one that has them).
  void reset(int clips, int keep = kKeep, bool grouped = true);
  bool grouped() const { return grouped_; }
  int clips() const { return clips_; }
  int keep() const { return keep_; }
  bool empty() const { return clips_ == 0; }
  // Offers c (from clip a to clip b, a != b). Returns whether either list took it. O(keep).
  bool offer(int a, int b, const Candidate& c);
  // The distance a candidate of clip a (as source) or b (as target) must not exceed to be taken
  // by that list: its keep-th entry's, +inf while it has fewer (ties may still be taken: compare
  // with <=).
  float out_limit(int a) const { return out_[static_cast<std::size_t>(a)].limit(keep_); }
  float in_limit(int b) const { return in_[static_cast<std::size_t>(b)].limit(keep_); }
  int groups() const { return groups_; }
  static int group_of(int clip) { return clip / kGroup; }
  // The best candidate so far from clip a into group g, and from group g into clip b
  // (kNoCandidate: none).
  const Candidate& out_group(int a, int g) const {
    return out_group_[static_cast<std::size_t>(a) * static_cast<std::size_t>(groups_) + static_cast<std::size_t>(g)];
  }
  const Candidate& in_group(int g, int b) const {
    return in_group_[static_cast<std::size_t>(b) * static_cast<std::size_t>(groups_) + static_cast<std::size_t>(g)];
  }
  void merge(const ClipPairBests& other);  // same clip count, or this one empty; other's groups only if both have them
  void grow(int clips);                    // clips added at the end keep the lists
  // Each pair of clips held by either list, once, sorted by (from, to).
  std::vector<Candidate> entries() const;
  // Rebuilds from entries (a file's): clip_of maps a frame to its clip.
  template <class ClipOf>
  void assign(int clips, const std::vector<Candidate>& entries, ClipOf clip_of) {
    reset(clips, keep_ > 0 ? keep_ : kKeep);
    for (const Candidate& c : entries) offer(clip_of(c.from), clip_of(c.to), c);
  }
  // Applies f to every held candidate (both lists), for remapping frames that keeps each
  // candidate's clips (transition frames to rows).
  template <class F>
  void for_each(F f) {
    for (auto* side : {&out_, &in_})
      for (List& l : *side)
        for (Entry& e : l.e) f(e.c);
    for (auto* side : {&out_group_, &in_group_})
      for (Candidate& c : *side)
        if (c.distance < kNoCandidate) f(c);
  }
  std::size_t bytes() const;  // heap memory held

 private:
  struct Entry {
    int other;  // the clip at the list's other end
    Candidate c;
  };
  struct List {
    std::vector<Entry> e;  // at most keep; unordered
    int worst = -1;        // index of the entry no better than any other, when full
    float limit(int keep) const { return static_cast<int>(e.size()) < keep ? 3.4e38f : e[static_cast<std::size_t>(worst)].c.distance; }
    bool offer(int other, const Candidate& c, int keep);
    void find_worst();
  };
  Candidate& out_group_at(int a, int g) { return out_group_[static_cast<std::size_t>(a) * static_cast<std::size_t>(groups_) + static_cast<std::size_t>(g)]; }
  Candidate& in_group_at(int g, int b) { return in_group_[static_cast<std::size_t>(b) * static_cast<std::size_t>(groups_) + static_cast<std::size_t>(g)]; }
  int clips_ = 0, keep_ = kKeep, groups_ = 0;
  bool grouped_ = true;
  std::vector<List> out_, in_;
  std::vector<Candidate> out_group_, in_group_;  // clips x groups each (row: the clip)
};

}  // namespace segue
