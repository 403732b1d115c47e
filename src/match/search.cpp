#include "segue/match/search.h"

#include <algorithm>
#include <cstring>

#include "segue/base/assert.h"

namespace segue {

namespace {

typedef float v4 __attribute__((vector_size(16)));
typedef float v8 __attribute__((vector_size(32)));
typedef float v16 __attribute__((vector_size(64)));
template <int W>
struct Vec;
template <>
struct Vec<4> {
  using T = v4;
};
template <>
struct Vec<8> {
  using T = v8;
};
template <>
struct Vec<16> {
  using T = v16;
};

// Squared distance of q to a row, and to a box (q clamped into [lo, hi] per value). Both add the
// same terms in the same order, so bound <= cost holds in floating point as well (each term of the
// bound is at most the row's: |clamp(q) - q| <= |x - q| for every x in the box, and rounding is
// monotone).
// Halves added pairwise (16 -> 8 -> 4 -> 2 -> 1): a fixed order, a few dependent adds instead of W.
template <int W>
__attribute__((always_inline)) inline float reduce(typename Vec<W>::T acc) {
  if constexpr (W == 4) {
    return (acc[0] + acc[2]) + (acc[1] + acc[3]);
  } else if constexpr (W == 8) {
    return reduce<4>(__builtin_shufflevector(acc, acc, 0, 1, 2, 3) + __builtin_shufflevector(acc, acc, 4, 5, 6, 7));
  } else {
    return reduce<8>(__builtin_shufflevector(acc, acc, 0, 1, 2, 3, 4, 5, 6, 7) + __builtin_shufflevector(acc, acc, 8, 9, 10, 11, 12, 13, 14, 15));
  }
}
template <int W>
__attribute__((always_inline)) inline float row_cost(const float* x, const float* q, int stride) {
  using T = typename Vec<W>::T;
  T acc{};
  for (int j = 0; j < stride; j += W) {
    T a, b;
    std::memcpy(&a, x + j, sizeof(T));
    std::memcpy(&b, q + j, sizeof(T));
    const T d = a - b;
    acc += d * d;
  }
  return reduce<W>(acc);
}
template <int W>
__attribute__((always_inline)) inline float box_cost(const float* lo, const float* hi, const float* q, int stride) {
  using T = typename Vec<W>::T;
  T acc{};
  for (int j = 0; j < stride; j += W) {
    T l, h, b;
    std::memcpy(&l, lo + j, sizeof(T));
    std::memcpy(&h, hi + j, sizeof(T));
    std::memcpy(&b, q + j, sizeof(T));
    T c = b < l ? l : b;  // clamp(b, l, h)
    c = c > h ? h : c;
    const T d = c - b;
    acc += d * d;
  }
  return reduce<W>(acc);
}

struct Args {
  const float* data;  // rows in tree order, stride floats each
  const int* id;      // tree order -> row
  int stride, rows;
  const float* q;
  const float* pairs;  // per inner node (pair_at): its two children's boxes, lo and hi each, 4 x stride
  const int* pair_at;
  const int* right;  // nodes: the second child (the first is the next node), or -1 for a leaf
  const int* first;  // nodes: first tree-order row
  const int* count;
  const std::uint8_t* allowed;  // by row (brute force)
  float bias;
  int skip_first, skip_last;
};

// Whether a row of cost c (bias included) replaces the best so far: less, or as little and lower
// than a best that is not the incumbent (a scan in row order keeps the lowest row among equals,
// and the incumbent loses only to strictly less).
__attribute__((always_inline)) inline bool better(float c, int row, const MatchIndex::Match& best, int incumbent) {
  return c < best.cost || (c == best.cost && best.row != incumbent && row < best.row);
}
// Whether a node whose rows cost at least `bound` can hold a better row (an equal bound may hold
// a lower row of equal cost, unless the best is the incumbent).
__attribute__((always_inline)) inline bool may_hold(float bound, const MatchIndex::Match& best, int incumbent) {
  return bound < best.cost || (bound == best.cost && best.row != incumbent);
}

// Best first: down the nearer child to a leaf, the farther ones kept in a heap by bound, then on
// from the nearest kept; a node is left when its bound says no row inside can win.
template <int W>
__attribute__((always_inline)) inline MatchIndex::Match search_impl(const Args& A, MatchIndex::Match best, MatchIndex::Stats& st) {
  const std::size_t S = static_cast<std::size_t>(A.stride);
  const int incumbent = best.row;
  if (A.rows == 0) return best;
  struct Item {
    float bound;
    int node;
  };
  // Greedy descent to a leaf along the nearer child, the farther ones kept in a heap by bound;
  // then the nearest kept node next (best first). The heap holds at most one node per box tested.
  thread_local std::vector<Item> heap;
  heap.clear();
  const auto later = [](const Item& x, const Item& y) { return x.bound > y.bound || (x.bound == y.bound && x.node > y.node); };
  Item it{0.0f, 0};  // every cost is at least 0
  for (;;) {
    if (may_hold(it.bound, best, incumbent)) {
      int n = it.node;
      bool open = true;
      for (int r = A.right[n]; r >= 0; r = A.right[n]) {
        const float* pb = A.pairs + static_cast<std::size_t>(A.pair_at[n]) * 4 * S;
        const float a = box_cost<W>(pb, pb + S, A.q, A.stride) + A.bias, b = box_cost<W>(pb + 2 * S, pb + 3 * S, A.q, A.stride) + A.bias;
        st.boxes += 2;
        const bool left_first = a <= b;
        const Item near{left_first ? a : b, left_first ? n + 1 : r}, far{left_first ? b : a, left_first ? r : n + 1};
        if (may_hold(far.bound, best, incumbent)) {
          heap.push_back(far);
          std::push_heap(heap.begin(), heap.end(), later);
        }
        if (!may_hold(near.bound, best, incumbent)) {
          open = false;
          break;
        }
        n = near.node;
      }
      if (open) {
        const int r0 = A.first[n], r1 = r0 + A.count[n];
        st.rows += r1 - r0;
        for (int i = r0; i < r1; ++i) {
          const int row = A.id[i];
          if (row >= A.skip_first && row <= A.skip_last) continue;
          const float c = row_cost<W>(A.data + static_cast<std::size_t>(i) * S, A.q, A.stride) + A.bias;
          if (better(c, row, best, incumbent)) best = {row, c};
        }
      }
    }
    if (heap.empty()) break;
    std::pop_heap(heap.begin(), heap.end(), later);
    it = heap.back();
    heap.pop_back();
    if (it.bound > best.cost) break;  // the nearest left is too far: so is every other
  }
  return best;
}

template <int W>
__attribute__((always_inline)) inline MatchIndex::Match brute_impl(const Args& A, MatchIndex::Match best) {
  for (int i = 0; i < A.rows; ++i) {
    if (!A.allowed[i] || (i >= A.skip_first && i <= A.skip_last)) continue;
    const float c = row_cost<W>(A.data + static_cast<std::size_t>(i) * static_cast<std::size_t>(A.stride), A.q, A.stride) + A.bias;
    if (c < best.cost) best = {i, c};
  }
  return best;
}

#define SEGUE_MATCH_VARIANT(NAME, W, ATTR)                                                                                                   \
  ATTR MatchIndex::Match search_##NAME(const Args& A, MatchIndex::Match best, MatchIndex::Stats& st) { return search_impl<W>(A, best, st); } \
  ATTR MatchIndex::Match brute_##NAME(const Args& A, MatchIndex::Match best) { return brute_impl<W>(A, best); }                              \
  ATTR float cost_##NAME(const float* x, const float* q, int stride) { return row_cost<W>(x, q, stride); }

SEGUE_MATCH_VARIANT(v4, 16, __attribute__((target("arch=x86-64-v4"))))
SEGUE_MATCH_VARIANT(v3, 8, __attribute__((target("arch=x86-64-v3"))))
SEGUE_MATCH_VARIANT(base, 4, )
#undef SEGUE_MATCH_VARIANT

struct Kernels {
  MatchIndex::Match (*search)(const Args&, MatchIndex::Match, MatchIndex::Stats&);
  MatchIndex::Match (*brute)(const Args&, MatchIndex::Match);
  float (*cost)(const float*, const float*, int);
};
// One choice per process, so every search, scan and cost agrees to the last bit.
const Kernels& kernels() {
  static const Kernels k = [] {
    __builtin_cpu_init();
    if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512dq"))
      return Kernels{search_v4, brute_v4, cost_v4};
    if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) return Kernels{search_v3, brute_v3, cost_v3};
    return Kernels{search_base, brute_base, cost_base};
  }();
  return k;
}

}  // namespace

MatchIndex::MatchIndex(std::span<const float> normalized, int values, std::span<const std::uint8_t> allowed) {
  SEGUE_ASSERT(values > 0 && normalized.size() % static_cast<std::size_t>(values) == 0, "MatchIndex: rows x values floats");
  values_ = values;
  rows_ = static_cast<int>(normalized.size() / static_cast<std::size_t>(values));
  SEGUE_ASSERT(allowed.size() == static_cast<std::size_t>(rows_), "MatchIndex: one allowed flag per row");
  stride_ = (values + 15) / 16 * 16;
  const std::size_t S = static_cast<std::size_t>(stride_), V = static_cast<std::size_t>(values);
  data_.assign(static_cast<std::size_t>(rows_) * S, 0.0f);
  for (int r = 0; r < rows_; ++r) std::copy_n(normalized.data() + static_cast<std::size_t>(r) * V, V, data_.data() + static_cast<std::size_t>(r) * S);
  allowed_.assign(allowed.begin(), allowed.end());
  // The tree: allowed rows split at the median of their widest value, down to kLeaf rows.
  std::vector<int> ids;
  for (int r = 0; r < rows_; ++r)
    if (allowed_[r]) ids.push_back(r);
  tree_ = {};
  if (!ids.empty()) build_tree(ids);
}

namespace {
constexpr int kLeaf = 8;
}  // namespace

void MatchIndex::build_tree(std::vector<int>& ids) {
  const std::size_t S = static_cast<std::size_t>(stride_);
  Tree& t = tree_;
  const auto x = [&](int row) { return data_.data() + static_cast<std::size_t>(row) * S; };
  // Depth first: a node's first child follows it, so a descent reads memory in order.
  const auto build = [&](const auto& self, int first, int count) -> int {
    const int n = static_cast<int>(t.first.size());
    t.first.push_back(first);
    t.count.push_back(count);
    t.right.push_back(-1);
    t.box.resize(t.box.size() + S, std::numeric_limits<float>::infinity());
    t.box.resize(t.box.size() + S, -std::numeric_limits<float>::infinity());
    float* lo = t.box.data() + static_cast<std::size_t>(n) * 2 * S;
    float* hi = lo + S;
    for (int i = first; i < first + count; ++i) {
      const float* v = x(ids[i]);
      for (std::size_t j = 0; j < S; ++j) {
        lo[j] = std::min(lo[j], v[j]);
        hi[j] = std::max(hi[j], v[j]);
      }
    }
    if (count <= kLeaf) return n;
    std::size_t dim = 0;
    float widest = -1;
    for (std::size_t j = 0; j < S; ++j)
      if (hi[j] - lo[j] > widest) {
        widest = hi[j] - lo[j];
        dim = j;
      }
    if (!(widest > 0)) return n;  // every row the same: a leaf, however many
    const int half = count / 2;
    auto b = ids.begin() + first;
    std::nth_element(b, b + half, b + count, [&](int p, int q) { return x(p)[dim] < x(q)[dim] || (x(p)[dim] == x(q)[dim] && p < q); });
    self(self, first, half);  // node n + 1
    const int r = self(self, first + half, count - half);
    t.right[n] = r;
    return n;
  };
  build(build, 0, static_cast<int>(ids.size()));
  // Each inner node holds its children's boxes side by side: one visit reads one block.
  t.pair_at.assign(t.first.size(), -1);
  int pairs = 0;
  for (std::size_t n = 0; n < t.first.size(); ++n)
    if (t.right[n] >= 0) t.pair_at[n] = pairs++;
  t.pairs.resize(static_cast<std::size_t>(pairs) * 4 * S);
  for (std::size_t n = 0; n < t.first.size(); ++n) {
    if (t.right[n] < 0) continue;
    float* out = t.pairs.data() + static_cast<std::size_t>(t.pair_at[n]) * 4 * S;
    std::copy_n(t.box.data() + (n + 1) * 2 * S, 2 * S, out);
    std::copy_n(t.box.data() + static_cast<std::size_t>(t.right[n]) * 2 * S, 2 * S, out + 2 * S);
  }
  std::vector<float>().swap(t.box);
  t.id = ids;
  t.data.resize(ids.size() * S);
  for (std::size_t i = 0; i < ids.size(); ++i) std::copy_n(x(ids[i]), S, t.data.data() + i * S);
}

void MatchIndex::padded(std::span<const float> query, float* out) const {
  SEGUE_ASSERT(query.size() == static_cast<std::size_t>(values_), "MatchIndex: a query has values() floats");
  std::fill_n(out, stride_, 0.0f);
  std::copy(query.begin(), query.end(), out);
}

namespace {
// The query padded, on the stack for the usual sizes (at most 256 values, match/schema.h).
struct Padded {
  alignas(64) float q[256];
};
}  // namespace

float MatchIndex::cost(int row, std::span<const float> query) const {
  Padded p;
  padded(query, p.q);
  return kernels().cost(data_.data() + static_cast<std::size_t>(row) * static_cast<std::size_t>(stride_), p.q, stride_);
}

MatchIndex::Match MatchIndex::search(std::span<const float> query, float bias, int skip_first, int skip_last, Match incumbent, Stats* stats) const {
  Padded p;
  padded(query, p.q);
  Args A{tree_.data.data(),
         tree_.id.data(),
         stride_,
         static_cast<int>(tree_.id.size()),
         p.q,
         tree_.pairs.data(),
         tree_.pair_at.data(),
         tree_.right.data(),
         tree_.first.data(),
         tree_.count.data(),
         allowed_.data(),
         bias,
         skip_first,
         skip_last};
  Stats local;
  const Match m = kernels().search(A, incumbent, stats ? *stats : local);
  return m;
}

MatchIndex::Match MatchIndex::brute_force(std::span<const float> query, float bias, int skip_first, int skip_last, Match incumbent) const {
  Padded p;
  padded(query, p.q);
  Args A{data_.data(), nullptr, stride_, rows_, p.q, nullptr, nullptr, nullptr, nullptr, nullptr, allowed_.data(), bias, skip_first, skip_last};
  return kernels().brute(A, incumbent);
}

std::vector<MatchIndex::Match> MatchIndex::best(std::span<const float> query, int k) const {
  Padded p;
  padded(query, p.q);
  // The k best so far, kept sorted (k is a handful: the viewer asks for 5 every frame).
  const auto before = [](const Match& a, const Match& b) { return a.cost < b.cost || (a.cost == b.cost && a.row < b.row); };
  std::vector<Match> top;
  const std::size_t K = static_cast<std::size_t>(std::max(0, k));
  if (K == 0) return top;
  for (int r = 0; r < rows_; ++r) {
    if (!allowed_[r]) continue;
    const Match m{r, kernels().cost(data_.data() + static_cast<std::size_t>(r) * static_cast<std::size_t>(stride_), p.q, stride_)};
    if (top.size() == K && !before(m, top.back())) continue;
    top.insert(std::upper_bound(top.begin(), top.end(), m, before), m);
    if (top.size() > K) top.pop_back();
  }
  return top;
}

}  // namespace segue
