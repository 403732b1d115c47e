#include "segue/graph/pair_scan.h"

#include <algorithm>
#include <atomic>
#include <bit>
#include <chrono>
#include <cmath>
#if defined(__x86_64__)
#include <immintrin.h>
#endif
#include <limits>
#include <mutex>

#include "segue/base/assert.h"
#include "segue/base/parallel.h"

namespace segue {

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
  } else {
    SEGUE_ASSERT(o.pair_best.empty() || clips == o.clips, "CandidateScan::merge: different clip counts");
    pair_best.merge(o.pair_best);
  }
  pairs += o.pairs;
  local_minima += o.local_minima;
  after_contacts += o.after_contacts;
  work.merge(o.work);
}

void ScanWork::merge(const ScanWork& o) {
  pairs += o.pairs;
  old_pairs += o.old_pairs;
  for (std::size_t s = 0; s < stopped.size(); ++s) stopped[s] += o.stopped[s];
  work += o.work;
  seed_seconds += o.seed_seconds;
  connect_bytes += o.connect_bytes;
  clips = std::max(clips, o.clips);
  local_minima += o.local_minima;
  after_contacts += o.after_contacts;
}

void CandidateScan::grow(int c) {
  SEGUE_ASSERT(c >= clips, "CandidateScan::grow: clips only grow");
  if (pair_best.empty()) {
    pair_best.reset(c);
  } else {
    pair_best.grow(c);
  }
  clips = c;
}

namespace {
// Orders v by position. The source frames of a buffer span a small range (a block's
// 256 rows, or the database's frames for hundreds of thousands of candidates): a counting sort by
// source frame, then each frame's few candidates by target, costs O(n), against std::sort's
// O(n log n) (docs/design_figures.md: what std::sort cost here).
void sort_by_position(std::vector<Candidate>& v) {
  const std::size_t begin = 0, n = v.size();
  if (n < 64) {
    std::sort(v.begin() + static_cast<std::ptrdiff_t>(begin), v.end(), by_position);
    return;
  }
  int lo = v[begin].from, hi = lo;
  for (std::size_t k = begin; k < v.size(); ++k) {
    lo = std::min(lo, v[k].from);
    hi = std::max(hi, v[k].from);
  }
  const std::size_t range = static_cast<std::size_t>(hi) - static_cast<std::size_t>(lo) + 1;
  if (range > 4 * n + 1024) {
    std::sort(v.begin() + static_cast<std::ptrdiff_t>(begin), v.end(), by_position);
    return;
  }
  std::vector<std::size_t> at(range + 1, 0);
  for (std::size_t k = begin; k < v.size(); ++k) ++at[static_cast<std::size_t>(v[k].from - lo) + 1];
  for (std::size_t r = 0; r < range; ++r) at[r + 1] += at[r];
  std::vector<Candidate> out(n);
  for (std::size_t k = begin; k < v.size(); ++k) out[at[v[k].from - lo]++] = v[k];
  // at[r] is now the end of frame r's run (and the start of r + 1's).
  std::size_t a = 0;
  for (std::size_t r = 0; r < range; ++r) {
    const std::size_t b = at[r];
    if (b - a > 1)
      std::sort(out.begin() + static_cast<std::ptrdiff_t>(a), out.begin() + static_cast<std::ptrdiff_t>(b),
                [](const Candidate& x, const Candidate& y) { return x.to < y.to; });
    a = b;
  }
  std::copy(out.begin(), out.end(), v.begin() + static_cast<std::ptrdiff_t>(begin));
}

}  // namespace

void keep_best_per_frame(std::vector<Candidate>& v, int keep) {
  const std::size_t begin = 0;
  sort_by_position(v);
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

void CandidateScan::limit_per_frame(int keep) { keep_best_per_frame(candidates, keep); }

void CandidateScan::sort() { sort_by_position(candidates); }

// ---- the pair scan --------------------------------------------------------------------------

namespace {

// Columns j in [a, b) of row M that are local minima over the 3 x 3 neighbourhood (rows U above,
// Dn below; +inf rows where a neighbour row is not in the same clip), all of j-1 .. j+1 in the
// same clip. Earlier neighbours (the row above, the left one) must be strictly larger, later ones
// larger or equal: ties go to the first in scan order. Writes the columns, returns their count.
// Every pair of the database passes through here: explicit AVX-512 and AVX2 versions (GCC's
// vectorizer leaves the compare chain scalar), picked at run time.
int row_minima_scalar(const float* U, const float* M, const float* Dn, int a, int b, int* out) {
  int count = 0;
  for (int j = a; j < b; ++j) {
    const float m = M[j];
    if (m < M[j - 1] && m <= M[j + 1] && m < U[j - 1] && m < U[j] && m < U[j + 1] && m <= Dn[j - 1] && m <= Dn[j] && m <= Dn[j + 1]) out[count++] = j;
  }
  return count;
}

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
__attribute__((target("avx512f"))) int row_minima_avx512(const float* U, const float* M, const float* Dn, int a, int b, int* out) {
  int count = 0, j = a;
  for (; j + 16 <= b; j += 16) {
    const __m512 m = _mm512_loadu_ps(M + j);
    __mmask16 k = _mm512_cmp_ps_mask(m, _mm512_loadu_ps(M + j - 1), _CMP_LT_OQ);
    k = _mm512_mask_cmp_ps_mask(k, m, _mm512_loadu_ps(M + j + 1), _CMP_LE_OQ);
    k = _mm512_mask_cmp_ps_mask(k, m, _mm512_loadu_ps(U + j - 1), _CMP_LT_OQ);
    k = _mm512_mask_cmp_ps_mask(k, m, _mm512_loadu_ps(U + j), _CMP_LT_OQ);
    k = _mm512_mask_cmp_ps_mask(k, m, _mm512_loadu_ps(U + j + 1), _CMP_LT_OQ);
    k = _mm512_mask_cmp_ps_mask(k, m, _mm512_loadu_ps(Dn + j - 1), _CMP_LE_OQ);
    k = _mm512_mask_cmp_ps_mask(k, m, _mm512_loadu_ps(Dn + j), _CMP_LE_OQ);
    k = _mm512_mask_cmp_ps_mask(k, m, _mm512_loadu_ps(Dn + j + 1), _CMP_LE_OQ);
    for (unsigned bits = k; bits; bits &= bits - 1) out[count++] = j + __builtin_ctz(bits);
  }
  if (j < b) {
    // The last 1..15 columns under a mask (masked-off lanes are not read): clips of ~150 frames
    // leave such a tail in every row of every tile (docs/design_figures.md: its cost in scalar code).
    const __mmask16 live = static_cast<__mmask16>((1u << (b - j)) - 1);
    const __m512 m = _mm512_maskz_loadu_ps(live, M + j);
    __mmask16 k = _mm512_mask_cmp_ps_mask(live, m, _mm512_maskz_loadu_ps(live, M + j - 1), _CMP_LT_OQ);
    k = _mm512_mask_cmp_ps_mask(k, m, _mm512_maskz_loadu_ps(live, M + j + 1), _CMP_LE_OQ);
    k = _mm512_mask_cmp_ps_mask(k, m, _mm512_maskz_loadu_ps(live, U + j - 1), _CMP_LT_OQ);
    k = _mm512_mask_cmp_ps_mask(k, m, _mm512_maskz_loadu_ps(live, U + j), _CMP_LT_OQ);
    k = _mm512_mask_cmp_ps_mask(k, m, _mm512_maskz_loadu_ps(live, U + j + 1), _CMP_LT_OQ);
    k = _mm512_mask_cmp_ps_mask(k, m, _mm512_maskz_loadu_ps(live, Dn + j - 1), _CMP_LE_OQ);
    k = _mm512_mask_cmp_ps_mask(k, m, _mm512_maskz_loadu_ps(live, Dn + j), _CMP_LE_OQ);
    k = _mm512_mask_cmp_ps_mask(k, m, _mm512_maskz_loadu_ps(live, Dn + j + 1), _CMP_LE_OQ);
    for (unsigned bits = k; bits; bits &= bits - 1) out[count++] = j + __builtin_ctz(bits);
  }
  return count;
}

__attribute__((target("avx2"))) int row_minima_avx2(const float* U, const float* M, const float* Dn, int a, int b, int* out) {
  int count = 0, j = a;
  for (; j + 8 <= b; j += 8) {
    const __m256 m = _mm256_loadu_ps(M + j);
    __m256 k = _mm256_cmp_ps(m, _mm256_loadu_ps(M + j - 1), _CMP_LT_OQ);
    k = _mm256_and_ps(k, _mm256_cmp_ps(m, _mm256_loadu_ps(M + j + 1), _CMP_LE_OQ));
    k = _mm256_and_ps(k, _mm256_cmp_ps(m, _mm256_loadu_ps(U + j - 1), _CMP_LT_OQ));
    k = _mm256_and_ps(k, _mm256_cmp_ps(m, _mm256_loadu_ps(U + j), _CMP_LT_OQ));
    k = _mm256_and_ps(k, _mm256_cmp_ps(m, _mm256_loadu_ps(U + j + 1), _CMP_LT_OQ));
    k = _mm256_and_ps(k, _mm256_cmp_ps(m, _mm256_loadu_ps(Dn + j - 1), _CMP_LE_OQ));
    k = _mm256_and_ps(k, _mm256_cmp_ps(m, _mm256_loadu_ps(Dn + j), _CMP_LE_OQ));
    k = _mm256_and_ps(k, _mm256_cmp_ps(m, _mm256_loadu_ps(Dn + j + 1), _CMP_LE_OQ));
    for (unsigned bits = static_cast<unsigned>(_mm256_movemask_ps(k)); bits; bits &= bits - 1) out[count++] = j + __builtin_ctz(bits);
  }
  return count + row_minima_scalar(U, M, Dn, j, b, out + count);
}
#endif

using RowMinimaFn = int (*)(const float*, const float*, const float*, int, int, int*);
RowMinimaFn pick_row_minima() {
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx512f")) return row_minima_avx512;
  if (__builtin_cpu_supports("avx2")) return row_minima_avx2;
#endif
  return row_minima_scalar;
}
const RowMinimaFn row_minima = pick_row_minima();

}  // namespace

PairScan::PairScan(const FrameFeatures& f, const std::vector<std::uint8_t>& contacts, ScanOptions o)
    : f_(f), contacts_(contacts), o_(std::move(o)), kernel_(f), n_(f.num_frames) {
  SEGUE_ASSERT(o_.window >= 1, "PairScan: window must be at least 1");
  SEGUE_ASSERT(contacts_.empty() || contacts_.size() == static_cast<std::size_t>(n_), "PairScan: one contact state per frame");
  clip_.resize(n_);
  for (std::size_t c = 0; c + 1 < f.clip_start.size(); ++c)
    for (int r = f.clip_start[c]; r < f.clip_start[c + 1]; ++r) clip_[r] = static_cast<int>(c);
  const int blocks = (n_ + kBlock - 1) / kBlock;
  for (int i = 0; i < blocks; ++i)
    for (int j = i; j < blocks; ++j) work_.push_back({i, j});
}

CandidateScan PairScan::run_all(int first_new, std::span<const Candidate> seed) const {
  std::vector<int> items(work_.size());
  for (std::size_t b = 0; b < items.size(); ++b) items[b] = static_cast<int>(b);
  return run(items, first_new, seed);
}

float clip_pair_cut(float cap, const std::vector<double>& scale, int a, int b) {
  if (scale.empty() || cap >= 3.0e38f) return cap;
  return cap * static_cast<float>(0.5 * (scale[a] + scale[b]));
}

float clip_pair_best_cut(float cap, float pair_cap, const std::vector<double>& scale, int a, int b) {
  return clip_pair_cut(a == b ? cap : pair_cap, scale, a, b);
}

// Descent in the order the scan ranks pairs, key (D, r, j): a pair is a local minimum exactly
// when its key is below every neighbour's in the same clip pair (earlier neighbours strictly
// larger, later ones larger or equal: scan_tile's rule). Each step moves to the smallest
// neighbour, so the key falls and the walk ends. 3 x 3 values come from the kernel (3 rows x
// one or two tiles of 16: ~50 pairs a step).
Candidate PairScan::descend_to_candidate(int a, int b) const {
  constexpr int kDescents = 1;  // one descent (of at most 2 tries): more found better bests, but cost more than they saved
  const int cs_a = f_.clip_start[a], ce_a = f_.clip_start[static_cast<std::size_t>(a) + 1];
  const int cs_b = f_.clip_start[b], ce_b = f_.clip_start[static_cast<std::size_t>(b) + 1];
  if (ce_a - cs_a < 2 || ce_b - cs_b < 1) return {0, 0, kNoCandidate};
  std::uint32_t seed = static_cast<std::uint32_t>(a) * 2654435761u ^ (static_cast<std::uint32_t>(b) + 0x9e3779b9u);
  const auto next = [&](int lo, int hi) {
    seed = seed * 1664525u + 1013904223u;
    return lo + static_cast<int>((seed >> 8) % static_cast<std::uint32_t>(hi - lo));
  };
  float tile[3 * 32];  // called once per pair of clips (millions): no allocation
  constexpr float inf = std::numeric_limits<float>::infinity();
  Candidate best{0, 0, kNoCandidate};
  for (int attempt = 0, found = 0; attempt < 2 * kDescents && found < kDescents; ++attempt) {
    int r = next(cs_a + 1, ce_a), j = next(cs_b, ce_b);
    for (int step = 0; step < 200; ++step) {
      // D over rows r-1..r+1, columns j-1..j+1 (+inf outside the clip pair's valid rows and columns).
      const int r0 = std::max(r - 1, 0), r1 = std::min(r + 2, n_);
      const int t0 = std::max(j - 1, 0) / 16, t1 = std::min(j + 1, n_ - 1) / 16 + 1;  // one tile, unless j is at a tile's edge
      kernel_.tiles(r0, r1, t0, t1, tile, 32);
      float v[3][3];
      for (int dr = -1; dr <= 1; ++dr)
        for (int dj = -1; dj <= 1; ++dj) {
          const int rr = r + dr, jj = j + dj;
          // Rows: r's clip, and r - 2 too for the row above (r - 1's own predecessor); columns: b.
          const bool ok = rr - 1 >= cs_a && rr < ce_a && jj >= cs_b && jj < ce_b;
          v[dr + 1][dj + 1] = ok ? tile[static_cast<std::size_t>(rr - r0) * 32 + static_cast<std::size_t>(jj - t0 * 16)] : inf;
        }
      const float m = v[1][1];
      int br = 1, bj = 1;
      for (int x = 0; x < 3; ++x)
        for (int y = 0; y < 3; ++y)
          if (v[x][y] < v[br][bj] || (v[x][y] == v[br][bj] && (x < br || (x == br && y < bj)))) {
            br = x;
            bj = y;
          }
      if (br == 1 && bj == 1) {
        // (r, j) is a local minimum: a candidate if the feet agree.
        if (!contacts_.empty() && o_.prune_contacts && contacts_[r] != contacts_[j]) break;
        ++found;
        if (const Candidate c{r - 1, j, m}; better(c, best)) best = c;
        break;
      }
      r += br - 1;
      j += bj - 1;
    }
  }
  return best;
}

std::vector<double> PairScan::estimate_work(std::span<const int> items) const {
  std::vector<double> out(items.size(), 0.0);
  const bool bounded = o_.known_cuts && o_.bounds && o_.window == 1;
  const int n = n_;
  parallel_for(0, static_cast<long long>(items.size()), 16, o_.threads, [&](long long k0, long long k1) {
    const std::size_t ld = static_cast<std::size_t>(kBlock + 48);
    std::vector<float> buf(4 * ld), thr(4 * ld);
    for (long long k = k0; k < k1; ++k) {
      const auto [I, J] = work_[items[static_cast<std::size_t>(k)]];
      const int i0 = I * kBlock, i1 = std::min(n, i0 + kBlock), j0 = J * kBlock, j1 = std::min(n, j0 + kBlock);
      const double pairs = static_cast<double>(i1 - i0) * (j1 - j0);
      if (!bounded) {
        out[k] = pairs;
        continue;
      }
      const int tl0 = j0 / 16, tl1 = (j1 + 15) / 16, base = tl0 * 16;
      double work = 0, seen = 0;
      for (int r0 = i0; r0 + 4 <= i1; r0 += 64) {
        for (int r = 0; r < 4; ++r)
          for (int j = base; j < tl1 * 16; ++j) {
            float t = -1.0f;
            if (j >= j0 && j < j1) {
              const int a = clip_[r0 + r], b = clip_[j];
              t = pair_cut(a, b);  // never below cut(a, b)
            }
            thr[static_cast<std::size_t>(r) * ld + static_cast<std::size_t>(j - base)] = t;
          }
        std::array<long long, DistanceKernel::kStages + 1> st{};
        kernel_.tiles_bounded(r0, r0 + 4, tl0, tl1, thr.data(), ld, buf.data(), ld, st.data());
        for (int q = 0; q <= DistanceKernel::kStages; ++q) {
          work += static_cast<double>(st[q]) * kernel_.stage_cost(q);
          seen += static_cast<double>(st[q]);
        }
      }
      out[k] = seen > 0 ? pairs * work / seen : pairs;
    }
  });
  return out;
}

float PairScan::cut(int a, int b) const { return clip_pair_cut(o_.cap, o_.clip_scale, a, b); }
float PairScan::pair_cut(int a, int b) const { return clip_pair_best_cut(o_.cap, o_.pair_cap, o_.clip_scale, a, b); }

// One work item is a pair of blocks of frames (I <= J): the tile of D over rows I and columns J
// (with a one-frame halo, and the window's frames), scanned as rows I against columns J and,
// transposed (D is symmetric, bit for bit), as rows J against columns I. Rows receive candidates
// from many items, in any order: they collect in per-block buffers trimmed to each frame's best
// `keep_per_frame` as they grow (the best k of a union is the best k of the parts' best k).
//
// Bounds (ScanOptions::bounds). A pair (r, j) must be known exactly when its distance could be
// kept: need(r, j) = max(min(cut_ab, R(r - 1)), P_ab), where R(i) is frame i's keep_per_frame-th
// best candidate so far (a per-frame heap; +inf until it has that many), P_ab what the connect
// rule could still take from clips (a, b) (a != b; PairScanRun::connect_need: the larger of a's
// and b's list limits, at most the pair's best cut), and a, b the clips of r and j. A pair also
// decides whether its 3 x 3 neighbours are local minima, so the kernel may stop a pair only above
// the largest need in its neighbourhood, for both uses (rows r against j, and j against r):
// thr(r, j) = max over {(r, j), (j, r)} of max(min(cut_ab, Rext(row)), P_ab), Rext(r) = max of
// R(r - 2 .. r). A stopped pair reads as +inf. That is exact: a pair that is kept has D <= its
// need at the end, which is at most its need at any earlier time (all thresholds only fall); each
// neighbour the kernel stopped had D' > thr >= that need >= D, so treating it as +inf changes no
// decision about a kept pair. Pairs that wrongly pass as local minima next to a stopped one have
// D >= D' > their need, so the row buffers and the connect lists never take them.
// PairScanRun holds what the threads share, TileScanner what each thread owns.
// The state one PairScan::run shares between its threads: per-frame row cuts (with the heaps that
// keep them exact), per clip connect limits, and the per-block row buffers candidates are
// delivered to. Stages: the constructor seeds the row cuts, seed_pair_thresholds() starts each
// clip's connect limits from descents, order_items() ranks the work,
// scan() runs the workers (TileScanner, one per thread), collect() merges their results.
class PairScanRun {
 public:
  PairScanRun(const PairScan& scan, std::span<const int> items, int first_new, std::span<const Candidate> seed);
  CandidateScan run();

 private:
  friend class TileScanner;
  struct RowBuffer {
    std::mutex mu;
    std::vector<Candidate> c;
  };
  void seed_pair_thresholds();
  std::vector<int> order_items() const;
  CandidateScan collect(std::vector<CandidateScan>& parts);

  int clip(int r) const { return clip_[r]; }
  int end_of(int r) const { return f_.clip_start[clip_[r] + 1]; }
  float row_cut(int r) const { return row_cut_[r].load(std::memory_order_relaxed); }
  // Rext(i) = max(R(i - 2), R(i - 1), R(i)): the loosest row cut of row i's neighbourhood.
  float rext(int i) const {
    float v = 0;
    for (int q = std::max(0, i - 2); q <= std::min(n_ - 1, i); ++q) v = std::max(v, row_cut(q));
    return v;
  }
  // Frame `from`'s K best distances so far; the caller holds from's block lock.
  void heap_push(int from, float d) {
    float* h = heap_.data() + static_cast<std::size_t>(from) * static_cast<std::size_t>(K_);
    int& hs = heap_size_[from];
    if (hs < K_) {
      h[hs++] = d;
      std::push_heap(h, h + hs);
    } else if (d < h[0]) {
      std::pop_heap(h, h + K_);
      h[K_ - 1] = d;
      std::push_heap(h, h + K_);
    } else {
      return;
    }
    if (hs == K_) row_cut_[from].store(h[0], std::memory_order_relaxed);
  }
  static void lower(std::atomic<float>& p, float d) {
    for (float cur = p.load(std::memory_order_relaxed); d < cur && !p.compare_exchange_weak(cur, d, std::memory_order_relaxed);) {}
  }
  // The cut of clip pair (a, b), and the cut of its best (ScanOptions).
  float cut(int a, int b) const { return known_ ? s_.cut(a, b) : o_.cap; }
  float best_cut(int a, int b) const { return known_ ? s_.pair_cut(a, b) : 3.0e38f; }
  // The distance a candidate of clips a -> b (a != b) must not exceed to be one of the connect
  // rule's: a's list of nearest targets or b's of nearest sources could still take it.
  float connect_limit(int a, int b) const {
    const float lists = std::max(out_limit_[static_cast<std::size_t>(a)].load(std::memory_order_relaxed),
                                 in_limit_[static_cast<std::size_t>(b)].load(std::memory_order_relaxed));
    const float groups = std::max(out_group_thr(a, ClipPairBests::group_of(b)).load(std::memory_order_relaxed),
                                  in_group_thr(ClipPairBests::group_of(a), b).load(std::memory_order_relaxed));
    return std::max(lists, groups);
  }
  std::atomic<float>& out_group_thr(int a, int g) const {
    return group_thr_[(static_cast<std::size_t>(a) * static_cast<std::size_t>(G_) + static_cast<std::size_t>(g)) * 2];
  }
  std::atomic<float>& in_group_thr(int g, int b) const {
    return group_thr_[(static_cast<std::size_t>(b) * static_cast<std::size_t>(G_) + static_cast<std::size_t>(g)) * 2 + 1];
  }
  // What could keep a candidate of clips a -> b for the connect rule (-1: nothing, within a clip).
  float connect_need(int a, int b) const { return a == b ? -1.0f : std::min(best_cut(a, b), connect_limit(a, b)); }
  // After a thread's lists took a candidate of a -> b: the shared limits follow its lists (a
  // part's keep-th best is an upper bound of the whole's).
  void lower_limits(int a, int b, const ClipPairBests& mine) {
    lower(out_limit_[static_cast<std::size_t>(a)], mine.out_limit(a));
    lower(in_limit_[static_cast<std::size_t>(b)], mine.in_limit(b));
  }
  // c of clips a -> b into the shared group bests (a cell only ever improves, under its stripe's
  // lock; the thresholds are read without one).
  void offer_group(int a, int b, const Candidate& c) {
    const int ga = ClipPairBests::group_of(a), gb = ClipPairBests::group_of(b);
    const std::size_t cells[2] = {(static_cast<std::size_t>(a) * static_cast<std::size_t>(G_) + static_cast<std::size_t>(gb)) * 2,
                                  (static_cast<std::size_t>(b) * static_cast<std::size_t>(G_) + static_cast<std::size_t>(ga)) * 2 + 1};
    for (const std::size_t q : cells) {
      if (c.distance > group_thr_[q].load(std::memory_order_relaxed)) continue;
      std::lock_guard<std::mutex> lock(group_locks_[q % group_locks_.size()]);
      if (better(c, group_best_[q])) {
        group_best_[q] = c;
        lower(group_thr_[q], c.distance);
      }
    }
  }

  const PairScan& s_;
  const FrameFeatures& f_;
  const std::vector<std::uint8_t>& contacts_;
  const ScanOptions& o_;
  const DistanceKernel& kernel_;
  const std::vector<int>& clip_;                  // per frame
  const std::vector<std::pair<int, int>>& work_;  // block pairs
  std::span<const int> items_;
  const int first_new_, n_, W_, K_, C_, nblocks_, G_;  // G_: groups of clips (ClipPairBests::groups)
  const bool known_, bounded_, contacts_rule_, rule_, every_;
  const std::vector<std::uint8_t>& landing_only_;
  const std::size_t trim_at_;
  std::vector<RowBuffer> rows_of_;  // per block of source frames
  // Per source frame, the distance of its K-th best candidate so far (once it has that many):
  // worse ones need not be collected, nor (bounded) computed. Only ever lowered; read without
  // ordering, as a stale (higher) value only lets through what the final trim drops. Kept exact
  // by a max-heap of each frame's K best distances, under its block's lock.
  std::vector<std::atomic<float>> row_cut_;
  std::vector<float> heap_;
  std::vector<int> heap_size_;
  // Per clip, the connect rule's limits as a source and as a target (ClipPairBests::out_limit,
  // in_limit): the lowest any thread's lists reached, or a descent's bound. Only ever lowered.
  std::vector<std::atomic<float>> out_limit_, in_limit_;
  // Per clip and group of clips (ClipPairBests::groups), the best so far from the clip into the
  // group and from the group into the clip, interleaved; a group's best can only be beaten below it.
  mutable std::vector<std::atomic<float>> group_thr_;
  std::vector<Candidate> group_best_;    // the cells' candidates, laid out as group_thr_
  std::vector<std::mutex> group_locks_;  // stripes over the cells
  std::atomic<std::size_t> next_{0};
  std::atomic<long long> done_{0};
  double seed_seconds_ = 0;
  long long seed_bytes_ = 0;  // the descents' heaps, while they live
};

// One thread's share of a run: its tile buffers, and the candidates it found that wait for
// delivery to their block's row buffer.
class TileScanner {
 public:
  TileScanner(PairScanRun& run, CandidateScan& out);
  void scan_item(int item);  // one work item: the tile, then its rows and (I != J) its transpose

 private:
  // One row r of a tile: the distances of r, the rows above and below (an +inf row outside r's clip).
  struct Row {
    int r, ci;
    const float *M, *U, *Dn;
  };
  void compute_tile(int h0, int h1, int tl0, int tl1, int e0, int e1, int base);
  const float* window_average(int h0, int w1, int e0, int jend, int base);
  void thresholds(int h0, int h1, int base, int tiles, int e0, int e1);
  void scan_tile(const float* T, std::size_t tld, int row0, int col0, int ra, int rb, int ca, int cb);
  void take(const Row& row, int j);
  void offer(int a, int b, const Candidate& c);
  void scan_every_pair(const Row& row, int ja, int jb);
  void scan_local_minima(const Row& row, int ja, int jb);
  void deliver(int block);

  PairScanRun& run_;
  CandidateScan& out_;
  const std::size_t ld_, hrows_;  // tile columns (padded to tiles of 16), tile rows
  std::vector<float> buf_, win_, tr_, thr_, col_ext_, col_part_, inf_;
  std::vector<int> found_;
  std::vector<Candidate> mine_;
};

PairScanRun::PairScanRun(const PairScan& s, std::span<const int> items, int first_new, std::span<const Candidate> seed)
    : s_(s),
      f_(s.f_),
      contacts_(s.contacts_),
      o_(s.o_),
      kernel_(s.kernel_),
      clip_(s.clip_),
      work_(s.work_),
      items_(items),
      first_new_(first_new),
      n_(s.n_),
      W_(s.o_.window),
      K_(s.o_.keep_per_frame),
      C_(static_cast<int>(s.f_.clip_start.size()) - 1),
      nblocks_((s.n_ + PairScan::kBlock - 1) / PairScan::kBlock),
      G_((C_ + ClipPairBests::kGroup - 1) / ClipPairBests::kGroup),
      known_(s.o_.known_cuts),
      bounded_(s.o_.known_cuts && s.o_.bounds && s.o_.window == 1),
      contacts_rule_(s.o_.prune_contacts && !s.contacts_.empty()),
      rule_(s.o_.prune_local_maxima),
      every_(s.o_.every_pair),
      landing_only_(s.o_.landing_only),
      trim_at_(s.o_.keep_per_frame > 0 ? static_cast<std::size_t>(4 * s.o_.keep_per_frame * PairScan::kBlock) : SIZE_MAX),
      rows_of_(nblocks_),
      row_cut_(n_),
      heap_(K_ > 0 ? static_cast<std::size_t>(n_) * static_cast<std::size_t>(K_) : 0),
      heap_size_(K_ > 0 ? n_ : 0, 0) {
  SEGUE_ASSERT(!(rule_ && every_), "PairScan: every_pair needs the local-maxima rule off");
  for (auto& c : row_cut_) c.store(known_ ? 3.0e38f : s.o_.cap, std::memory_order_relaxed);
  if (K_ > 0)
    for (const Candidate& c : seed)
      if (c.from < first_new_) heap_push(c.from, c.distance);
  out_limit_ = std::vector<std::atomic<float>>(static_cast<std::size_t>(C_));
  in_limit_ = std::vector<std::atomic<float>>(static_cast<std::size_t>(C_));
  for (int c = 0; c < C_; ++c) {
    out_limit_[static_cast<std::size_t>(c)].store(3.4e38f, std::memory_order_relaxed);
    in_limit_[static_cast<std::size_t>(c)].store(3.4e38f, std::memory_order_relaxed);
  }
  group_thr_ = std::vector<std::atomic<float>>(static_cast<std::size_t>(C_) * static_cast<std::size_t>(G_) * 2);
  for (auto& t : group_thr_) t.store(3.4e38f, std::memory_order_relaxed);
  group_best_.assign(group_thr_.size(), Candidate{0, 0, kNoCandidate});
  group_locks_ = std::vector<std::mutex>(4096);
}

// Each clip's connect limits start from candidates found by descent (when the local-maxima rule
// is on: a descent ends at a local minimum): the keep-th smallest of a clip's descents, each a
// little above its distance (the descent's kernel call groups rows differently from the scan's,
// and a last-bit difference must not put a pair's true best above the limit), bounds the keep-th
// best of its pairs. Only descents the scan will record count (under their pair's cut). As a
// target, a clip's descents come from every source: a max-heap of keep per clip, under a lock
// per 64 clips.
void PairScanRun::seed_pair_thresholds() {
  const auto start = std::chrono::steady_clock::now();
  if (bounded_ && rule_) {
    const int keep = ClipPairBests::kKeep;
    std::vector<std::vector<float>> in_heap(static_cast<std::size_t>(C_));
    std::vector<std::mutex> locks(static_cast<std::size_t>(C_ / 64 + 1));
    parallel_for(0, C_, 1, o_.threads, [&](long long a0, long long a1) {
      std::vector<float> out;
      for (int a = static_cast<int>(a0); a < a1; ++a) {
        out.clear();
        for (int b = 0; b < C_; ++b) {
          if (b == a || (first_new_ > 0 && f_.clip_start[std::max(a, b) + 1] <= first_new_)) continue;  // old x old: not scanned
          const Candidate c = s_.descend_to_candidate(a, b);
          const float bound = c.distance * (1.0f + 1e-5f);
          if (c.distance >= kNoCandidate || bound > best_cut(a, b)) continue;
          out.push_back(bound);
          lower(out_group_thr(a, ClipPairBests::group_of(b)), bound);
          lower(in_group_thr(ClipPairBests::group_of(a), b), bound);
          std::lock_guard<std::mutex> lock(locks[static_cast<std::size_t>(b / 64)]);
          std::vector<float>& h = in_heap[static_cast<std::size_t>(b)];
          if (static_cast<int>(h.size()) < keep) {
            h.push_back(bound);
            std::push_heap(h.begin(), h.end());
          } else if (bound < h.front()) {
            std::pop_heap(h.begin(), h.end());
            h.back() = bound;
            std::push_heap(h.begin(), h.end());
          }
        }
        if (static_cast<int>(out.size()) >= keep) {
          std::nth_element(out.begin(), out.begin() + (keep - 1), out.end());
          lower(out_limit_[static_cast<std::size_t>(a)], out[static_cast<std::size_t>(keep - 1)]);
        }
      }
    });
    seed_bytes_ = static_cast<long long>(in_heap.capacity() * sizeof(in_heap[0]));
    for (int b = 0; b < C_; ++b) {
      const auto& h = in_heap[static_cast<std::size_t>(b)];
      seed_bytes_ += static_cast<long long>(h.capacity() * sizeof(float));
      if (static_cast<int>(h.size()) == keep) lower(in_limit_[static_cast<std::size_t>(b)], h.front());
    }
  }
  seed_seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// Bounded: the most alike blocks first (by the distance between their frames' mean features),
// so that every frame meets its best candidates early and its threshold falls before the far
// blocks come; the order changes no result, only how much is skipped.
std::vector<int> PairScanRun::order_items() const {
  std::vector<int> order(items_.begin(), items_.end());
  if (!bounded_ || order.size() < 2) return order;
  const int dims = kernel_.dims();
  std::vector<double> mean(static_cast<std::size_t>(nblocks_) * static_cast<std::size_t>(dims), 0.0);
  const auto block_mean = [&](int b) { return mean.data() + static_cast<std::size_t>(b) * static_cast<std::size_t>(dims); };
  for (int i = 0; i < n_; ++i) {
    const float* x = kernel_.features(i);
    double* m = block_mean(i / PairScan::kBlock);
    for (int d = 0; d < dims; ++d) m[d] += static_cast<double>(x[d]);
  }
  for (int b = 0; b < nblocks_; ++b) {
    const double size = std::min(n_, (b + 1) * PairScan::kBlock) - b * PairScan::kBlock;
    for (int d = 0; d < dims; ++d) block_mean(b)[d] /= size;
  }
  std::vector<std::pair<double, int>> keyed;
  keyed.reserve(order.size());
  for (int it : order) {
    const auto [I, J] = work_[it];
    double d2 = 0;
    for (int d = 0; d < dims; ++d) {
      const double x = block_mean(I)[d] - block_mean(J)[d];
      d2 += x * x;
    }
    keyed.push_back({d2, it});
  }
  std::sort(keyed.begin(), keyed.end());
  for (std::size_t q = 0; q < keyed.size(); ++q) order[q] = keyed[q].second;
  return order;
}

CandidateScan PairScanRun::run() {
  seed_pair_thresholds();
  const std::vector<int> order = order_items();
  const int threads = std::max(1, std::min<int>(worker_threads(o_.threads), static_cast<int>(items_.size())));
  std::vector<CandidateScan> parts(threads);
  const long long total = static_cast<long long>(items_.size());
  parallel_for(0, threads, 1, threads, [&](long long t0, long long t1) {
    for (long long t = t0; t < t1; ++t) {
      TileScanner scanner(*this, parts[t]);
      for (std::size_t idx; (idx = next_.fetch_add(1)) < order.size();) {
        scanner.scan_item(order[idx]);
        const long long d = done_.fetch_add(1) + 1;
        if (t == 0 && o_.progress) o_.progress(d, total);
      }
    }
  });
  // Thread 0 reports as it goes; the last items may end on another thread, so the end is said here.
  if (o_.progress) o_.progress(total, total);
  return collect(parts);
}

CandidateScan PairScanRun::collect(std::vector<CandidateScan>& parts) {
  long long connect = seed_bytes_ +
      static_cast<long long>((out_limit_.size() + in_limit_.size() + group_thr_.size()) * sizeof(std::atomic<float>) + group_best_.size() * sizeof(Candidate) +
                             group_locks_.size() * sizeof(std::mutex));
  for (const CandidateScan& p : parts) connect += static_cast<long long>(p.pair_best.bytes());
  CandidateScan all = std::move(parts[0]);
  for (std::size_t t = 1; t < parts.size(); ++t) all.merge(std::move(parts[t]));
  // The threads' lists and the shared groups into one set with both (exact: each is a set of
  // pairs' bests, and offering them rebuilds the whole's; ClipPairBests).
  ClipPairBests both(C_);
  both.merge(all.pair_best);
  for (const Candidate& c : group_best_)
    if (c.distance < kNoCandidate) both.offer(clip_[static_cast<std::size_t>(c.from)], clip_[static_cast<std::size_t>(c.to)], c);
  all.pair_best = std::move(both);
  all.work.seed_seconds = seed_seconds_;
  all.work.connect_bytes = connect;
  all.work.clips = C_;
  all.candidates.clear();
  for (auto& rb : rows_of_) {
    keep_best_per_frame(rb.c, K_);
    all.candidates.insert(all.candidates.end(), rb.c.begin(), rb.c.end());
  }
  // The funnel: with known cuts only the kept candidates are known (build_transitions fills them
  // in after merging); otherwise every local minimum was seen.
  if (!known_) {
    all.local_minima = all.work.local_minima;
    all.after_contacts = all.work.after_contacts;
  }
  return all;
}

TileScanner::TileScanner(PairScanRun& run, CandidateScan& out)
    : run_(run),
      out_(out),
      ld_(static_cast<std::size_t>(PairScan::kBlock + 2 + run.W_ + 32)),
      hrows_(static_cast<std::size_t>(PairScan::kBlock + 1 + run.W_)),
      buf_(hrows_ * ld_),
      win_(run.W_ > 1 ? static_cast<std::size_t>(PairScan::kBlock + 2) * ld_ : 0),
      tr_(ld_ * ld_),
      thr_(run.bounded_ ? hrows_ * ld_ : 0),
      col_ext_(run.bounded_ ? ld_ : 0),
      col_part_(run.bounded_ ? ld_ : 0),
      inf_(ld_ + 2, std::numeric_limits<float>::infinity()),
      found_(PairScan::kBlock + 16) {
  // Lists only: the groups are the run's (PairScanRun::offer_group). Not through grow(), which
  // would allocate a thread's copy of them first (clips^2 / 32 candidates).
  out_.clips = run.C_;
  out_.pair_best.reset(run.C_, ClipPairBests::kKeep, false);
}

void TileScanner::scan_item(int item) {
  const PairScanRun& R = run_;
  const int n = R.n_;
  const auto [I, J] = R.work_[item];
  const int i0 = I * PairScan::kBlock, i1 = std::min(n, i0 + PairScan::kBlock), j0 = J * PairScan::kBlock, j1 = std::min(n, j0 + PairScan::kBlock);
  if (j1 <= R.first_new_) {  // old x old: nothing new here
    out_.work.old_pairs += static_cast<long long>(i1 - i0) * (j1 - j0) * (I == J ? 1 : 2);
    return;
  }
  const int h0 = std::max(0, i0 - 1), h1 = std::min(n, i1 + R.W_);  // tile rows
  const int e0 = std::max(0, j0 - 1), e1 = std::min(n, j1 + R.W_);  // tile columns
  const int tl0 = e0 / 16, tl1 = (e1 + 15) / 16, base = tl0 * 16;
  compute_tile(h0, h1, tl0, tl1, e0, e1, base);
  const int w1 = std::min(n, i1 + 1), jend = std::min(n, j1 + 1);  // the region the scans read
  const float* D = R.W_ > 1 ? window_average(h0, w1, e0, jend, base) : buf_.data();
  scan_tile(D, ld_, h0, base, i0, i1, j0, j1);
  deliver(I);
  if (I != J) {
    // Transposed: rows [e0, jend) x columns [h0, w1).
    const std::size_t tld = static_cast<std::size_t>(w1 - h0);
    for (int r = h0; r < w1; ++r)
      for (int j = e0; j < jend; ++j)
        tr_[static_cast<std::size_t>(j - e0) * tld + static_cast<std::size_t>(r - h0)] =
            D[static_cast<std::size_t>(r - h0) * ld_ + static_cast<std::size_t>(j - base)];
    scan_tile(tr_.data(), tld, e0, h0, j0, j1, i0, i1);
    deliver(J);
  }
}

// D over tile rows [h0, h1) x tiles [tl0, tl1) into buf_; bounded, through each pair's threshold.
void TileScanner::compute_tile(int h0, int h1, int tl0, int tl1, int e0, int e1, int base) {
  const DistanceKernel& kernel = run_.kernel_;
  if (run_.bounded_) {
    thresholds(h0, h1, base, tl1 - tl0, e0, e1);
    std::array<long long, DistanceKernel::kStages + 1> st{};
    kernel.tiles_bounded(h0, h1, tl0, tl1, thr_.data(), ld_, buf_.data(), ld_, st.data());
    for (int q = 0; q <= DistanceKernel::kStages; ++q) {
      out_.work.stopped[q] += st[q];
      out_.work.work += static_cast<double>(st[q]) * kernel.stage_cost(q);
    }
  } else {
    kernel.tiles(h0, h1, tl0, tl1, buf_.data(), ld_);
    const long long cells = static_cast<long long>(h1 - h0) * 16 * (tl1 - tl0);
    out_.work.stopped[DistanceKernel::kStages] += cells;
    out_.work.work += static_cast<double>(cells);
  }
  out_.work.pairs += static_cast<long long>(h1 - h0) * 16 * (tl1 - tl0);
}

// Kovar's window: the mean of D(r + m, j + m), m < W, truncated where either clip ends.
const float* TileScanner::window_average(int h0, int w1, int e0, int jend, int base) {
  for (int r = h0; r < w1; ++r) {
    const int er = run_.end_of(r);
    float* o = win_.data() + static_cast<std::size_t>(r - h0) * ld_;
    for (int j = e0; j < jend; ++j) {
      const int m_end = std::min({run_.W_, er - r, run_.end_of(j) - j});
      float sum = 0;
      for (int m = 0; m < m_end; ++m) sum += buf_[static_cast<std::size_t>(r + m - h0) * ld_ + static_cast<std::size_t>(j + m - base)];
      o[j - base] = sum / static_cast<float>(m_end);
    }
  }
  return win_.data();
}

// thr over rows [h0, h1) x columns [base, base + 16 * tiles): -1 (stop at once) outside
// [e0, e1), where nothing is read. Rows and columns each span a few clips: the column part
// (pair (j, r)) is made once per row clip, the row part (pair (r, j)) once per row and column
// clip, and each value is the larger of the two (one vectorized pass per run of columns).
void TileScanner::thresholds(int h0, int h1, int base, int tiles, int e0, int e1) {
  PairScanRun& R = run_;
  const int w = 16 * tiles;
  for (int j = base; j < base + w; ++j) col_ext_[j - base] = j >= e0 && j < e1 ? R.rext(j) : 0;
  for (int r0 = h0; r0 < h1;) {
    const int a = R.clip(r0), r1 = std::min(h1, R.end_of(r0));
    for (int j0 = e0; j0 < e1;) {
      const int b = R.clip(j0), j1 = std::min(e1, R.end_of(j0));
      const float cab = R.cut(a, b), pba = R.connect_need(b, a);
      for (int j = j0; j < j1; ++j) col_part_[j - base] = std::max(std::min(cab, col_ext_[j - base]), pba);
      j0 = j1;
    }
    for (int r = r0; r < r1; ++r) {
      float* o = thr_.data() + static_cast<std::size_t>(r - h0) * ld_;
      const float re = R.rext(r);
      for (int j = base; j < e0; ++j) o[j - base] = -1.0f;
      for (int j = e1; j < base + w; ++j) o[j - base] = -1.0f;
      for (int j0 = e0; j0 < e1;) {
        const int b = R.clip(j0), j1 = std::min(e1, R.end_of(j0));
        const float rp = std::max(std::min(R.cut(a, b), re), R.connect_need(a, b));
        const float* cp = col_part_.data() - base;
        for (int j = j0; j < j1; ++j) o[j - base] = std::max(rp, cp[j]);
        j0 = j1;
      }
    }
    r0 = r1;
  }
}

// Scans rows [ra, rb) against columns [ca, cb) of D(r, j) = T[(r - row0) * tld + (j - col0)]
// (defined one frame around), appending candidates to mine_.
void TileScanner::scan_tile(const float* T, std::size_t tld, int row0, int col0, int ra, int rb, int ca, int cb) {
  const PairScanRun& R = run_;
  const auto row_of = [&](int r) { return T + static_cast<std::ptrdiff_t>(r - row0) * static_cast<std::ptrdiff_t>(tld) - col0; };
  // Candidates of compared frame r leave from frame r - 1, their key; every_pair's frames are
  // sparse (the frame before one is not in the set), so there r keys its own candidates.
  for (int r = R.every_ ? ra : std::max(ra, 1); r < rb; ++r) {
    const int ci = R.clip(r);
    if (!R.every_ && R.clip(r - 1) != ci) continue;                            // r - 1 is its clip's last frame: nothing follows it
    if (R.every_ && !R.landing_only_.empty() && R.landing_only_[r]) continue;  // landed on only
    const int ja = r < R.first_new_ ? std::max(ca, R.first_new_) : ca, jb = cb;
    if (ja >= jb) continue;
    out_.pairs += jb - ja;
    const bool up = r - 2 >= 0 && R.clip(r - 2) == ci, down = r + 1 < R.n_ && R.clip(r + 1) == ci;
    const float* none = inf_.data() + 1 - (ja - 1);
    const Row row{r, ci, row_of(r), up ? row_of(r - 1) : none, down ? row_of(r + 1) : none};
    if (R.every_) {
      scan_every_pair(row, ja, jb);
    } else {
      scan_local_minima(row, ja, jb);
    }
  }
}

// Column j of `row` is a local minimum (or, without the local-maxima rule, any pair).
void TileScanner::take(const Row& row, int j) {
  PairScanRun& R = run_;
  const int r = row.r;
  if (j == r) return;  // i -> i+1 is playing on
  if (R.rule_) ++out_.work.local_minima;
  if (R.contacts_rule_ && R.contacts_[r] != R.contacts_[j]) return;
  const float m = row.M[j];
  const int cj = R.clip(j);
  if (!R.known_) out_.histogram.add(m);
  offer(row.ci, cj, {r - 1, j, m});
  if (!R.rule_) return;
  ++out_.work.after_contacts;
  if (m <= R.cut(row.ci, cj) && m <= R.row_cut(r - 1)) mine_.push_back({r - 1, j, m});
}

// take() for every pair (ScanOptions::every_pair), a run of columns of one clip at a time: the clip
// pair's cut, best and row cut are read once per run, and only the run's smallest distance can be
// the pair's best (ties go to the earlier column, as better() orders them). What take() would keep,
// exactly; a few times faster on this path, where every pair is a candidate.
void TileScanner::scan_every_pair(const Row& row, int ja, int jb) {
  PairScanRun& R = run_;
  const int r = row.r;
  const std::vector<std::uint8_t>& contacts = R.contacts_;
  const std::uint8_t cr = R.contacts_rule_ ? contacts[r] : 0;
  for (int s = ja; s < jb;) {
    const int cj = R.clip(s), e = std::min(R.end_of(s), jb);
    const float lim = std::min(R.cut(row.ci, cj), R.row_cut(r));
    float low = std::numeric_limits<float>::infinity();
    int at = -1;
    long long seen = 0, agree = 0;
    for (int j = s; j < e; ++j) {
      if (j == r) continue;
      ++seen;
      if (R.contacts_rule_ && contacts[j] != cr) continue;
      ++agree;
      const float m = row.M[j];
      if (!R.known_) out_.histogram.add(m);
      if (m < low) {
        low = m;
        at = j;
      }
      if (m <= lim) mine_.push_back({r, j, m});
    }
    out_.work.local_minima += seen;
    out_.work.after_contacts += agree;
    if (at >= 0) offer(row.ci, cj, {r, at, low});
    s = e;
  }
}

// The local minima of `row` over its 3 x 3 neighbourhood within each column clip (vectorized
// inside a clip, by hand at its edges), then (local-maxima rule off) every other pair.
void TileScanner::scan_local_minima(const Row& row, int ja, int jb) {
  PairScanRun& R = run_;
  const float *M = row.M, *U = row.U, *Dn = row.Dn;
  for (int s = ja; s < jb;) {
    const int cs = R.f_.clip_start[R.clip(s)], ce = R.end_of(s);
    const int a = s, e = std::min(ce, jb);
    // Edges of the clip, where a left or right neighbour is in another clip.
    const auto edge = [&](int j) {
      const float m = M[j];
      const bool l = j - 1 >= cs, rr = j + 1 < ce;
      if ((!l || (m < M[j - 1] && m < U[j - 1] && m <= Dn[j - 1])) && (!rr || (m <= M[j + 1] && m < U[j + 1] && m <= Dn[j + 1])) && m < U[j] && m <= Dn[j])
        take(row, j);
    };
    if (a == cs) edge(cs);
    const int ia = std::max(a, cs + 1), ib = std::min(e, ce - 1);
    if (ia < ib) {
      const int k = row_minima(U, M, Dn, ia, ib, found_.data());
      for (int q = 0; q < k; ++q) take(row, found_[q]);
    }
    if (ce - 1 >= a && ce - 1 < e && ce - 1 != cs) edge(ce - 1);
    s = e;
  }
  if (R.rule_) return;
  // Every pair is a candidate (the histogram holds only the local minima, so sigma means the same
  // with the rule on or off).
  const int r = row.r;
  for (int s = ja; s < jb;) {
    const int e = std::min(R.end_of(s), jb);
    const float lim = R.cut(row.ci, R.clip(s));
    for (int j = s; j < e; ++j) {
      if (j == r) continue;
      ++out_.work.local_minima;
      if (R.contacts_rule_ && R.contacts_[r] != R.contacts_[j]) continue;
      ++out_.work.after_contacts;
      if (M[j] <= lim && M[j] <= R.row_cut(r - 1)) mine_.push_back({r - 1, j, M[j]});
    }
    s = e;
  }
}

// The connect rule's candidate c of clips a -> b, to this thread's lists, when it is under the
// pair's cut and either list could still take it.
void TileScanner::offer(int a, int b, const Candidate& c) {
  PairScanRun& R = run_;
  if (a == b || c.distance > R.best_cut(a, b) || c.distance > R.connect_limit(a, b)) return;
  if (out_.pair_best.offer(a, b, c)) R.lower_limits(a, b, out_.pair_best);
  R.offer_group(a, b, c);
}

void TileScanner::deliver(int block) {
  if (mine_.empty()) return;
  PairScanRun& R = run_;
  PairScanRun::RowBuffer& rb = R.rows_of_[block];
  std::lock_guard<std::mutex> lock(rb.mu);
  if (R.K_ > 0)
    for (const Candidate& c : mine_) R.heap_push(c.from, c.distance);
  rb.c.insert(rb.c.end(), mine_.begin(), mine_.end());
  if (rb.c.size() > R.trim_at_) keep_best_per_frame(rb.c, R.K_);
  mine_.clear();
}

CandidateScan PairScan::run(std::span<const int> items, int first_new, std::span<const Candidate> seed) const {
  return PairScanRun(*this, items, first_new, seed).run();
}

double window_distance_reference(const FrameFeatures& f, int r, int j, int window) {
  const int er = f.clip_start[static_cast<std::size_t>(f.clip_of(r)) + 1], ej = f.clip_start[static_cast<std::size_t>(f.clip_of(j)) + 1];
  const int m_end = std::min({window, er - r, ej - j});
  double s = 0;
  for (int m = 0; m < m_end; ++m) s += frame_distance_reference(f, r + m, j + m);
  return s / m_end;
}

}  // namespace segue
