#pragma once
// The one pipeline from per-frame features to a database's transitions: the candidate cap, the
// pair scan (graph/pair_scan.h), a second scan when the data's sigma needs a higher cap, then
// pruning (graph/prune.h). Transitions themselves and their options: graph/transition.h.
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <vector>

#include "segue/graph/features.h"
#include "segue/graph/pair_scan.h"
#include "segue/graph/prune.h"
#include "segue/graph/transition.h"

namespace segue {

// The one pipeline from features to transitions, used by a database's build and add and by the
// tests: the candidate cap (from options.sigma, or estimated from every 16th block with a margin
// of 2), the pair scan (spread over processes when `distributed` is given), merged with the
// candidates of an earlier scan when adding, a second scan of every pair when the data's sigma
// needs a higher cap than the first one had, then pruning (prune_candidates).
struct TransitionBuildInput {
  DistributedScan* distributed = nullptr;
  std::function<void(long long done, long long total)> progress;  // blocks; from the calling thread
  std::optional<float> cap;                                       // the cap the earlier candidates were kept to (add); unset: estimate it
  int first_new = 0;                                              // scan only pairs involving a frame at or after this one (add)
  CandidateScan previous;                                         // add: the stored candidates of the frames before first_new
  bool full_scan = false;                                         // evaluate every pair in full (no bounds): the same result, for comparison
  bool bounded_scan = false;                                      // bounds at any size
  // Bounds from this many frames on. Below, their bookkeeping (thresholds, each clip pair's first
  // candidate, the ordering) costs more than they save (docs/motion_database.md has the runs).
  static constexpr int kBoundsFrom = 65536;
};
struct TransitionBuild {
  CandidateScan scan;     // every kept candidate (the database stores them for later thresholds)
  float cap = 0;          // the distance they were kept up to
  TransitionGraph graph;  // empty on processes other than the root
  double prune_seconds = 0;
};
TransitionBuild build_transitions(const FrameFeatures& features, const std::vector<std::uint8_t>& contacts, const TransitionOptions& options,
                                  TransitionBuildInput input = {}, std::span<const std::uint8_t> frame_rules = {});
// The cuts of a scan whose sigma is known before it (options.sigma, or SigmaRule::Variation):
// candidates of clips (a, b) are kept up to clip_pair_cut(cap, scale, a, b), the pair's best up
// to clip_pair_cut(pair_cap, ...) (ScanOptions). `largest`: the loosest pair's cap (the file's
// "cap"). known = false: the data's sigma decides (ClipPairs, Quantile), every pair is scanned.
struct ScanCuts {
  bool known = false;
  float cap = 0, pair_cap = 0, largest = 0;
  std::vector<double> scale;
};
ScanCuts scan_cuts(const FrameFeatures& features, const TransitionOptions& options);
// The frames TransitionFrames::ContactChanges compares, as features of their own: contact
// changes, gap frames, and each clip's first two and last (its first landed on only). Rows keep their clips, so cuts, sigma and
// clip pairs are the same; a clip may have none.
struct TransitionFrameSet {
  FrameFeatures features;
  std::vector<std::uint8_t> contacts;      // empty when the input's are
  std::vector<int> row;                    // compact frame -> its row in the input
  std::vector<int> compact;                // input row -> compact frame, -1 when not kept
  std::vector<std::uint8_t> landing_only;  // per compact frame: a clip's first (ScanOptions::landing_only)
};
// O(frames x joints). `features.frame_time` must be filled (compute_features does).
TransitionFrameSet contact_change_frames(const FrameFeatures& features, const std::vector<std::uint8_t>& contacts, double contact_gap);

// The distance cap for `options` (keep_probability, or min_probability with the local-maxima rule
// off): from options.sigma, or estimated from every 16th block of the scan with a margin of 2.
float candidate_cap(const FrameFeatures& features, const std::vector<std::uint8_t>& contacts, const TransitionOptions& options);

// The distance candidates must be kept up to, given the scan's sigma: when a scan's cap (from an
// estimate) was lower, the scan must run again with a higher one.
float candidate_floor_cut(const FrameFeatures& features, const CandidateScan& scan, const TransitionOptions& options);

}  // namespace segue
