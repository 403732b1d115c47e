#include "segue/graph/distance.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

namespace segue {

double frame_distance_reference(const FrameFeatures& f, int i, int j) {
  const auto J = static_cast<std::size_t>(f.num_joints);
  const auto ui = static_cast<std::size_t>(i), uj = static_cast<std::size_t>(j);
  const double dh = f.height[ui] - f.height[uj];
  const double u = f.weights.length_unit;
  double pose = f.weights.height * u * u * dh * dh;
  double vel = u * u * length_sq(f.root_velocity[ui] - f.root_velocity[uj]);
  for (std::size_t k = 0; k < J; ++k) {
    const double c = std::min(1.0, std::fabs(quat_dot(f.rotation[ui * J + k], f.rotation[uj * J + k])));
    const double half = std::acos(c);  // |log(q_j^-1 q_i)|
    pose += f.weights.joint[k] * half * half;
    vel += f.weights.joint[k] * length_sq(f.angular_velocity[ui * J + k] - f.angular_velocity[uj * J + k]);
  }
  return pose + f.weights.nu * vel;
}

// Long: one pass lays out every frame's feature vector in the kernel's blocked order (weights,
// per-stage scales, padding); its steps share the layout's indices, so it stays one function.
DistanceKernel::DistanceKernel(const FrameFeatures& f) : n_(f.num_frames) {
  const auto J = static_cast<std::size_t>(f.num_joints);
  std::vector<std::size_t> active;
  for (std::size_t k = 0; k < J; ++k)
    if (f.weights.joint[k] > 0) active.push_back(k);
  const int joints = static_cast<int>(active.size());
  dims_ = 1 + 4 * joints + 3 + 3 * joints;
  tiles_ = (n_ + kLanes - 1) / kLanes;
  const auto D = static_cast<std::size_t>(dims_);
  const double u = f.weights.length_unit;
  const double sh = std::sqrt(f.weights.height) * u, snu = std::sqrt(f.weights.nu);
  // Units in the formula's order (height, rotations, root velocity, angular velocities), with
  // their dimensions in that order in `values` below.
  std::vector<Unit> canonical;
  canonical.push_back({0, 1, 0});
  for (int a = 0; a < joints; ++a) canonical.push_back({1 + 4 * a, 4, static_cast<float>(f.weights.joint[active[a]])});
  canonical.push_back({1 + 4 * joints, 3, 0});
  for (int a = 0; a < joints; ++a) canonical.push_back({4 + 4 * joints + 3 * a, 3, 0});
  // The height enters as (a - b)^2 only: it is stored relative to the first frame's, so float
  // rounding is relative to the data's spread, not to its magnitude (heights of 100 cm rounded to
  // float are off by 4e-6: 1e-5 of a distance between close frames). The reference is the first
  // frame's, not a mean, so that adding clips leaves every stored value, and distance, as it was.
  const double h0 = n_ > 0 ? f.height[0] : 0.0;
  // Frame i's values in the formula's order (computed twice for the sampled frames rather than
  // held for all: a copy of every frame's values would add ~630 bytes a frame to a build's peak).
  const auto values = [&](std::size_t i, float* o) {
    std::size_t d = 0;
    o[d++] = static_cast<float>(sh * (f.height[i] - h0));
    for (std::size_t k : active) {
      const Quat q = f.rotation[i * J + k];
      o[d++] = static_cast<float>(q.w);
      o[d++] = static_cast<float>(q.x);
      o[d++] = static_cast<float>(q.y);
      o[d++] = static_cast<float>(q.z);
    }
    for (int c = 0; c < 3; ++c) o[d++] = static_cast<float>(snu * u * f.root_velocity[i][c]);
    for (std::size_t k : active) {
      const double s = snu * std::sqrt(f.weights.joint[k]);
      for (int c = 0; c < 3; ++c) o[d++] = static_cast<float>(s * f.angular_velocity[i * J + k][c]);
    }
  };
  // Summation order: heaviest term per unit of cost first, measured on 4,096 pairs of the first
  // clip's frames (a fixed sequence). Only the first clip decides, so clips added later change no
  // distance's bits: `add` equals a build of every clip. (Limbs come first on every humanoid
  // capture measured: lower legs, forearms, feet; spine, neck and collars last.) Cost per 16
  // pairs: ~18 operations a rotation, 2 a dimension.
  const auto cost = [](const Unit& un) { return un.kind == 4 ? 18.0 : 2.0 * un.kind; };
  std::vector<double> mean(canonical.size(), 0.0);
  if (const int m = std::min(f.clip_start.size() > 1 ? f.clip_start[1] : n_, 8192); m > 1) {
    std::vector<float> v(static_cast<std::size_t>(m) * D);
    for (int i = 0; i < m; ++i) values(static_cast<std::size_t>(i), v.data() + static_cast<std::size_t>(i) * D);
    std::uint32_t seed = 12345;
    const auto next = [&] {
      seed = seed * 1664525u + 1013904223u;
      return static_cast<int>((seed >> 8) % static_cast<std::uint32_t>(m));
    };
    for (int t = 0; t < 4096; ++t) {
      const float* a = v.data() + static_cast<std::size_t>(next()) * D;
      const float* b = v.data() + static_cast<std::size_t>(next()) * D;
      for (std::size_t q = 0; q < canonical.size(); ++q) {
        const Unit& un = canonical[q];
        double s = 0;
        for (int d = 0; d < un.kind; ++d) {
          const double x = static_cast<double>(a[un.offset + d]) - static_cast<double>(b[un.offset + d]);
          s += x * x;
        }
        if (un.kind == 4) {
          s = std::min(s, 4.0 - s);
          const double h = std::asin(std::min(1.0, std::sqrt(std::max(0.0, s)) / 2));
          s = static_cast<double>(un.w) * 4 * h * h;
        }
        mean[q] += s;
      }
    }
  }
  std::vector<std::size_t> order(canonical.size());
  for (std::size_t q = 0; q < order.size(); ++q) order[q] = q;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) { return mean[x] / cost(canonical[x]) > mean[y] / cost(canonical[y]); });
  // Packed in summation order: unit q's dimensions at its new offset.
  std::vector<std::size_t> from;  // packed dimension -> dimension of v
  for (std::size_t q : order) {
    Unit un = canonical[q];
    const int at = static_cast<int>(from.size());
    for (int d = 0; d < un.kind; ++d) from.push_back(static_cast<std::size_t>(un.offset + d));
    un.offset = at;
    units_.push_back(un);
  }
  double total = 0;
  for (const Unit& un : units_) total += cost(un);
  // Checkpoints after these shares of the work: where a tile far from every threshold has
  // usually shown it (earlier checks stopped too few pairs to pay for themselves: docs/design_figures.md).
  const double at[kStages] = {0.17, 0.26, 0.4, 0.6};
  double sum = 0;
  int s = 0;
  for (std::size_t q = 0; q < units_.size() && s < kStages; ++q) {
    sum += cost(units_[q]);
    while (s < kStages && sum >= at[s] * total) {
      checkpoints_.push_back(static_cast<int>(q) + 1);
      stage_cost_.push_back(sum / total);
      ++s;
    }
  }
  while (static_cast<int>(checkpoints_.size()) < kStages) {
    checkpoints_.push_back(static_cast<int>(units_.size()));
    stage_cost_.push_back(1.0);
  }
  // One spare tile and row of zeros: loops may read a full tile past the last frame.
  packed_.assign((static_cast<std::size_t>(tiles_) + 1) * D * kLanes, 0.0f);
  rows_.assign((static_cast<std::size_t>(n_) + kLanes) * D, 0.0f);
  std::vector<float> v(D);
  for (std::size_t i = 0; i < static_cast<std::size_t>(n_); ++i) {
    values(i, v.data());
    const std::size_t tile = i / kLanes, lane = i % kLanes;
    for (std::size_t d = 0; d < D; ++d) {
      const float x = v[from[d]];
      packed_[(tile * D + d) * kLanes + lane] = x;
      rows_[i * D + d] = x;
    }
  }
}

double DistanceKernel::stage_cost(int s) const { return s >= kStages ? 1.0 : stage_cost_[s]; }

namespace {
// The vector type never crosses a call boundary (everything below is inlined into one caller per
// target), so GCC's note that its ABI depends on the target does not apply.
#pragma GCC diagnostic ignored "-Wpsabi"
// GCC vector extension: one AVX-512 register, two AVX2 ones, four SSE ones.
typedef float v16 __attribute__((vector_size(64)));
typedef int v16i __attribute__((vector_size(64)));

// 4 asin^2(sqrt(s)/2) / s on [0, 2]: Chebyshev interpolant of degree 6 in s, relative error 4e-7
// in float evaluation (the exact |log|^2 is then s * chord_poly(s)).
__attribute__((always_inline)) inline v16 chord_poly(v16 s) {
  v16 p = 7.0204332587e-05f - 0.0f * s;
  p = p * s - 1.5486821940e-04f;
  p = p * s + 6.5475632437e-04f;
  p = p * s + 1.5302082757e-03f;
  p = p * s + 1.1200242676e-02f;
  p = p * s + 8.3321936429e-02f;
  p = p * s + 1.0000002384e+00f;
  return p;
}

// True when every lane of m is positive: a tree of shuffles and minimums (a vector compare into
// a mask was scalarized lane by lane, and doubled the bounded kernel's time).
#if defined(__clang__)  // the fuzzers' compiler names the shuffle differently
#define SEGUE_SHUFFLE(v, ...) __builtin_shufflevector(v, v, __VA_ARGS__)
#else
#define SEGUE_SHUFFLE(v, ...) __builtin_shuffle(v, v16i{__VA_ARGS__})
#endif
__attribute__((always_inline)) inline bool all_positive(v16 m) {
  v16 t = SEGUE_SHUFFLE(m, 8, 9, 10, 11, 12, 13, 14, 15, 0, 1, 2, 3, 4, 5, 6, 7);
  m = m < t ? m : t;
  t = SEGUE_SHUFFLE(m, 4, 5, 6, 7, 0, 1, 2, 3, 12, 13, 14, 15, 8, 9, 10, 11);
  m = m < t ? m : t;
  t = SEGUE_SHUFFLE(m, 2, 3, 0, 1, 6, 7, 4, 5, 10, 11, 8, 9, 14, 15, 12, 13);
  m = m < t ? m : t;
  t = SEGUE_SHUFFLE(m, 1, 0, 3, 2, 5, 4, 7, 6, 9, 8, 11, 10, 13, 12, 15, 14);
  m = m < t ? m : t;
  return m[0] > 0.0f;
}
#undef SEGUE_SHUFFLE

struct KernelData {
  const float* packed;
  const float* rows;
  const DistanceKernel::Unit* units;
  const int* checkpoints;
  int dims, num_units;
};

// R rows x 16 columns accumulate in registers across every unit, in summation order: each column
// value loaded serves R rows and each row value (a broadcast) 16 columns. Bounded: after each
// checkpoint, stop when every lane exceeds its threshold (the sum only grows). Returns the
// checkpoint stopped at, or kStages when complete.
template <int R, bool Bounded>
__attribute__((always_inline)) inline int eval(const KernelData& k, int i, int tile, const float* thr, std::size_t thr_ld, float* out, std::size_t ld) {
  const float* col = k.packed + static_cast<std::size_t>(tile) * static_cast<std::size_t>(k.dims) * 16;
  const float* row[R];
  for (int r = 0; r < R; ++r) row[r] = k.rows + static_cast<std::size_t>(i + r) * static_cast<std::size_t>(k.dims);
  v16 acc[R];
  for (int r = 0; r < R; ++r) acc[r] = v16{};
  int stage = 0, next = Bounded ? k.checkpoints[0] : -1;
  for (int u = 0; u < k.num_units; ++u) {
    const DistanceKernel::Unit& un = k.units[u];
    const int o = un.offset;
    if (un.kind == 4) {
      v16 c0, c1, c2, c3;
      std::memcpy(&c0, col + (o + 0) * 16, sizeof c0);
      std::memcpy(&c1, col + (o + 1) * 16, sizeof c1);
      std::memcpy(&c2, col + (o + 2) * 16, sizeof c2);
      std::memcpy(&c3, col + (o + 3) * 16, sizeof c3);
      const float wj = un.w;
      for (int r = 0; r < R; ++r) {
        const v16 d0 = row[r][o] - c0, d1 = row[r][o + 1] - c1, d2 = row[r][o + 2] - c2, d3 = row[r][o + 3] - c3;
        v16 sq = d0 * d0 + d1 * d1 + d2 * d2 + d3 * d3;
        const v16 t = 4.0f - sq;
        sq = sq < t ? sq : t;  // |a - b|^2 or |a + b|^2: q and -q are one rotation
        acc[r] += (wj * sq) * chord_poly(sq);
      }
    } else {
      for (int d = o; d < o + un.kind; ++d) {
        v16 c;
        std::memcpy(&c, col + d * 16, sizeof c);
        for (int r = 0; r < R; ++r) {
          const v16 t = row[r][d] - c;
          acc[r] += t * t;
        }
      }
    }
    if constexpr (Bounded) {
      if (u + 1 == next) {
        // acc > thr in every lane: the smallest acc - thr is positive (a float difference is 0
        // only when the two are equal, and -inf when thr is +inf).
        v16 th;
        std::memcpy(&th, thr, sizeof th);
        v16 m = acc[0] - th;
        for (int r = 1; r < R; ++r) {
          std::memcpy(&th, thr + static_cast<std::size_t>(r) * thr_ld, sizeof th);
          const v16 d = acc[r] - th;
          m = m < d ? m : d;
        }
        if (all_positive(m)) {
          const v16 inf = v16{} + __builtin_inff();
          for (int r = 0; r < R; ++r) std::memcpy(out + static_cast<std::size_t>(r) * ld, &inf, sizeof inf);
          return stage;
        }
        ++stage;
        next = stage < DistanceKernel::kStages ? k.checkpoints[stage] : -1;
      }
    }
  }
  for (int r = 0; r < R; ++r) std::memcpy(out + static_cast<std::size_t>(r) * ld, &acc[r], sizeof acc[r]);
  return DistanceKernel::kStages;
}

// Rows in groups of R (kRowsBounded for both entry points: a value's bits must not depend on
// which one computed it), the rest one at a time.
template <int R, bool Bounded>
__attribute__((always_inline)) inline void run(const KernelData& k, int i0, int i1, int t0, int t1, const float* thr, std::size_t thr_ld, float* out,
                                               std::size_t ld, long long* stopped) {
  int i = i0;
  for (; i + R <= i1; i += R)
    for (int t = t0; t < t1; ++t) {
      const std::size_t at = static_cast<std::size_t>(i - i0) * ld + static_cast<std::size_t>(t - t0) * 16;
      const int s = eval<R, Bounded>(k, i, t, Bounded ? thr + static_cast<std::size_t>(i - i0) * thr_ld + static_cast<std::size_t>(t - t0) * 16 : nullptr,
                                     thr_ld, out + at, ld);
      if constexpr (Bounded) stopped[s] += R * 16;
    }
  for (; i < i1; ++i)
    for (int t = t0; t < t1; ++t) {
      const std::size_t at = static_cast<std::size_t>(i - i0) * ld + static_cast<std::size_t>(t - t0) * 16;
      const int s = eval<1, Bounded>(k, i, t, Bounded ? thr + static_cast<std::size_t>(i - i0) * thr_ld + static_cast<std::size_t>(t - t0) * 16 : nullptr,
                                     thr_ld, out + at, ld);
      if constexpr (Bounded) stopped[s] += 16;
    }
}

constexpr int kRows = DistanceKernel::kRowsBounded;

// Compiled three times, picked at run time: AVX-512, AVX2+FMA, and the baseline. GCC only (clang
// builds, the fuzzers, use the baseline).
// Each variant its own function: sharing one function, the two loops' register allocation
// interfered (the bounded one ran at half speed).
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#define SEGUE_KERNEL_DISPATCH 1
#define SEGUE_KERNEL_VARIANT(name, isa, bounded)                                                                                                          \
  __attribute__((target(isa), noinline)) void name(const KernelData& k, int i0, int i1, int t0, int t1, const float* thr, std::size_t thr_ld, float* out, \
                                                   std::size_t ld, long long* st) {                                                                       \
    run<kRows, bounded>(k, i0, i1, t0, t1, thr, thr_ld, out, ld, st);                                                                                     \
  }
SEGUE_KERNEL_VARIANT(run_v4, "arch=x86-64-v4", false)
SEGUE_KERNEL_VARIANT(run_v4_bounded, "arch=x86-64-v4", true)
SEGUE_KERNEL_VARIANT(run_v3, "arch=x86-64-v3", false)
SEGUE_KERNEL_VARIANT(run_v3_bounded, "arch=x86-64-v3", true)
#undef SEGUE_KERNEL_VARIANT
#endif
__attribute__((noinline)) void run_base(const KernelData& k, int i0, int i1, int t0, int t1, const float* thr, std::size_t thr_ld, float* out, std::size_t ld,
                                        long long* st) {
  run<kRows, false>(k, i0, i1, t0, t1, thr, thr_ld, out, ld, st);
}
__attribute__((noinline)) void run_base_bounded(const KernelData& k, int i0, int i1, int t0, int t1, const float* thr, std::size_t thr_ld, float* out,
                                                std::size_t ld, long long* st) {
  run<kRows, true>(k, i0, i1, t0, t1, thr, thr_ld, out, ld, st);
}

using RunFn = void (*)(const KernelData&, int, int, int, int, const float*, std::size_t, float*, std::size_t, long long*);
struct RunFns {
  RunFn full, bounded;
};
RunFns pick() {
#ifdef SEGUE_KERNEL_DISPATCH
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512dq"))
    return {run_v4, run_v4_bounded};
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) return {run_v3, run_v3_bounded};
#endif
  return {run_base, run_base_bounded};
}
const RunFns g_run = pick();
}  // namespace

void DistanceKernel::tiles(int i0, int i1, int t0, int t1, float* out, std::size_t ld) const {
  SEGUE_ASSERT(0 <= i0 && i0 <= i1 && i1 <= n_ && 0 <= t0 && t0 <= t1 && t1 <= tiles_, "DistanceKernel::tiles: range out of bounds");
  SEGUE_ASSERT(ld >= static_cast<std::size_t>(t1 - t0) * kLanes, "DistanceKernel::tiles: leading dimension too small");
  const KernelData k{packed_.data(), rows_.data(), units_.data(), checkpoints_.data(), dims_, static_cast<int>(units_.size())};
  g_run.full(k, i0, i1, t0, t1, nullptr, 0, out, ld, nullptr);
}

void DistanceKernel::tiles_bounded(int i0, int i1, int t0, int t1, const float* thr, std::size_t thr_ld, float* out, std::size_t ld, long long* stopped) const {
  SEGUE_ASSERT(0 <= i0 && i0 <= i1 && i1 <= n_ && 0 <= t0 && t0 <= t1 && t1 <= tiles_, "DistanceKernel::tiles_bounded: range out of bounds");
  SEGUE_ASSERT(ld >= static_cast<std::size_t>(t1 - t0) * kLanes && thr_ld >= static_cast<std::size_t>(t1 - t0) * kLanes,
               "DistanceKernel::tiles_bounded: leading dimension too small");
  SEGUE_ASSERT(thr && stopped, "DistanceKernel::tiles_bounded: thresholds and counters required");
  const KernelData k{packed_.data(), rows_.data(), units_.data(), checkpoints_.data(), dims_, static_cast<int>(units_.size())};
  g_run.bounded(k, i0, i1, t0, t1, thr, thr_ld, out, ld, stopped);
}

void DistanceKernel::block(int i0, int i1, int j0, int j1, std::span<float> out) const {
  const int w = j1 - j0;
  SEGUE_ASSERT(0 <= i0 && i0 <= i1 && i1 <= n_ && 0 <= j0 && j0 <= j1 && j1 <= n_, "DistanceKernel::block: range out of bounds");
  SEGUE_ASSERT(out.size() >= static_cast<std::size_t>(i1 - i0) * static_cast<std::size_t>(w), "DistanceKernel::block: output too small");
  if (w == 0) return;
  const int t0 = j0 / kLanes, t1 = (j1 + kLanes - 1) / kLanes;
  const std::size_t ld = static_cast<std::size_t>(t1 - t0) * kLanes;
  std::vector<float> row(ld);
  for (int i = i0; i < i1; ++i) {
    tiles(i, i + 1, t0, t1, row.data(), ld);
    std::memcpy(out.data() + static_cast<std::size_t>(i - i0) * static_cast<std::size_t>(w), row.data() + (j0 - t0 * kLanes),
                static_cast<std::size_t>(w) * sizeof(float));
  }
}

}  // namespace segue
