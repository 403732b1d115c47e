#pragma once
// A transition between two frames of a motion database, and the options of finding them
// (graph/transitions.h runs the pipeline: graph/pair_scan.h, then graph/prune.h).
//
// Transitions between frames (Lee et al. 2002; Kovar et al. 2002): a first-order Markov process
// over the frames of a set of clips. Jumping from frame i to frame j is good when frame i+1
// resembles frame j: distance D_{i+1,j}, probability P_ij = exp(-D_{i+1,j} / sigma).
//
// With a window of k frames (Kovar), D_{i+1,j} is replaced by the mean of D_{i+1+m, j+m} over
// m = 0..k-1 (the frames a blend at the transition covers), truncated where either clip ends.
#include <cmath>
#include <optional>

namespace segue {

struct Transition {
  int from = 0, to = 0;   // play frame `from`, then continue at frame `to`
  float distance = 0;     // D_{from+1, to}
  float probability = 0;  // exp(-distance / sigma)
};

// sigma when not given (options.sigma):
//   Variation  per pair of clips: sigma_ab = variation_factor * (v_a + v_b) / 2, where v is a
//              clip's natural variation (FrameFeatures::variation, the median distance between
//              its frames 1/30 s apart). A transition is judged against how much the two clips it
//              joins change by themselves in a frame: a run varies more than a walk, so runs keep
//              transitions between runs that a walk's scale would refuse. Whether a candidate
//              between clips a and b passes depends on a and b only, never on what else is in the
//              set (docs/motion_database.md argues the choice);
//   ClipPairs  one sigma for all: the median, over ordered pairs of different clips, of the pair's
//              best candidate distance (set by the majority: the default before schema 3);
//   Quantile   one sigma for all: the sigma_quantile of all candidates' distances.
enum class SigmaRule { Variation, ClipPairs, Quantile };

inline constexpr double kVariationFactor = 2.0;  // SigmaRule::Variation's default factor

// The frames a transition may leave from (frame i + 1 of i -> j, the one compared) and land on:
//   EveryFrame      every frame (Lee, Kovar): the candidates are the local minima of D;
//   ContactChanges  only frames where the feet's contacts change (a foot plants or lifts) and,
//                   where none changes for longer than contact_gap seconds (a held pose, a motion
//                   off the ground), one frame every contact_gap seconds. Every pair of such
//                   frames is a candidate (the frames are sparse already, so there is no local-
//                   minimum test); the other rules are the same. The scan compares those frames
//                   only, a small share of all pairs (docs/motion_database.md). Window 1 only.
enum class TransitionFrames { EveryFrame, ContactChanges };

struct TransitionOptions {
  std::optional<double> sigma;  // unset: from the data (sigma_rule)
  SigmaRule sigma_rule = SigmaRule::Variation;
  double sigma_quantile = 0.5;
  double variation_factor = 0;   // Variation: sigma_ab = this * (v_a + v_b) / 2; 0 = kVariationFactor
  double min_probability = 0.2;  // threshold rule
  // Candidates kept for later thresholds (segue prune, synthesis): down to this probability.
  double keep_probability = 0.02;
  int keep_per_frame = 64;  // candidates kept per frame for later thresholds
  int max_per_frame = 16;   // per-frame limit: each frame keeps its best this many transitions (0: all)
  bool connect_clips = true;
  double connect_factor = 10;  // best transition of a clip pair kept down to D = connect_factor * sigma
  int window = 1;              // frames compared per transition (Kovar's k); 1 = Lee's D_{i+1,j}
  TransitionFrames frames = TransitionFrames::EveryFrame;
  double contact_gap = 0.5;  // ContactChanges: seconds at most between two frames a transition may use
  bool prune_contacts = true, prune_local_maxima = true, prune_threshold = true, prune_trivial = true, prune_dead_ends = true;
  int trivial_frames = 10;  // "a few frames forward"
  int threads = 0;          // 0 = all cores
};

// The one distance cut: a transition has probability exp(-D / sigma) >= p exactly when
// D <= -sigma ln p.
inline double distance_cut(double sigma, double probability) { return -sigma * std::log(probability); }
// The lowest probability whose candidates must be kept: keep_probability under the local-maxima
// rule (later thresholds may ask for it), else the threshold itself.
double floor_probability(const TransitionOptions& options);

}  // namespace segue
