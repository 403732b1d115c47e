#pragma once
// Pruning the pair scan's candidates into the transitions a database keeps.
//
// Pruning (prune_candidates), each rule switchable and counted:
//   threshold    P_ij >= min_probability;
//   connect      (adds back) for each clip and its ClipPairBests::kKeep nearest other clips, in
//                both directions (graph/clip_pair_bests.h), the pair's best candidate when
//                the threshold dropped it and P >= exp(-connect_factor): kinds of motion whose
//                frames are never close (a walk and a run differ 50 times more than two walks)
//                stay connected through their best transitions, with the low probability that
//                keeps random walks off them, while the threshold keeps quality within each kind;
//   trivial      within one clip, no jump backward and none less than `trivial_frames` forward;
//   frame limit  each frame keeps its best max_per_frame transitions (a database of many similar
//                clips otherwise gives every frame hundreds of near-equal options);
//   dead ends    keep only transitions inside the largest strongly connected component of the
//                graph of frames (edges i -> i+1 within a clip, and the transitions), so every kept
//                frame can continue forever (iterative Tarjan: no recursion).
#include <cstdint>
#include <span>
#include <vector>

#include "segue/graph/features.h"
#include "segue/graph/pair_scan.h"
#include "segue/graph/transition.h"

namespace segue {

struct PruneCounts {
  long long pairs = 0;         // (i, j) pairs evaluated
  long long local_minima = 0;  // after the local-maxima rule (all pairs when it is off), playing on (j = i+1) excluded
  long long after_contacts = 0, after_threshold = 0, after_trivial = 0, after_dead_ends = 0;
  long long connected = 0;  // added by the connect rule after the frame limit
  long long after_frame_limit = 0;
};

// The sigma of every ordered pair of clips (source a, target b).
class SigmaModel {
 public:
  SigmaModel() = default;
  static SigmaModel uniform(double sigma);
  static SigmaModel per_clip(std::vector<double> variation, double factor);
  double of(int a, int b) const { return variation_.empty() ? sigma_ : factor_ * 0.5 * (variation_[a] + variation_[b]); }
  double largest() const;  // over all pairs
  double typical() const;  // one figure for messages: the median over ordered pairs (a, b) of different clips
  bool per_pair() const { return !variation_.empty(); }

 private:
  double sigma_ = 1, factor_ = 0;
  std::vector<double> variation_;
};

struct TransitionGraph {
  std::vector<Transition> transitions;  // sorted by (from, to)
  std::vector<int> component;           // per frame: 0 if in the largest strongly connected component, -1 otherwise
  int frames_in_largest = 0;
  double sigma = 0;  // SigmaModel::typical()
  SigmaModel sigmas;
  PruneCounts counts;
};

// sigma from the options or the histogram; then threshold, trivial, dead ends. `candidates`
// sorted (CandidateScan::sort).
// Per frame, what annotations forbid (database/tags.h makes them from tags): bits of kNeverPlay
// (no transition leaves or lands there, and the frame is outside every component: a walk never
// plays it) and kNoEnter (no transition lands there; playing on into it is fine).
inline constexpr std::uint8_t kNeverPlay = 1, kNoEnter = 2;

// `features` needs only clip_start and (for SigmaRule::Variation) variation. `frame_rules`: empty,
// or one byte per frame (kNeverPlay, kNoEnter).
TransitionGraph prune_candidates(const FrameFeatures& features, const CandidateScan& scan, const TransitionOptions& options,
                                 std::span<const std::uint8_t> frame_rules = {});
SigmaModel sigma_of(const FrameFeatures& features, const CandidateScan& scan, const TransitionOptions& options);

// Largest strongly connected component of frames under the given transitions (edges i -> i+1
// inside each clip, plus every transition): per frame 0 if in it, -1 otherwise. `allowed`
// (empty, or one flag per frame): only edges between allowed frames count.
std::vector<int> largest_component(const FrameFeatures& features, const std::vector<Transition>& transitions, int* size = nullptr,
                                   std::span<const std::uint8_t> allowed = {});

}  // namespace segue
