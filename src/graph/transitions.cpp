#include "segue/graph/transitions.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "segue/base/assert.h"

namespace segue {

float candidate_cap(const FrameFeatures& f, const std::vector<std::uint8_t>& contacts, const TransitionOptions& o) {
  const double floor_p = floor_probability(o);
  if (!o.prune_threshold && o.prune_local_maxima) return 3.0e38f;
  if (floor_p <= 0) return 3.0e38f;
  double sigma = o.sigma.value_or(0);
  if (!o.sigma && o.sigma_rule == SigmaRule::Variation) {
    sigma = sigma_of(f, CandidateScan{}, o).largest();  // known before any scan
  } else if (!o.sigma) {
    ScanOptions so;
    so.window = o.window;
    so.prune_contacts = o.prune_contacts;
    so.prune_local_maxima = true;
    so.cap = -1.0f;  // histogram only
    so.threads = o.threads;
    const PairScan scan(f, contacts, so);
    // Every 16th block of rows against all columns: every pair of clips those rows belong to.
    std::vector<int> sample;
    for (int b = 0; b < scan.num_blocks(); ++b)
      if (scan.item(b).first % 16 == 0) sample.push_back(b);
    const CandidateScan s = scan.run(sample);
    if (s.histogram.total() == 0) return 3.0e38f;
    sigma = 2.0 * sigma_of(f, s, o).largest();  // margin: the sample's figure is an estimate
  }
  return static_cast<float>(distance_cut(sigma, floor_p));
}

ScanCuts scan_cuts(const FrameFeatures& f, const TransitionOptions& o) {
  ScanCuts c;
  c.known = o.sigma.has_value() || o.sigma_rule == SigmaRule::Variation;
  if (!c.known) return c;
  // sigma_ab = unit * m_ab: one sigma (m = 1), or Variation's factor times the clips' mean variation.
  double unit = 1;
  if (o.sigma) {
    unit = *o.sigma;
  } else {
    SEGUE_ASSERT(f.variation.size() + 1 == f.clip_start.size(), "scan_cuts: features without the clips' variation");
    unit = o.variation_factor > 0 ? o.variation_factor : kVariationFactor;
    c.scale = f.variation;
  }
  const double floor_p = floor_probability(o);
  const bool capped = (o.prune_threshold || !o.prune_local_maxima) && floor_p > 0;
  c.cap = capped ? static_cast<float>(distance_cut(unit, floor_p)) : 3.0e38f;
  const bool connect = o.connect_clips && o.prune_threshold;
  c.pair_cap = connect ? std::max(c.cap, static_cast<float>(o.connect_factor * unit)) : c.cap;
  const double largest = c.scale.empty() ? 1.0 : *std::max_element(c.scale.begin(), c.scale.end());
  c.largest = capped ? static_cast<float>(distance_cut(unit * largest, floor_p)) : 3.0e38f;
  return c;
}

TransitionFrameSet contact_change_frames(const FrameFeatures& f, const std::vector<std::uint8_t>& contacts, double contact_gap) {
  const int C = static_cast<int>(f.clip_start.size()) - 1;
  SEGUE_ASSERT(f.frame_time.size() == static_cast<std::size_t>(C), "contact_change_frames: features without the clips' frame times");
  SEGUE_ASSERT(contacts.empty() || contacts.size() == static_cast<std::size_t>(f.num_frames), "contact_change_frames: one contact byte per frame");
  TransitionFrameSet s;
  s.compact.assign(f.num_frames, -1);
  FrameFeatures& o = s.features;
  for (int c = 0; c < C; ++c) {
    const int first = f.clip_start[c], end = f.clip_start[static_cast<std::size_t>(c) + 1];
    o.clip_start.push_back(static_cast<int>(s.row.size()));
    const int gap = std::max(1, static_cast<int>(std::lround(contact_gap / f.frame_time[c])));
    // A transition leaves from the frame before the one compared. The first two frames and the
    // last always count: a clip is entered at its start and left near its end (without them the
    // frames before its first contact change and after its last could not be reached or left:
    // 9.2% of Bandai's frames fell out of the largest component, 1.3% now). The first frame is
    // landed on only (nothing before it in its clip to leave from): the scan takes it as a
    // column, never as a row (ScanOptions::landing_only).
    for (int r = first, last = first; r < end; ++r) {
      const bool change = r > first && !contacts.empty() && contacts[r] != contacts[static_cast<std::size_t>(r) - 1];
      if (change || r - last >= gap || r <= first + 1 || r == end - 1) {
        s.compact[r] = static_cast<int>(s.row.size());
        s.row.push_back(r);
        s.landing_only.push_back(r == first ? 1 : 0);
        last = r;
      }
    }
  }
  o.clip_start.push_back(static_cast<int>(s.row.size()));
  const auto J = static_cast<std::size_t>(f.num_joints);
  o.num_frames = static_cast<int>(s.row.size());
  o.num_joints = f.num_joints;
  o.weights = f.weights;
  o.variation = f.variation;
  o.frame_time = f.frame_time;
  for (int r : s.row) {
    const auto u = static_cast<std::size_t>(r);
    o.height.push_back(f.height[u]);
    o.root_velocity.push_back(f.root_velocity[u]);
    o.rotation.insert(o.rotation.end(), f.rotation.begin() + static_cast<std::ptrdiff_t>(u * J), f.rotation.begin() + static_cast<std::ptrdiff_t>((u + 1) * J));
    o.angular_velocity.insert(o.angular_velocity.end(), f.angular_velocity.begin() + static_cast<std::ptrdiff_t>(u * J),
                              f.angular_velocity.begin() + static_cast<std::ptrdiff_t>((u + 1) * J));
    if (!contacts.empty()) s.contacts.push_back(contacts[u]);
  }
  return s;
}

namespace {
// Candidates between compact frames (keyed by the compared frame r itself: ScanOptions::every_pair)
// and rows of the input: play row(r) - 1, land on row(j). Both maps are increasing, so a sorted
// list stays sorted. to_compact drops what is not between transition frames.
Candidate to_rows(const TransitionFrameSet& s, const Candidate& c) { return {s.row[c.from] - 1, s.row[c.to], c.distance}; }
std::optional<Candidate> to_compact(const TransitionFrameSet& s, const Candidate& c) {
  const std::size_t n = s.compact.size();
  if (c.from < 0 || static_cast<std::size_t>(c.from) + 1 >= n || c.to < 0 || static_cast<std::size_t>(c.to) >= n) return std::nullopt;
  const int r = s.compact[static_cast<std::size_t>(c.from) + 1], j = s.compact[c.to];
  if (r < 0 || j < 0) return std::nullopt;
  return Candidate{r, j, c.distance};
}
}  // namespace

namespace {

// One build_transitions: the frames it compares (every frame, or the transition frames of
// ContactChanges with the earlier candidates mapped onto them), the scan as the options ask for
// it, and the two ways to the pruned graph: cuts known before the scan (one scan), or a cap
// estimated first (a second scan when the data's sigma needs more).
class TransitionPipeline {
 public:
  TransitionPipeline(const FrameFeatures& full, const std::vector<std::uint8_t>& full_contacts, const TransitionOptions& o, TransitionBuildInput& in,
                     std::span<const std::uint8_t> frame_rules)
      : full_(full), full_contacts_(full_contacts), o_(o), in_(in), frame_rules_(frame_rules) {
    if (o.frames == TransitionFrames::ContactChanges) use_transition_frames();
    f_ = sparse_ ? &sparse_->features : &full_;
    contacts_ = sparse_ ? &sparse_->contacts : &full_contacts_;
    dist_ = in.distributed;
    root_ = !dist_ || dist_->is_root();
    cuts_ = scan_cuts(*f_, o_);
  }
  TransitionBuild run() {
    if (cuts_.known) {
      with_known_cuts();
    } else {
      with_estimated_cap();
    }
    return std::move(out_);
  }

 private:
  // ContactChanges: the scan runs over the transition frames only (their own features, the same
  // clips), and its candidates come back as rows of the input before pruning.
  void use_transition_frames() {
    SEGUE_ASSERT(o_.window == 1, "build_transitions: transitions at contact changes compare single frames (window 1)");
    sparse_ = contact_change_frames(full_, full_contacts_, o_.contact_gap);
    if (in_.first_new > 0) in_.first_new = sparse_->features.clip_start[full_.clip_of(in_.first_new)];
    std::vector<Candidate> kept;
    for (const Candidate& c : in_.previous.candidates)
      if (auto k = to_compact(*sparse_, c)) kept.push_back(*k);
    in_.previous.candidates = std::move(kept);
    remap_pair_bests(in_.previous, sparse_->features, [&](const Candidate& c) { return to_compact(*sparse_, c); });
  }

  // Rebuilds s's connect lists from their entries, each mapped by f (to frames of `on`) or
  // dropped (nullopt).
  template <class F>
  static void remap_pair_bests(CandidateScan& s, const FrameFeatures& on, F f) {
    if (s.pair_best.empty()) return;
    std::vector<Candidate> kept;
    for (const Candidate& c : s.pair_best.entries())
      if (const std::optional<Candidate> k = f(c)) kept.push_back(*k);
    s.pair_best.assign(s.clips, kept, [&](int frame) { return on.clip_of(frame); });
  }

  CandidateScan scan(float cap, int first_new, std::span<const Candidate> seed) const {
    ScanOptions so;
    so.window = o_.window;
    so.prune_contacts = o_.prune_contacts;
    so.prune_local_maxima = o_.prune_local_maxima && !sparse_;
    so.every_pair = sparse_.has_value();
    if (sparse_) so.landing_only = sparse_->landing_only;
    so.cap = cap;
    so.known_cuts = cuts_.known;
    so.clip_scale = cuts_.scale;
    so.pair_cap = cuts_.pair_cap;
    // At contact changes the bounds skip little (every pair is a candidate, so every pair under
    // its cut is needed): they cost more than they save, at any size, unless asked for.
    so.bounds = cuts_.known && !in_.full_scan && (in_.bounded_scan || (!sparse_ && f_->num_frames >= TransitionBuildInput::kBoundsFrom));
    so.keep_per_frame = o_.keep_per_frame;
    so.threads = o_.threads;
    so.progress = in_.progress;
    const PairScan pairs(*f_, *contacts_, so);
    CandidateScan s = dist_ ? dist_->scan(pairs, first_new, seed) : pairs.run_all(first_new, seed);
    s.limit_per_frame(o_.keep_per_frame);  // parts from several processes meet here
    return s;
  }

  // The root's last step, timed: candidates back to rows of the input, then pruning.
  void prune(CandidateScan&& scan) {
    const auto t = std::chrono::steady_clock::now();
    if (sparse_) {
      for (Candidate& c : scan.candidates) c = to_rows(*sparse_, c);
      scan.pair_best.for_each([&](Candidate& c) { c = to_rows(*sparse_, c); });
    }
    out_.graph = prune_candidates(full_, scan, o_, frame_rules_);
    out_.prune_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
    out_.scan = std::move(scan);
  }

  // Every cut is known before the scan: one scan, recording only what can be kept.
  void with_known_cuts() {
    const FrameFeatures& f = *f_;
    if (in_.first_new > 0) {
      // What the stored scan kept beyond these cuts (a file from before them) is dropped, so the
      // result equals a build of all the clips; on every process, as the candidates left seed the
      // old frames' thresholds.
      in_.previous.grow(static_cast<int>(f.clip_start.size()) - 1);
      const auto kept = [&](const Candidate& c, bool pair) {
        const int a = f.clip_of(c.from), b = f.clip_of(c.to);
        return c.distance <= (pair ? clip_pair_best_cut(cuts_.cap, cuts_.pair_cap, cuts_.scale, a, b) : clip_pair_cut(cuts_.cap, cuts_.scale, a, b));
      };
      std::erase_if(in_.previous.candidates, [&](const Candidate& c) { return !kept(c, false); });
      remap_pair_bests(in_.previous, f, [&](const Candidate& c) { return kept(c, true) ? std::optional<Candidate>(c) : std::nullopt; });
    }
    const auto seed = in_.first_new > 0 ? std::span<const Candidate>(in_.previous.candidates) : std::span<const Candidate>{};
    CandidateScan s = scan(cuts_.cap, in_.first_new, seed);
    out_.cap = cuts_.largest;
    if (!root_) return;
    if (in_.first_new > 0) {
      in_.previous.grow(s.clips);
      in_.previous.work = {};
      s.merge(std::move(in_.previous));
      s.limit_per_frame(o_.keep_per_frame);
    }
    s.histogram = DistanceHistogram{};
    for (const Candidate& c : s.candidates) s.histogram.add(c.distance);
    s.local_minima = s.after_contacts = static_cast<long long>(s.candidates.size());
    prune(std::move(s));
  }

  // The data's sigma decides: a cap from an estimate (or the earlier build's), and every pair
  // scanned again when the data's sigma needs more.
  void with_estimated_cap() {
    float cap = in_.cap.value_or(0.0f);
    if (!in_.cap) {
      cap = root_ ? candidate_cap(*f_, *contacts_, o_) : 0.0f;
      if (dist_) cap = dist_->share(cap);
    }
    CandidateScan s = scan(cap, in_.first_new, {});
    float again = 0;
    if (root_) {
      if (in_.first_new > 0) {
        in_.previous.grow(s.clips);
        s.merge(std::move(in_.previous));
        s.limit_per_frame(o_.keep_per_frame);  // old frames' best among old and new columns
      }
      if (const float need = candidate_floor_cut(*f_, s, o_); need > cap) again = need * 1.25f;
    }
    if (dist_) again = dist_->share(again);
    if (again > 0) {
      cap = again;
      s = scan(cap, 0, {});
    }
    out_.cap = cap;
    if (root_) prune(std::move(s));
  }

  const FrameFeatures& full_;
  const std::vector<std::uint8_t>& full_contacts_;
  const TransitionOptions& o_;
  TransitionBuildInput& in_;
  std::span<const std::uint8_t> frame_rules_;
  std::optional<TransitionFrameSet> sparse_;
  const FrameFeatures* f_ = nullptr;
  const std::vector<std::uint8_t>* contacts_ = nullptr;
  DistributedScan* dist_ = nullptr;
  bool root_ = true;
  ScanCuts cuts_;
  TransitionBuild out_;
};

}  // namespace

TransitionBuild build_transitions(const FrameFeatures& full, const std::vector<std::uint8_t>& full_contacts, const TransitionOptions& o,
                                  TransitionBuildInput in, std::span<const std::uint8_t> frame_rules) {
  if (full.num_frames == 0) return {};
  return TransitionPipeline(full, full_contacts, o, in, frame_rules).run();
}

float candidate_floor_cut(const FrameFeatures& f, const CandidateScan& scan, const TransitionOptions& o) {
  const double floor_p = floor_probability(o);
  if ((!o.prune_threshold && o.prune_local_maxima) || floor_p <= 0 || scan.histogram.total() == 0) return 0;
  return static_cast<float>(distance_cut(sigma_of(f, scan, o).largest(), floor_p));
}

}  // namespace segue
