#include "segue/graph/transitions.h"

#include <algorithm>
#include <cmath>
#include <atomic>
#include <bit>
#include <cstring>
#include <limits>
#include <thread>

#include "segue/base/parallel.h"
#include "segue/clip/fk.h"

namespace segue {

std::vector<int> largest_component(const FrameFeatures& f, const std::vector<Transition>& transitions, int* size) {
  const int n = f.num_frames;
  // Adjacency in CSR form: the within-clip successor first, then transitions.
  std::vector<int> deg(static_cast<std::size_t>(n) + 1, 0);
  auto next_in_clip = [&f](int i) {
    const int c = f.clip_of(i);
    return i + 1 < f.clip_start[static_cast<std::size_t>(c) + 1] ? i + 1 : -1;
  };
  for (int i = 0; i < n; ++i) deg[static_cast<std::size_t>(i)] += next_in_clip(i) >= 0;
  for (const Transition& t : transitions) ++deg[static_cast<std::size_t>(t.from)];
  std::vector<int> start(static_cast<std::size_t>(n) + 1, 0);
  for (int i = 0; i < n; ++i) start[static_cast<std::size_t>(i) + 1] = start[static_cast<std::size_t>(i)] + deg[static_cast<std::size_t>(i)];
  std::vector<int> adj(static_cast<std::size_t>(start[static_cast<std::size_t>(n)]));
  std::vector<int> fill(start.begin(), start.end() - 1);
  for (int i = 0; i < n; ++i)
    if (const int nx = next_in_clip(i); nx >= 0) adj[static_cast<std::size_t>(fill[static_cast<std::size_t>(i)]++)] = nx;
  for (const Transition& t : transitions) adj[static_cast<std::size_t>(fill[static_cast<std::size_t>(t.from)]++)] = t.to;

  // Iterative Tarjan.
  std::vector<int> index(static_cast<std::size_t>(n), -1), low(static_cast<std::size_t>(n), 0), comp(static_cast<std::size_t>(n), -1);
  std::vector<char> on_stack(static_cast<std::size_t>(n), 0);
  std::vector<int> stack, call;        // Tarjan stack; DFS stack of frames
  std::vector<int> edge(static_cast<std::size_t>(n), 0);  // next edge to visit per frame
  int counter = 0, ncomp = 0, best = -1, best_size = 0;
  for (int root = 0; root < n; ++root) {
    if (index[static_cast<std::size_t>(root)] >= 0) continue;
    call.push_back(root);
    while (!call.empty()) {
      const int v = call.back();
      const auto uv = static_cast<std::size_t>(v);
      if (index[uv] < 0) {
        index[uv] = low[uv] = counter++;
        stack.push_back(v);
        on_stack[uv] = 1;
        edge[uv] = start[uv];
      }
      bool descended = false;
      while (edge[uv] < start[uv + 1]) {
        const int w = adj[static_cast<std::size_t>(edge[uv]++)];
        const auto uw = static_cast<std::size_t>(w);
        if (index[uw] < 0) {
          call.push_back(w);
          descended = true;
          break;
        }
        if (on_stack[uw]) low[uv] = std::min(low[uv], index[uw]);
      }
      if (descended) continue;
      if (low[uv] == index[uv]) {
        int count = 0, w;
        do {
          w = stack.back();
          stack.pop_back();
          on_stack[static_cast<std::size_t>(w)] = 0;
          comp[static_cast<std::size_t>(w)] = ncomp;
          ++count;
        } while (w != v);
        if (count > best_size) {
          best_size = count;
          best = ncomp;
        }
        ++ncomp;
      }
      call.pop_back();
      if (!call.empty()) {
        const auto up = static_cast<std::size_t>(call.back());
        low[up] = std::min(low[up], low[uv]);
      }
    }
  }
  std::vector<int> out(static_cast<std::size_t>(n), -1);
  // A single frame without a self loop is not a cycle: a component must hold an edge.
  if (best_size > 1)
    for (int i = 0; i < n; ++i) out[static_cast<std::size_t>(i)] = comp[static_cast<std::size_t>(i)] == best ? 0 : -1;
  if (size) *size = best_size > 1 ? best_size : 0;
  return out;
}

// ---- histogram ------------------------------------------------------------------------------

void DistanceHistogram::add(float d) {
  std::uint32_t bits = std::bit_cast<std::uint32_t>(std::max(d, 0.0f)) >> kShift;
  bits = std::min<std::uint32_t>(bits, static_cast<std::uint32_t>(bins_.size() - 1));  // NaN, inf
  ++bins_[bits];
  ++total_;
}

void DistanceHistogram::merge(const DistanceHistogram& o) {
  for (std::size_t i = 0; i < bins_.size(); ++i) bins_[i] += o.bins_[i];
  total_ += o.total_;
}

double DistanceHistogram::quantile(double q) const {
  if (total_ == 0) return 0;
  const auto k = static_cast<long long>(std::clamp(q, 0.0, 1.0) * static_cast<double>(total_ - 1));
  long long seen = 0;
  for (std::size_t i = 0; i < bins_.size(); ++i) {
    seen += static_cast<long long>(bins_[i]);
    if (seen > k) return static_cast<double>(std::bit_cast<float>(static_cast<std::uint32_t>((i << kShift) | (1u << (kShift - 1)))));
  }
  return 0;
}

std::vector<std::uint64_t> DistanceHistogram::to_sparse() const {
  std::vector<std::uint64_t> out;
  for (std::size_t i = 0; i < bins_.size(); ++i)
    if (bins_[i]) {
      out.push_back(i);
      out.push_back(bins_[i]);
    }
  return out;
}

DistanceHistogram DistanceHistogram::from_sparse(std::span<const std::uint64_t> s) {
  DistanceHistogram h;
  for (std::size_t i = 0; i + 1 < s.size(); i += 2)
    if (s[i] < h.bins_.size()) {
      h.bins_[s[i]] += s[i + 1];
      h.total_ += static_cast<long long>(s[i + 1]);
    }
  return h;
}

void CandidateScan::merge(CandidateScan&& o) {
  if (candidates.empty()) {
    candidates = std::move(o.candidates);
  } else {
    candidates.insert(candidates.end(), o.candidates.begin(), o.candidates.end());
  }
  histogram.merge(o.histogram);
  if (pair_best.empty()) {
    pair_best = std::move(o.pair_best);
    clips = o.clips;
  } else if (!o.pair_best.empty()) {
    SEGUE_ASSERT(clips == o.clips, "CandidateScan::merge: different clip counts");
    for (std::size_t k = 0; k < pair_best.size(); ++k)
      if (better(o.pair_best[k], pair_best[k])) pair_best[k] = o.pair_best[k];
  }
  pairs += o.pairs;
  local_minima += o.local_minima;
  after_contacts += o.after_contacts;
}

void CandidateScan::grow(int c) {
  SEGUE_ASSERT(c >= clips, "CandidateScan::grow: clips only grow");
  std::vector<Candidate> m(static_cast<std::size_t>(c) * static_cast<std::size_t>(c), Candidate{0, 0, kNoCandidate});
  for (int a = 0; a < clips && !pair_best.empty(); ++a)
    for (int b = 0; b < clips; ++b)
      m[static_cast<std::size_t>(a) * static_cast<std::size_t>(c) + static_cast<std::size_t>(b)] = pair_best[static_cast<std::size_t>(a) * static_cast<std::size_t>(clips) + static_cast<std::size_t>(b)];
  pair_best = std::move(m);
  clips = c;
}

namespace {
bool by_position(const Candidate& a, const Candidate& b) { return a.from != b.from ? a.from < b.from : a.to < b.to; }

// Sorts v[begin, end) by position and keeps each source frame's best `keep` (all when keep <= 0).
void keep_best_per_frame(std::vector<Candidate>& v, std::size_t begin, int keep) {
  std::sort(v.begin() + static_cast<std::ptrdiff_t>(begin), v.end(), by_position);
  if (keep <= 0) return;
  std::size_t w = begin;
  for (std::size_t a = begin; a < v.size();) {
    std::size_t b = a;
    while (b < v.size() && v[b].from == v[a].from) ++b;
    if (b - a > static_cast<std::size_t>(keep)) {
      const auto first = v.begin() + static_cast<std::ptrdiff_t>(a), last = v.begin() + static_cast<std::ptrdiff_t>(b);
      std::nth_element(first, first + keep - 1, last, better);
      std::sort(first, first + keep, by_position);
      for (std::size_t k = a; k < a + static_cast<std::size_t>(keep); ++k) v[w++] = v[k];
    } else {
      for (std::size_t k = a; k < b; ++k) v[w++] = v[k];
    }
    a = b;
  }
  v.resize(w);
}
}  // namespace

void CandidateScan::limit_per_frame(int keep) { keep_best_per_frame(candidates, 0, keep); }

void CandidateScan::sort() {
  std::sort(candidates.begin(), candidates.end(), [](const Candidate& a, const Candidate& b) { return a.from != b.from ? a.from < b.from : a.to < b.to; });
}

// ---- the pair scan --------------------------------------------------------------------------

namespace {

// Columns j in [a, b) of row M that are local minima over the 3 x 3 neighbourhood (rows U above,
// Dn below; +inf rows where a neighbour row is not in the same clip), all of j-1 .. j+1 in the
// same clip. Earlier neighbours (the row above, the left one) must be strictly larger, later ones
// larger or equal: ties go to the first in scan order. Writes the columns, returns their count.
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
__attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#endif
int row_minima(const float* U, const float* M, const float* Dn, int a, int b, int* out, unsigned char* flags) {
  // Non-short-circuit & so the compiler turns the loop into vector compares and masks.
  const int n = b - a;
  for (int k = 0; k < n; ++k) {
    const int j = a + k;
    const float m = M[j];
    flags[k] = static_cast<unsigned char>((m < M[j - 1]) & (m <= M[j + 1]) & (m < U[j - 1]) & (m < U[j]) & (m < U[j + 1]) & (m <= Dn[j - 1]) & (m <= Dn[j]) & (m <= Dn[j + 1]));
  }
  int count = 0, k = 0;
  for (; k + 8 <= n; k += 8) {
    std::uint64_t w;
    std::memcpy(&w, flags + k, 8);
    if (!w) continue;
    for (int q = 0; q < 8; ++q)
      if (flags[k + q]) out[count++] = a + k + q;
  }
  for (; k < n; ++k)
    if (flags[k]) out[count++] = a + k;
  return count;
}

constexpr int kCols = 512;  // columns per tile: (64 + 2 + window) x 514 floats stay in L2
}  // namespace

PairScan::PairScan(const FrameFeatures& f, const std::vector<std::uint8_t>& contacts, ScanOptions o)
    : f_(f), contacts_(contacts), o_(std::move(o)), kernel_(f), n_(f.num_frames) {
  SEGUE_ASSERT(o_.window >= 1, "PairScan: window must be at least 1");
  SEGUE_ASSERT(contacts_.empty() || contacts_.size() == static_cast<std::size_t>(n_), "PairScan: one contact state per frame");
  clip_.resize(static_cast<std::size_t>(n_));
  for (std::size_t c = 0; c + 1 < f.clip_start.size(); ++c)
    for (int r = f.clip_start[c]; r < f.clip_start[c + 1]; ++r) clip_[static_cast<std::size_t>(r)] = static_cast<int>(c);
}

CandidateScan PairScan::run_all(int first_new) const {
  std::vector<int> blocks(static_cast<std::size_t>(num_blocks()));
  for (std::size_t b = 0; b < blocks.size(); ++b) blocks[b] = static_cast<int>(b);
  return run(blocks, first_new);
}

CandidateScan PairScan::run(std::span<const int> blocks, int first_new) const {
  const int n = n_, W = o_.window;
  const auto clip = [this](int r) { return clip_[static_cast<std::size_t>(r)]; };
  const auto end_of = [this](int r) { return f_.clip_start[static_cast<std::size_t>(clip_[static_cast<std::size_t>(r)]) + 1]; };
  int threads = o_.threads > 0 ? o_.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  threads = std::max(1, std::min<int>(threads, static_cast<int>(blocks.size())));
  std::vector<CandidateScan> part(static_cast<std::size_t>(threads));
  std::atomic<std::size_t> next{0};
  std::atomic<long long> done{0};
  const bool contacts_rule = o_.prune_contacts && !contacts_.empty();
  parallel_for(0, threads, 1, threads, [&](long long t0, long long t1) {
    for (long long t = t0; t < t1; ++t) {
      CandidateScan& out = part[static_cast<std::size_t>(t)];
      const int C = static_cast<int>(f_.clip_start.size()) - 1;
      out.grow(C);
      const std::size_t ld = static_cast<std::size_t>(kCols + 2 + W + 32);
      const std::size_t hrows = static_cast<std::size_t>(kRows + 1 + W);
      std::vector<float> buf(hrows * ld), win(W > 1 ? static_cast<std::size_t>(kRows + 2) * ld : 0), inf(ld, std::numeric_limits<float>::infinity());
      std::vector<int> found(static_cast<std::size_t>(kCols + 16));
      std::vector<unsigned char> flags(static_cast<std::size_t>(kCols + 16));
      for (std::size_t idx; (idx = next.fetch_add(1)) < blocks.size();) {
        const int b = blocks[idx];
        const std::size_t block_first = out.candidates.size();
        const int r0 = b * kRows, r1 = std::min(n, r0 + kRows);
        const int h0 = std::max(0, r0 - 1), h1 = std::min(n, r1 + W);  // rows of D: r0-1 .. r1 + W - 1
        const int jlo = r1 - 1 >= first_new ? 0 : first_new;
        for (int c0 = jlo; c0 < n; c0 += kCols) {
          const int c1 = std::min(n, c0 + kCols);
          const int e0 = std::max(0, c0 - 1), e1 = std::min(n, c1 + W);
          const int tl0 = e0 / 16, tl1 = (e1 + 15) / 16, base = tl0 * 16;
          kernel_.tiles(h0, h1, tl0, tl1, buf.data(), ld);
          // Row pointers P(r)[j - base] = D_w(r, j).
          const float* D = buf.data();
          int wrow0 = h0;
          if (W > 1) {
            const int w0 = h0, w1 = std::min(n, r1 + 1), jend = std::min(n, c1 + 1);
            for (int r = w0; r < w1; ++r) {
              const int er = end_of(r);
              float* o = win.data() + static_cast<std::size_t>(r - w0) * ld;
              for (int j = e0; j < jend; ++j) {
                const int ej = end_of(j);
                const int m_end = std::min({W, er - r, ej - j});
                float s = 0;
                for (int m = 0; m < m_end; ++m) s += buf[static_cast<std::size_t>(r + m - h0) * ld + static_cast<std::size_t>(j + m - base)];
                o[j - base] = s / static_cast<float>(m_end);
              }
            }
            D = win.data();
            wrow0 = w0;
          }
          const auto row = [&](int r) { return D + static_cast<std::size_t>(r - wrow0) * ld - base; };
          for (int r = std::max(r0, 1); r < r1; ++r) {
            const int ci = clip(r);
            if (clip(r - 1) != ci) continue;  // r - 1 is its clip's last frame: nothing follows it
            const int ja = r < first_new ? std::max(c0, first_new) : c0, jb = c1;
            if (ja >= jb) continue;
            out.pairs += jb - ja;
            const bool up = r - 2 >= 0 && clip(r - 2) == ci, down = r + 1 < n && clip(r + 1) == ci;
            const float* M = row(r);
            const float* U = up ? row(r - 1) : inf.data() - base;
            const float* Dn = down ? row(r + 1) : inf.data() - base;
            const bool rule = o_.prune_local_maxima;
            const auto take = [&](int j) {  // j is a local minimum
              if (j == r) return;             // i -> i+1 is playing on
              if (rule) ++out.local_minima;
              if (contacts_rule && contacts_[static_cast<std::size_t>(r)] != contacts_[static_cast<std::size_t>(j)]) return;
              out.histogram.add(M[j]);
              Candidate& best = out.pair_best[static_cast<std::size_t>(ci) * static_cast<std::size_t>(C) + static_cast<std::size_t>(clip(j))];
              if (const Candidate c{r - 1, j, M[j]}; better(c, best)) best = c;
              if (!rule) return;
              ++out.after_contacts;
              if (M[j] <= o_.cap) out.candidates.push_back({r - 1, j, M[j]});
            };
            for (int s = ja; s < jb;) {
              const int cs = f_.clip_start[static_cast<std::size_t>(clip(s))], ce = end_of(s);
              const int a = s, e = std::min(ce, jb);
              // Edges of the clip, where a left or right neighbour is in another clip.
              const auto edge = [&](int j) {
                const float m = M[j];
                const bool l = j - 1 >= cs, rr = j + 1 < ce;
                if ((!l || (m < M[j - 1] && m < U[j - 1] && m <= Dn[j - 1])) && (!rr || (m <= M[j + 1] && m < U[j + 1] && m <= Dn[j + 1])) && m < U[j] && m <= Dn[j]) take(j);
              };
              if (a == cs) edge(cs);
              const int ia = std::max(a, cs + 1), ib = std::min(e, ce - 1);
              if (ia < ib) {
                const int k = row_minima(U, M, Dn, ia, ib, found.data(), flags.data());
                for (int q = 0; q < k; ++q) take(found[static_cast<std::size_t>(q)]);
              }
              if (ce - 1 >= a && ce - 1 < e && ce - 1 != cs) edge(ce - 1);
              s = e;
            }
            if (!rule) {
              // Every pair is a candidate (the histogram still holds only the local minima, so
              // sigma means the same with the rule on or off).
              for (int j = ja; j < jb; ++j) {
                if (j == r) continue;
                ++out.local_minima;
                if (contacts_rule && contacts_[static_cast<std::size_t>(r)] != contacts_[static_cast<std::size_t>(j)]) continue;
                ++out.after_contacts;
                if (M[j] <= o_.cap) out.candidates.push_back({r - 1, j, M[j]});
              }
            }
          }
        }
        // Every column of these rows has been seen: keep each row's best.
        keep_best_per_frame(out.candidates, block_first, o_.keep_per_frame);
        const long long d = done.fetch_add(1) + 1;
        if (t == 0 && o_.progress) o_.progress(d, static_cast<long long>(blocks.size()));
      }
    }
  });
  CandidateScan all = std::move(part[0]);
  for (std::size_t t = 1; t < part.size(); ++t) all.merge(std::move(part[t]));
  return all;
}

// ---- pruning ------------------------------------------------------------------------------------

double sigma_of(const CandidateScan& s, const TransitionOptions& o) {
  if (o.sigma > 0) return o.sigma;
  if (o.sigma_rule == SigmaRule::ClipPairs) {
    std::vector<float> best;
    for (int a = 0; a < s.clips; ++a)
      for (int b = 0; b < s.clips; ++b) {
        const float d = s.pair_best[static_cast<std::size_t>(a) * static_cast<std::size_t>(s.clips) + static_cast<std::size_t>(b)].distance;
        if (a != b && d < kNoCandidate) best.push_back(d);
      }
    if (!best.empty()) {
      std::nth_element(best.begin(), best.begin() + static_cast<std::ptrdiff_t>(best.size() / 2), best.end());
      return std::max(1e-12, static_cast<double>(best[best.size() / 2]));
    }
    // One clip: fall through to the candidates' median.
    return std::max(1e-12, s.histogram.quantile(0.5));
  }
  return std::max(1e-12, s.histogram.quantile(o.sigma_quantile));
}

TransitionGraph prune_candidates(const FrameFeatures& f, const CandidateScan& scan, const TransitionOptions& o) {
  TransitionGraph g;
  g.counts.pairs = scan.pairs;
  g.counts.local_minima = scan.local_minima;
  g.counts.after_contacts = scan.after_contacts;
  g.sigma = scan.histogram.total() > 0 || o.sigma > 0 ? sigma_of(scan, o) : 1.0;
  const auto prob = [&](float d) { return std::exp(-static_cast<double>(d) / g.sigma); };
  // threshold, trivial
  std::vector<Candidate> pass;
  long long after_threshold = 0;
  for (const Candidate& c : scan.candidates) {
    if (o.prune_threshold && prob(c.distance) < o.min_probability) continue;
    ++after_threshold;
    if (o.prune_trivial && f.clip_of(c.from) == f.clip_of(c.to) && c.to <= c.from + 1 + o.trivial_frames) continue;
    pass.push_back(c);
  }
  g.counts.after_threshold = o.prune_threshold ? after_threshold : scan.after_contacts;
  g.counts.after_trivial = static_cast<long long>(pass.size());
  // frame limit
  keep_best_per_frame(pass, 0, o.max_per_frame);
  g.counts.after_frame_limit = static_cast<long long>(pass.size());
  // connect: each ordered pair of different clips' best candidate, if not kept already.
  if (o.connect_clips && o.prune_threshold) {
    const double limit = o.connect_factor * g.sigma;
    std::vector<Candidate> add;
    for (int a = 0; a < scan.clips; ++a)
      for (int b = 0; b < scan.clips; ++b) {
        const Candidate& c = scan.pair_best[static_cast<std::size_t>(a) * static_cast<std::size_t>(scan.clips) + static_cast<std::size_t>(b)];
        if (a == b || c.distance >= kNoCandidate || static_cast<double>(c.distance) > limit) continue;
        if (!std::binary_search(pass.begin(), pass.end(), c, by_position)) add.push_back(c);
      }
    g.counts.connected = static_cast<long long>(add.size());
    pass.insert(pass.end(), add.begin(), add.end());
    std::sort(pass.begin(), pass.end(), by_position);
  }
  std::vector<Transition> kept;
  kept.reserve(pass.size());
  for (const Candidate& c : pass) kept.push_back({c.from, c.to, c.distance, static_cast<float>(prob(c.distance))});
  // dead ends
  g.component = largest_component(f, kept, &g.frames_in_largest);
  if (o.prune_dead_ends) {
    std::vector<Transition> inside;
    for (const Transition& t : kept)
      if (g.component[static_cast<std::size_t>(t.from)] == 0 && g.component[static_cast<std::size_t>(t.to)] == 0) inside.push_back(t);
    kept.swap(inside);
  }
  g.counts.after_dead_ends = static_cast<long long>(kept.size());
  g.transitions = std::move(kept);
  return g;
}

float candidate_cap(const FrameFeatures& f, const std::vector<std::uint8_t>& contacts, const TransitionOptions& o) {
  const double floor_p = o.prune_local_maxima ? std::min(o.keep_probability, o.min_probability) : o.min_probability;
  if (!o.prune_threshold && o.prune_local_maxima) return 3.0e38f;
  if (floor_p <= 0) return 3.0e38f;
  double sigma = o.sigma;
  if (sigma <= 0) {
    ScanOptions so;
    so.window = o.window;
    so.prune_contacts = o.prune_contacts;
    so.prune_local_maxima = true;
    so.cap = -1.0f;  // histogram only
    so.threads = o.threads;
    const PairScan scan(f, contacts, so);
    std::vector<int> sample;
    for (int b = 0; b < scan.num_blocks(); b += 16) sample.push_back(b);
    const CandidateScan s = scan.run(sample);
    if (s.histogram.total() == 0) return 3.0e38f;
    sigma = 2.0 * sigma_of(s, o);  // margin: the sample's figure is an estimate
  }
  return static_cast<float>(-sigma * std::log(floor_p));
}

TransitionGraph build_transitions(const FrameFeatures& f, const std::vector<std::uint8_t>& contacts, const TransitionOptions& o) {
  if (f.num_frames == 0) return {};
  ScanOptions so;
  so.window = o.window;
  so.prune_contacts = o.prune_contacts;
  so.prune_local_maxima = o.prune_local_maxima;
  so.cap = candidate_cap(f, contacts, o);
  so.keep_per_frame = o.keep_per_frame;
  so.threads = o.threads;
  const PairScan scan(f, contacts, so);
  CandidateScan s = scan.run_all();
  s.sort();
  return prune_candidates(f, s, o);
}

double window_distance_reference(const FrameFeatures& f, int r, int j, int window) {
  const int er = f.clip_start[static_cast<std::size_t>(f.clip_of(r)) + 1], ej = f.clip_start[static_cast<std::size_t>(f.clip_of(j)) + 1];
  const int m_end = std::min({window, er - r, ej - j});
  double s = 0;
  for (int m = 0; m < m_end; ++m) s += frame_distance_reference(f, r + m, j + m);
  return s / m_end;
}

std::vector<std::uint8_t> foot_contacts(const Skeleton& s, const Clip& c, int lf, int rf, double height, double speed) {
  const int n = c.num_frames();
  std::vector<std::array<Vec3, 2>> p(static_cast<std::size_t>(n));
  double ground = 1e300;
  for (int f = 0; f < n; ++f) {
    const auto wp = fk_positions(s, c, f);
    p[static_cast<std::size_t>(f)] = {wp[static_cast<std::size_t>(lf)], wp[static_cast<std::size_t>(rf)]};
    ground = std::min({ground, wp[static_cast<std::size_t>(lf)].y, wp[static_cast<std::size_t>(rf)].y});
  }
  std::vector<std::uint8_t> raw(static_cast<std::size_t>(n), 0), out(static_cast<std::size_t>(n), 0);
  for (int f = 0; f < n; ++f) {
    const int a = std::max(0, f - 1), b = std::min(n - 1, f + 1);
    for (int k = 0; k < 2; ++k) {
      const Vec3 d = p[static_cast<std::size_t>(b)][static_cast<std::size_t>(k)] - p[static_cast<std::size_t>(a)][static_cast<std::size_t>(k)];
      const double v = b > a ? length(Vec3{d.x, 0, d.z}) / ((b - a) * c.frame_time()) : 0.0;
      if (p[static_cast<std::size_t>(f)][static_cast<std::size_t>(k)].y - ground < height && v < speed) raw[static_cast<std::size_t>(f)] |= static_cast<std::uint8_t>(1u << k);
    }
  }
  // Median of 5 per foot bit.
  for (int f = 0; f < n; ++f)
    for (int k = 0; k < 2; ++k) {
      int on = 0, total = 0;
      for (int d = -2; d <= 2; ++d) {
        const int g = std::clamp(f + d, 0, n - 1);
        on += (raw[static_cast<std::size_t>(g)] >> k) & 1;
        ++total;
      }
      if (2 * on > total) out[static_cast<std::size_t>(f)] |= static_cast<std::uint8_t>(1u << k);
    }
  return out;
}

}  // namespace segue
