#include "segue/match/search.h"

#include <algorithm>
#include <cstring>

#include "segue/base/assert.h"

namespace segue {

namespace {

typedef float v4 __attribute__((vector_size(16)));
typedef float v8 __attribute__((vector_size(32)));
typedef float v16 __attribute__((vector_size(64)));
template <int W> struct Vec;
template <> struct Vec<4> { using T = v4; };
template <> struct Vec<8> { using T = v8; };
template <> struct Vec<16> { using T = v16; };

// Squared distance of q to a row, and to a box (q clamped into [lo, hi] per value). Both add the
// same terms in the same order, so bound <= cost holds in floating point as well (each term of the
// bound is at most the row's: |clamp(q) - q| <= |x - q| for every x in the box, and rounding is
// monotone).
// Halves added pairwise (16 -> 8 -> 4 -> 2 -> 1): a fixed order, a few dependent adds instead of W.
template <int W>
__attribute__((always_inline)) inline float reduce(typename Vec<W>::T acc) {
  if constexpr (W == 4) {
    return (acc[0] + acc[2]) + (acc[1] + acc[3]);
  } else {
    using H = typename Vec<W / 2>::T;
    H a, b;
    std::memcpy(&a, &acc, sizeof(H));
    std::memcpy(&b, reinterpret_cast<const char*>(&acc) + sizeof(H), sizeof(H));
    return reduce<W / 2>(a + b);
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
  const float* data;   // rows in tree order, stride floats each
  const int* id;       // tree order -> row
  int stride, rows;
  const float* q;
  const float* box;    // nodes x (lo: stride, hi: stride), siblings adjacent
  const int* left;     // nodes: first child (the second is left + 1), or -1 for a leaf
  const int* first;    // nodes: first tree-order row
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

// Depth first, the nearer child first; a node is left when its bound says no row inside can win.
template <int W>
__attribute__((always_inline)) inline MatchIndex::Match search_impl(const Args& A, MatchIndex::Match best, MatchIndex::Stats& st) {
  const std::size_t S = static_cast<std::size_t>(A.stride);
  const int incumbent = best.row;
  if (A.rows == 0) return best;
  struct Item {
    float bound;
    int node;
  };
  Item stack[128];  // depth <= 64 (median splits of at most 2^31 rows), two per level
  int top = 0;
  const auto bound_of = [&](int n) {
    const float* b = A.box + static_cast<std::size_t>(n) * 2 * S;
    return box_cost<W>(b, b + S, A.q, A.stride) + A.bias;
  };
  stack[top++] = {bound_of(0), 0};
  st.boxes += 1;
  while (top > 0) {
    const Item it = stack[--top];
    if (!may_hold(it.bound, best, incumbent)) continue;
    const int l = A.left[it.node];
    if (l < 0) {
      const int r0 = A.first[it.node], r1 = r0 + A.count[it.node];
      st.rows += r1 - r0;
      for (int i = r0; i < r1; ++i) {
        const int row = A.id[i];
        if (row >= A.skip_first && row <= A.skip_last) continue;
        const float c = row_cost<W>(A.data + static_cast<std::size_t>(i) * S, A.q, A.stride) + A.bias;
        if (better(c, row, best, incumbent)) best = {row, c};
      }
      continue;
    }
    const float a = bound_of(l), b = bound_of(l + 1);
    st.boxes += 2;
    if (a <= b) {
      stack[top++] = {b, l + 1};
      stack[top++] = {a, l};
    } else {
      stack[top++] = {a, l};
      stack[top++] = {b, l + 1};
    }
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

#define SEGUE_MATCH_VARIANT(NAME, W, ATTR)                                                                                          \
  ATTR MatchIndex::Match search_##NAME(const Args& A, MatchIndex::Match best, MatchIndex::Stats& st) { return search_impl<W>(A, best, st); } \
  ATTR MatchIndex::Match brute_##NAME(const Args& A, MatchIndex::Match best) { return brute_impl<W>(A, best); } \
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
    if (allowed_[static_cast<std::size_t>(r)]) ids.push_back(r);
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
  // Nodes in the order made; children of a node are made together (left, left + 1).
  const auto add_node = [&](int first, int count) {
    const int n = static_cast<int>(t.first.size());
    t.first.push_back(first);
    t.count.push_back(count);
    t.left.push_back(-1);
    t.box.resize(t.box.size() + S, std::numeric_limits<float>::infinity());
    t.box.resize(t.box.size() + S, -std::numeric_limits<float>::infinity());
    float* lo = t.box.data() + static_cast<std::size_t>(n) * 2 * S;
    float* hi = lo + S;
    for (int i = first; i < first + count; ++i) {
      const float* v = x(ids[static_cast<std::size_t>(i)]);
      for (std::size_t j = 0; j < S; ++j) {
        lo[j] = std::min(lo[j], v[j]);
        hi[j] = std::max(hi[j], v[j]);
      }
    }
    return n;
  };
  add_node(0, static_cast<int>(ids.size()));
  for (std::size_t n = 0; n < t.first.size(); ++n) {  // breadth first: the vector grows as it goes
    const int first = t.first[n], count = t.count[n];
    if (count <= kLeaf) continue;
    std::size_t dim = 0;
    float widest = -1;
    for (std::size_t j = 0; j < S; ++j) {
      const float w = t.box[n * 2 * S + S + j] - t.box[n * 2 * S + j];
      if (w > widest) {
        widest = w;
        dim = j;
      }
    }
    if (!(widest > 0)) continue;  // every row the same: a leaf, however many
    const int half = count / 2;
    auto b = ids.begin() + first;
    std::nth_element(b, b + half, b + count, [&](int p, int q) { return x(p)[dim] < x(q)[dim] || (x(p)[dim] == x(q)[dim] && p < q); });
    const int l = add_node(first, half);
    add_node(first + half, count - half);
    t.left[n] = l;
  }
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
  Args A{tree_.data.data(), tree_.id.data(), stride_, static_cast<int>(tree_.id.size()), p.q, tree_.box.data(), tree_.left.data(), tree_.first.data(),
         tree_.count.data(), allowed_.data(), bias, skip_first, skip_last};
  Stats local;
  const Match m = kernels().search(A, incumbent, stats ? *stats : local);
  return m;
}

MatchIndex::Match MatchIndex::brute_force(std::span<const float> query, float bias, int skip_first, int skip_last, Match incumbent) const {
  Padded p;
  padded(query, p.q);
  Args A{data_.data(), nullptr, stride_, rows_, p.q, nullptr, nullptr, nullptr, nullptr, allowed_.data(), bias, skip_first, skip_last};
  return kernels().brute(A, incumbent);
}

std::vector<MatchIndex::Match> MatchIndex::best(std::span<const float> query, int k) const {
  Padded p;
  padded(query, p.q);
  std::vector<Match> all;
  for (int r = 0; r < rows_; ++r)
    if (allowed_[static_cast<std::size_t>(r)]) all.push_back({r, kernels().cost(data_.data() + static_cast<std::size_t>(r) * static_cast<std::size_t>(stride_), p.q, stride_)});
  const std::size_t n = std::min(all.size(), static_cast<std::size_t>(std::max(0, k)));
  std::partial_sort(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(n), all.end(), [](const Match& a, const Match& b) { return a.cost < b.cost || (a.cost == b.cost && a.row < b.row); });
  all.resize(n);
  return all;
}

}  // namespace segue
