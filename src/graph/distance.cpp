#include "segue/graph/distance.h"

#include <algorithm>
#include <cmath>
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

DistanceKernel::DistanceKernel(const FrameFeatures& f) : n_(f.num_frames) {
  const auto J = static_cast<std::size_t>(f.num_joints);
  std::vector<std::size_t> active;
  for (std::size_t k = 0; k < J; ++k)
    if (f.weights.joint[k] > 0) active.push_back(k);
  joints_ = static_cast<int>(active.size());
  dims_ = 1 + 4 * joints_ + 3 + 3 * joints_;
  tiles_ = (n_ + kLanes - 1) / kLanes;
  const auto D = static_cast<std::size_t>(dims_);
  // One spare tile and row of zeros: loops may read a full tile past the last frame.
  packed_.assign((static_cast<std::size_t>(tiles_) + 1) * D * kLanes, 0.0f);
  rows_.assign((static_cast<std::size_t>(n_) + kLanes) * D, 0.0f);
  for (std::size_t a = 0; a < active.size(); ++a) w_.push_back(static_cast<float>(f.weights.joint[active[a]]));
  const double u = f.weights.length_unit;
  const double sh = std::sqrt(f.weights.height) * u, snu = std::sqrt(f.weights.nu);
  // The height enters as (a - b)^2 only: it is stored relative to the first frame's, so float
  // rounding is relative to the data's spread, not to its magnitude (heights of 100 cm rounded to
  // float are off by 4e-6: 1e-5 of a distance between close frames). The reference is the first
  // frame's, not a mean, so that adding clips leaves every stored value, and distance, as it was.
  const double h0 = n_ > 0 ? f.height[0] : 0.0;
  std::vector<float> v(D);
  for (std::size_t i = 0; i < static_cast<std::size_t>(n_); ++i) {
    std::size_t d = 0;
    v[d++] = static_cast<float>(sh * (f.height[i] - h0));
    for (std::size_t k : active) {
      const Quat q = f.rotation[i * J + k];
      v[d++] = static_cast<float>(q.w);
      v[d++] = static_cast<float>(q.x);
      v[d++] = static_cast<float>(q.y);
      v[d++] = static_cast<float>(q.z);
    }
    for (int c = 0; c < 3; ++c) v[d++] = static_cast<float>(snu * u * f.root_velocity[i][c]);
    for (std::size_t k : active) {
      const double s = snu * std::sqrt(f.weights.joint[k]);
      for (int c = 0; c < 3; ++c) v[d++] = static_cast<float>(s * f.angular_velocity[i * J + k][c]);
    }
    const std::size_t tile = i / kLanes, lane = i % kLanes;
    for (d = 0; d < D; ++d) {
      packed_[(tile * D + d) * kLanes + lane] = v[d];
      rows_[i * D + d] = v[d];
    }
  }
}

namespace {
// The vector type never crosses a call boundary (everything below is inlined into one caller per
// target), so GCC's note that its ABI depends on the target does not apply.
#pragma GCC diagnostic ignored "-Wpsabi"
// GCC vector extension: one AVX-512 register, two AVX2 ones, four SSE ones.
typedef float v16 __attribute__((vector_size(64)));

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

struct KernelData {
  const float* packed;
  const float* rows;
  const float* w;
  int dims, joints;
};

// R rows x 16 columns accumulate in registers across every feature dimension: each column value
// loaded serves R rows and each row value (a broadcast) 16 columns.
template <int R>
__attribute__((always_inline)) inline void micro(const KernelData& k, int i, int tile, float* out, std::size_t ld) {
  const float* col = k.packed + static_cast<std::size_t>(tile) * static_cast<std::size_t>(k.dims) * 16;
  const float* row[R];
  for (int r = 0; r < R; ++r) row[r] = k.rows + static_cast<std::size_t>(i + r) * static_cast<std::size_t>(k.dims);
  v16 acc[R];
  {
    v16 c;
    std::memcpy(&c, col, sizeof c);
    for (int r = 0; r < R; ++r) {
      const v16 d = row[r][0] - c;
      acc[r] = d * d;
    }
  }
  for (int j = 0; j < k.joints; ++j) {
    const int o = 1 + 4 * j;
    v16 c0, c1, c2, c3;
    std::memcpy(&c0, col + (o + 0) * 16, sizeof c0);
    std::memcpy(&c1, col + (o + 1) * 16, sizeof c1);
    std::memcpy(&c2, col + (o + 2) * 16, sizeof c2);
    std::memcpy(&c3, col + (o + 3) * 16, sizeof c3);
    const float wj = k.w[j];
    for (int r = 0; r < R; ++r) {
      const v16 d0 = row[r][o] - c0, d1 = row[r][o + 1] - c1, d2 = row[r][o + 2] - c2, d3 = row[r][o + 3] - c3;
      v16 s = d0 * d0 + d1 * d1 + d2 * d2 + d3 * d3;
      const v16 t = 4.0f - s;
      s = s < t ? s : t;  // |a - b|^2 or |a + b|^2: q and -q are one rotation
      acc[r] += (wj * s) * chord_poly(s);
    }
  }
  for (int d = 1 + 4 * k.joints; d < k.dims; ++d) {
    v16 c;
    std::memcpy(&c, col + d * 16, sizeof c);
    for (int r = 0; r < R; ++r) {
      const v16 t = row[r][d] - c;
      acc[r] += t * t;
    }
  }
  for (int r = 0; r < R; ++r) std::memcpy(out + static_cast<std::size_t>(r) * ld, &acc[r], sizeof acc[r]);
}

template <int R>
__attribute__((always_inline)) inline void run(const KernelData& k, int i0, int i1, int t0, int t1, float* out, std::size_t ld) {
  int i = i0;
  for (; i + R <= i1; i += R)
    for (int t = t0; t < t1; ++t) micro<R>(k, i, t, out + static_cast<std::size_t>(i - i0) * ld + static_cast<std::size_t>(t - t0) * 16, ld);
  for (; i < i1; ++i)
    for (int t = t0; t < t1; ++t) micro<1>(k, i, t, out + static_cast<std::size_t>(i - i0) * ld + static_cast<std::size_t>(t - t0) * 16, ld);
}

// Compiled three times, picked at run time: AVX-512 (32 registers: 8 rows), AVX2+FMA (16
// registers: 4 rows), and the baseline. GCC only (clang builds, the fuzzers, use the baseline).
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#define SEGUE_KERNEL_DISPATCH 1
__attribute__((target("arch=x86-64-v4"))) void run_v4(const KernelData& k, int i0, int i1, int t0, int t1, float* out, std::size_t ld) { run<8>(k, i0, i1, t0, t1, out, ld); }
__attribute__((target("arch=x86-64-v3"))) void run_v3(const KernelData& k, int i0, int i1, int t0, int t1, float* out, std::size_t ld) { run<4>(k, i0, i1, t0, t1, out, ld); }
#endif
void run_base(const KernelData& k, int i0, int i1, int t0, int t1, float* out, std::size_t ld) { run<4>(k, i0, i1, t0, t1, out, ld); }

using RunFn = void (*)(const KernelData&, int, int, int, int, float*, std::size_t);
RunFn pick() {
#ifdef SEGUE_KERNEL_DISPATCH
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512dq")) return run_v4;
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) return run_v3;
#endif
  return run_base;
}
const RunFn g_run = pick();
}  // namespace

void DistanceKernel::tiles(int i0, int i1, int t0, int t1, float* out, std::size_t ld) const {
  SEGUE_ASSERT(0 <= i0 && i0 <= i1 && i1 <= n_ && 0 <= t0 && t0 <= t1 && t1 <= tiles_, "DistanceKernel::tiles: range out of bounds");
  SEGUE_ASSERT(ld >= static_cast<std::size_t>(t1 - t0) * kLanes, "DistanceKernel::tiles: leading dimension too small");
  const KernelData k{packed_.data(), rows_.data(), w_.data(), dims_, joints_};
  g_run(k, i0, i1, t0, t1, out, ld);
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
    std::memcpy(out.data() + static_cast<std::size_t>(i - i0) * static_cast<std::size_t>(w), row.data() + (j0 - t0 * kLanes), static_cast<std::size_t>(w) * sizeof(float));
  }
}

}  // namespace segue
