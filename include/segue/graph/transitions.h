#pragma once
// Transitions between frames (Lee et al. 2002; Kovar et al. 2002): a first-order Markov process
// over the frames of a set of clips. Jumping from frame i to frame j is good when frame i+1
// resembles frame j: distance D_{i+1,j}, probability P_ij = exp(-D_{i+1,j} / sigma).
//
// Pruning, each rule switchable and counted:
//   contacts     only between frames whose foot contacts agree (contacts[i+1] == contacts[j]);
//   local maxima among neighbouring transitions keep only the best: (i, j) must be a local
//                minimum of D_{i+1,j} over its 3 x 3 neighbourhood within the same pair of clips;
//   threshold    P_ij >= min_probability;
//   trivial      within one clip, no jump backward and none less than `trivial_frames` forward;
//   dead ends    keep only transitions inside the largest strongly connected component of the
//                graph of frames (edges i -> i+1 within a clip, and the transitions), so every kept
//                frame can continue forever (iterative Tarjan: no recursion).
// No N x N matrix is held: distances are computed in row blocks and reduced on the fly.
#include <array>
#include <cstdint>
#include <vector>

#include "segue/graph/distance.h"
#include "segue/graph/features.h"

namespace segue {

struct Transition {
  int from = 0, to = 0;  // play frame `from`, then continue at frame `to`
  float distance = 0;    // D_{from+1, to}
  float probability = 0; // exp(-distance / sigma)
};

struct TransitionOptions {
  double sigma = 0;              // 0: the median distance of the local-minimum candidates
  double min_probability = 0.2;  // threshold rule
  // With prune_local_maxima off, every pair under the threshold is kept: memory grows with them.
  bool prune_contacts = true, prune_local_maxima = true, prune_threshold = true, prune_trivial = true, prune_dead_ends = true;
  int trivial_frames = 10;       // "a few frames forward"
  int threads = 0;               // 0 = all cores
};

struct PruneCounts {
  long long pairs = 0;           // (i, j) pairs evaluated
  long long local_minima = 0;    // after the local-maxima rule (or all pairs below the threshold when it is off)
  long long after_contacts = 0, after_threshold = 0, after_trivial = 0, after_dead_ends = 0;
};

struct TransitionGraph {
  std::vector<Transition> transitions;  // sorted by (from, to)
  std::vector<int> component;           // per frame: 0 if in the largest strongly connected component, -1 otherwise
  int frames_in_largest = 0;
  double sigma = 0;
  PruneCounts counts;
};

// `contacts` (may be empty): per frame, a bit per foot (bit 0 left, bit 1 right).
TransitionGraph build_transitions(const FrameFeatures& features, const std::vector<std::uint8_t>& contacts, const TransitionOptions& options = {});

// Largest strongly connected component of frames under the given transitions (edges i -> i+1
// inside each clip, plus every transition): per frame 0 if in it, -1 otherwise.
std::vector<int> largest_component(const FrameFeatures& features, const std::vector<Transition>& transitions, int* size = nullptr);

// Foot contact bits per frame from world foot heights and speeds (median-filtered over 5 frames):
// a foot is in contact when within `height` of the clip's lowest foot height and slower than
// `speed` (length units per second).
std::vector<std::uint8_t> foot_contacts(const Skeleton& skeleton, const Clip& clip, int left_foot, int right_foot, double height, double speed);

}  // namespace segue
