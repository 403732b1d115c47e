#pragma once
// The pair scan: every pair of frames compared, in blocks, into candidate transitions.
//
// The pair scan (PairScan) visits every pair in blocks of rows, never holding an
// N x N matrix, and yields candidates:
//   local maxima among neighbouring transitions keep only the best: (i, j) must be a local
//                minimum of D_{i+1,j} over its 3 x 3 neighbourhood within the same pair of clips
//                (ties go to the earlier pair, so a flat valley keeps exactly one);
//   contacts     only between frames whose foot contacts agree (contacts[i+1] == contacts[j]).
// The scan also histograms the candidates' distances (the data's sigma is a quantile of them) and
// keeps only candidates under a distance cap (the lowest probability a later threshold may ask
// for), so memory follows the kept candidates, not the pairs. Scans of disjoint blocks merge.
// When every cut is known before the scan (a given sigma, or sigma per pair of clips), it records
// only what can be kept, and may skip, exactly, the pairs that cannot be (ScanOptions::bounds;
// the argument is at PairScan::run).
// Pruning the candidates is graph/prune.h; the pipeline that runs both is graph/transitions.h.
#include <array>
#include <cstdint>
#include <functional>
#include <span>
#include <utility>
#include <vector>

#include "segue/graph/candidate.h"
#include "segue/graph/clip_pair_bests.h"
#include "segue/graph/distance.h"
#include "segue/graph/features.h"

namespace segue {

// Distances of candidates, binned by their float bit pattern (2^8 bins per octave: 0.3%
// resolution), so that quantiles of any number of candidates cost 512 KiB and merge exactly.
class DistanceHistogram {
 public:
  static constexpr int kShift = 15;
  DistanceHistogram() : bins_(std::size_t{1} << (31 - kShift), 0) {}
  void add(float d);
  void merge(const DistanceHistogram& other);
  long long total() const { return total_; }
  // The q-quantile (0 <= q <= 1) as the centre of its bin; 0 when empty.
  double quantile(double q) const;
  // Sparse (bin, count) pairs, for files and messages; from_sparse inverts it.
  std::vector<std::uint64_t> to_sparse() const;
  static DistanceHistogram from_sparse(std::span<const std::uint64_t> sparse);

 private:
  std::vector<std::uint64_t> bins_;
  long long total_ = 0;
};

// Sorts by position and keeps each source frame's best `keep` (all when keep <= 0). O(n) for the
// narrow source ranges the scan produces (a counting sort by source frame).
void keep_best_per_frame(std::vector<Candidate>& candidates, int keep);

// What a scan did, for messages (not stored: a bounded scan and a full one differ here and only
// here). Pairs in groups of DistanceKernel::kRowsBounded rows x 16 columns.
struct ScanWork {
  long long pairs = 0;                             // pairs of the scan's items (with halos and padding)
  long long old_pairs = 0;                         // of items `add` had no need to scan (old x old)
  std::array<long long, 5> stopped{};              // pairs stopped by the partial-distance bound at checkpoint s (DistanceKernel::kStages: evaluated in full)
  double work = 0;                                 // pairs' worth of full evaluations done
  long long local_minima = 0, after_contacts = 0;  // among the pairs evaluated
  double seed_seconds = 0;                         // finding each clip pair's first candidate (PairScan::descend_to_candidate)
  // The connect rule's state at its largest: every thread's lists, the shared limits and the
  // descents' heaps (bytes; summed over the scans merged, so over processes too).
  long long connect_bytes = 0;
  int clips = 0;  // of the scan
  void merge(const ScanWork& o);
};

struct CandidateScan {
  std::vector<Candidate> candidates;  // unordered until sort(); distance <= cap
  // Of every candidate after the contacts rule, capped or not; with the cuts known before the
  // scan (ScanOptions::known_cuts), of the kept candidates only.
  DistanceHistogram histogram;
  int clips = 0;
  // The connect rule's clip pairs: each clip's nearest clips (by their pair's best candidate), in
  // both directions, up to each pair's cut (ScanOptions::pair_cap). Pairs within a clip are not
  // recorded (the rule joins different clips).
  ClipPairBests pair_best;
  // pairs: every pair of frames considered. local_minima, after_contacts: the funnel; with the
  // cuts known before the scan, the number of kept candidates (a bounded scan never sees the rest).
  long long pairs = 0, local_minima = 0, after_contacts = 0;
  ScanWork work;
  void merge(CandidateScan&& other);  // same clip count, or either side empty
  void grow(int clips);               // keep pair_best's lists for a larger clip count (clips added at the end)
  void limit_per_frame(int keep);     // the best `keep` candidates of each source frame (all when keep <= 0); sorts
  void sort();                        // by (from, to): scans of the same pairs in any split compare equal
};

struct ScanOptions {
  int window = 1;
  bool prune_contacts = true, prune_local_maxima = true;
  float cap = 3.0e38f;  // keep candidates with distance <= cap (times m_ab when clip_scale is given)
  // Cuts known before the scan (sigma given, or per pair of clips): only what can be kept is
  // recorded. Per ordered pair of clips (a, b), m_ab = (clip_scale[a] + clip_scale[b]) / 2 (1
  // when clip_scale is empty); candidates are kept up to cap * m_ab, and the pair's best candidate
  // is recorded up to pair_cap * m_ab (a != b; cap * m_aa within a clip). The histogram and the
  // funnel counts then describe the kept candidates.
  bool known_cuts = false;
  std::vector<double> clip_scale;
  float pair_cap = 0;
  // With known cuts and window 1: skip, through DistanceKernel::tiles_bounded, every group of pairs
  // whose partial distance already exceeds all that could keep it (exact: the result is the same).
  bool bounds = false;
  int keep_per_frame = 64;  // and only each source frame's best this many (0: all)
  // Every pair is a candidate, with no local-minimum test, and counts toward its clip pair's best
  // (TransitionFrames::ContactChanges, whose frames are sparse: the frame before one is not in the
  // set, so a candidate's `from` is the compared frame itself, not the one before it).
  // prune_local_maxima must be off.
  bool every_pair = false;
  // every_pair: per frame, 1 where the frame is only landed on (a clip's first frame: what would
  // leave from before it is another clip's). Empty: none.
  std::vector<std::uint8_t> landing_only;
  int threads = 0;
  std::function<void(long long done, long long total)> progress;  // blocks; from the calling thread
};

class PairScanRun;

class PairScan {
 public:
  static constexpr int kBlock = 256;  // frames per block; work items are pairs of blocks I <= J
  // `contacts` (may be empty): per frame, a bit per foot (bit 0 left, bit 1 right).
  PairScan(const FrameFeatures& features, const std::vector<std::uint8_t>& contacts, ScanOptions options);
  int num_blocks() const { return static_cast<int>(work_.size()); }  // work items
  std::pair<int, int> item(int k) const { return work_[k]; }         // blocks (I, J) of frames, I <= J
  int clip_of(int frame) const { return clip_[static_cast<std::size_t>(frame)]; }
  // The pairs of these work items, restricted to those involving a frame at or after `first_new`
  // (the first frame of clips added to an existing database; 0 = every pair). Candidates come
  // out sorted, each frame's best keep_per_frame; any split of the items merges (merge, then
  // limit_per_frame) to the same result.
  // `seed` (add): the stored candidates of frames before first_new, sorted by source frame; their
  // per-frame best start each row's threshold where the stored scan left it.
  CandidateScan run(std::span<const int> items, int first_new = 0, std::span<const Candidate> seed = {}) const;
  CandidateScan run_all(int first_new = 0, std::span<const Candidate> seed = {}) const;
  // The cut of ordered clip pair (a, b): candidates are kept up to it (ScanOptions).
  float cut(int a, int b) const;
  float pair_cut(int a, int b) const;

  // Estimated work of each of these items (pairs' worth of full evaluations), for splitting them
  // over processes by work rather than by count: the bounded kernel on 4 rows in every 64 of the
  // item, against thresholds that know nothing of the scan yet (each pair's cut). ~2% of a scan.
  std::vector<double> estimate_work(std::span<const int> items) const;
  // A candidate of clips a -> b (a != b) found by descent from a few starting pairs: its distance
  // is an upper bound of the pair's best, which lets the bounded scan skip the rest of the pair
  // from its first tile on. Distance kNoCandidate when the descents found none.
  Candidate descend_to_candidate(int a, int b) const;

 private:
  friend class PairScanRun;  // one run's state (src/graph/pair_scan.cpp)
  const FrameFeatures& f_;
  const std::vector<std::uint8_t>& contacts_;
  ScanOptions o_;
  DistanceKernel kernel_;
  int n_ = 0;
  std::vector<int> clip_;                  // per frame
  std::vector<std::pair<int, int>> work_;  // block pairs
};

// cap * (scale[a] + scale[b]) / 2, or cap when scale is empty.
float clip_pair_cut(float cap, const std::vector<double>& scale, int a, int b);
// The distance up to which clips a -> b record their best candidate: pair_cap's for two clips,
// cap's within one (the connect rule joins different clips only).
float clip_pair_best_cut(float cap, float pair_cap, const std::vector<double>& scale, int a, int b);

// Spreads the pair scan over processes (apps/cli/mpi_scan.cpp does it with Open MPI). Every process runs the same
// build; only the root writes.
class DistributedScan {
 public:
  virtual ~DistributedScan() = default;
  virtual bool is_root() const = 0;
  // The root's value, on every process.
  virtual float share(float value) = 0;
  // This process's share of the blocks; the root returns everything merged, the others nothing.
  virtual CandidateScan scan(const PairScan& scan, int first_new, std::span<const Candidate> seed) = 0;
};

// The windowed distance of one pair by the plain formula (frame_distance_reference per frame).
double window_distance_reference(const FrameFeatures& features, int r, int j, int window);

}  // namespace segue
