#include "segue/graph/clip_pair_bests.h"

#include <algorithm>

#include "segue/base/assert.h"

namespace segue {

void ClipPairBests::reset(int clips, int keep, bool grouped) {
  SEGUE_ASSERT(clips >= 0 && keep >= 1, "ClipPairBests: a clip count and a positive keep");
  clips_ = clips;
  keep_ = keep;
  out_.assign(static_cast<std::size_t>(clips), List{});
  in_.assign(static_cast<std::size_t>(clips), List{});
  grouped_ = grouped;
  groups_ = grouped ? (clips + kGroup - 1) / kGroup : 0;
  const std::size_t cells = static_cast<std::size_t>(clips) * static_cast<std::size_t>(groups_);
  out_group_.assign(cells, Candidate{0, 0, kNoCandidate});
  in_group_.assign(cells, Candidate{0, 0, kNoCandidate});
}

void ClipPairBests::List::find_worst() {
  worst = 0;
  for (std::size_t k = 1; k < e.size(); ++k)
    if (better(e[static_cast<std::size_t>(worst)].c, e[k].c)) worst = static_cast<int>(k);
}

// The pair already held: lowered if c is better. Otherwise taken while there is room, or in place
// of the worst when c is better than it.
bool ClipPairBests::List::offer(int other, const Candidate& c, int keep) {
  for (std::size_t k = 0; k < e.size(); ++k)
    if (e[k].other == other) {
      if (!better(c, e[k].c)) return false;
      e[k].c = c;
      if (static_cast<int>(k) == worst) find_worst();
      return true;
    }
  if (static_cast<int>(e.size()) < keep) {
    if (e.empty()) e.reserve(8);
    e.push_back({other, c});
    if (static_cast<int>(e.size()) == keep) find_worst();
    return true;
  }
  Entry& w = e[static_cast<std::size_t>(worst)];
  if (!better(c, w.c)) return false;
  w = {other, c};
  find_worst();
  return true;
}

bool ClipPairBests::offer(int a, int b, const Candidate& c) {
  SEGUE_ASSERT(a != b && a >= 0 && b >= 0 && a < clips_ && b < clips_, "ClipPairBests::offer: two different clips of the set");
  const bool o = out_[static_cast<std::size_t>(a)].offer(b, c, keep_);
  const bool i = in_[static_cast<std::size_t>(b)].offer(a, c, keep_);
  bool g = false;
  if (!grouped_) return o || i;
  if (Candidate& x = out_group_at(a, group_of(b)); better(c, x)) {
    x = c;
    g = true;
  }
  if (Candidate& x = in_group_at(group_of(a), b); better(c, x)) {
    x = c;
    g = true;
  }
  return o || i || g;
}

void ClipPairBests::merge(const ClipPairBests& o) {
  if (o.empty()) return;
  if (empty()) {
    *this = o;
    return;
  }
  SEGUE_ASSERT(clips_ == o.clips_ && keep_ == o.keep_, "ClipPairBests::merge: different clip counts");
  for (int a = 0; a < clips_; ++a)
    for (const Entry& x : o.out_[static_cast<std::size_t>(a)].e) offer(a, x.other, x.c);
  for (int b = 0; b < clips_; ++b)
    for (const Entry& x : o.in_[static_cast<std::size_t>(b)].e) offer(x.other, b, x.c);
  // A group's best is the best of its pair too: offered like the lists' entries (clips from the
  // candidate's frames are not known here, so through the group's cell).
  if (!grouped_ || !o.grouped_) return;
  for (int a = 0; a < clips_; ++a)
    for (int g = 0; g < groups_; ++g)
      if (const Candidate& x = o.out_group(a, g); better(x, out_group_at(a, g))) out_group_at(a, g) = x;
  for (int b = 0; b < clips_; ++b)
    for (int g = 0; g < groups_; ++g)
      if (const Candidate& x = o.in_group(g, b); better(x, in_group_at(g, b))) in_group_at(g, b) = x;
}

void ClipPairBests::grow(int clips) {
  SEGUE_ASSERT(clips >= clips_, "ClipPairBests::grow: clips only grow");
  out_.resize(static_cast<std::size_t>(clips));
  in_.resize(static_cast<std::size_t>(clips));
  const int groups = grouped_ ? (clips + kGroup - 1) / kGroup : 0;
  const auto relayout = [&](const std::vector<Candidate>& old) {
    std::vector<Candidate> m(static_cast<std::size_t>(clips) * static_cast<std::size_t>(groups), Candidate{0, 0, kNoCandidate});
    for (int c = 0; c < clips_; ++c)
      for (int g = 0; g < groups_; ++g)
        m[static_cast<std::size_t>(c) * static_cast<std::size_t>(groups) + static_cast<std::size_t>(g)] =
            old[static_cast<std::size_t>(c) * static_cast<std::size_t>(groups_) + static_cast<std::size_t>(g)];
    return m;
  };
  out_group_ = relayout(out_group_);
  in_group_ = relayout(in_group_);
  groups_ = groups;
  clips_ = clips;
}

std::vector<Candidate> ClipPairBests::entries() const {
  std::vector<Candidate> all;
  for (const List& l : out_)
    for (const Entry& x : l.e) all.push_back(x.c);
  for (const List& l : in_)
    for (const Entry& x : l.e) all.push_back(x.c);
  for (const auto* side : {&out_group_, &in_group_})
    for (const Candidate& c : *side)
      if (c.distance < kNoCandidate) all.push_back(c);
  std::sort(all.begin(), all.end(), by_position);
  // A pair's entry in several places is the same candidate (each holds its pair's best).
  all.erase(std::unique(all.begin(), all.end(), [](const Candidate& x, const Candidate& y) { return x.from == y.from && x.to == y.to; }), all.end());
  return all;
}

std::size_t ClipPairBests::bytes() const {
  std::size_t b = (out_.capacity() + in_.capacity()) * sizeof(List) + (out_group_.capacity() + in_group_.capacity()) * sizeof(Candidate);
  for (const auto* side : {&out_, &in_})
    for (const List& l : *side) b += l.e.capacity() * sizeof(Entry);
  return b;
}

}  // namespace segue
