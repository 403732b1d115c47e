#pragma once
// A candidate transition: leave after frame `from`, land on frame `to` (rows of the database's
// frames), at the pair's distance (graph/distance.h).

namespace segue {

struct Candidate {
  int from = 0, to = 0;
  float distance = 0;
};
// The order candidates compete in: distance, then position (so every split of the work agrees).
inline bool better(const Candidate& a, const Candidate& b) {
  return a.distance != b.distance ? a.distance < b.distance : a.from != b.from ? a.from < b.from : a.to < b.to;
}
inline constexpr float kNoCandidate = 3.4e38f;

// Orders by (from, to).
inline bool by_position(const Candidate& a, const Candidate& b) { return a.from != b.from ? a.from < b.from : a.to < b.to; }

}  // namespace segue
