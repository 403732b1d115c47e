#include "segue/graph/distance.h"

#include <algorithm>
#include <cmath>

namespace segue {

double frame_distance_reference(const FrameFeatures& f, int i, int j) {
  const auto J = static_cast<std::size_t>(f.num_joints);
  const auto ui = static_cast<std::size_t>(i), uj = static_cast<std::size_t>(j);
  const double dh = f.height[ui] - f.height[uj];
  double pose = f.weights.height * dh * dh;
  double vel = length_sq(f.root_velocity[ui] - f.root_velocity[uj]);
  for (std::size_t k = 0; k < J; ++k) {
    const double c = std::min(1.0, std::fabs(quat_dot(f.rotation[ui * J + k], f.rotation[uj * J + k])));
    const double half = std::acos(c);  // |log(q_j^-1 q_i)|
    pose += f.weights.joint[k] * half * half;
    vel += f.weights.joint[k] * length_sq(f.angular_velocity[ui * J + k] - f.angular_velocity[uj * J + k]);
  }
  return pose + f.weights.nu * vel;
}

DistanceKernel::DistanceKernel(const FrameFeatures& f) : n_(f.num_frames), joints_(f.num_joints) {
  const auto J = static_cast<std::size_t>(joints_);
  const auto n = static_cast<std::size_t>(n_);
  stride_ = n + kLanes;  // padding: a partial last chunk of lanes reads zeros
  const std::size_t N = stride_;
  vdims_ = 3 + 3 * joints_;
  h_.resize(N);
  q_.resize(J * 4 * N);
  v_.resize(static_cast<std::size_t>(vdims_) * N);
  w_.resize(J);
  const double sh = std::sqrt(f.weights.height), snu = std::sqrt(f.weights.nu);
  for (std::size_t k = 0; k < J; ++k) w_[k] = static_cast<float>(f.weights.joint[k]);
  for (std::size_t i = 0; i < n; ++i) {
    h_[i] = static_cast<float>(sh * f.height[i]);
    for (std::size_t k = 0; k < J; ++k) {
      const Quat q = f.rotation[i * J + k];
      q_[(k * 4 + 0) * N + i] = static_cast<float>(q.w);
      q_[(k * 4 + 1) * N + i] = static_cast<float>(q.x);
      q_[(k * 4 + 2) * N + i] = static_cast<float>(q.y);
      q_[(k * 4 + 3) * N + i] = static_cast<float>(q.z);
      const double s = snu * std::sqrt(f.weights.joint[k]);
      for (int c = 0; c < 3; ++c) v_[(3 + k * 3 + static_cast<std::size_t>(c)) * N + i] = static_cast<float>(s * f.angular_velocity[i * J + k][c]);
    }
    for (int c = 0; c < 3; ++c) v_[static_cast<std::size_t>(c) * N + i] = static_cast<float>(snu * f.root_velocity[i][c]);
  }
}

namespace {
// 4 asin^2(sqrt(s)/2) / s on [0, 2] (Chebyshev fit, degree 8; float evaluation within 1e-7 relative).
inline float chord_poly(float s) {
  float p = 5.617693295e-06f;
  p = p * s - 2.524467631e-05f;
  p = p * s + 7.979400667e-05f;
  p = p * s - 3.126908793e-05f;
  p = p * s + 3.881559779e-04f;
  p = p * s + 1.754949016e-03f;
  p = p * s + 1.111801122e-02f;
  p = p * s + 8.333268284e-02f;
  p = p * s + 1.000000015e+00f;
  return p;
}
}  // namespace

// Register-blocked micro-kernel: R rows x kLanes columns accumulate in registers across all
// feature dimensions, so each column value loaded serves R rows (the plain row-by-row loop was
// bound by loads and stores of the output row). Arrays are padded by kLanes, so a partial last
// chunk may read past the end.
template <int R>
__attribute__((always_inline)) inline void micro(const float* h, const float* q, const float* v, const float* w, std::size_t N, int joints, int vdims, int i,
                                                 int j, int lanes, float* const* out_rows) {
  constexpr int L = DistanceKernel::kLanes;
  float acc[R][L];
  for (int r = 0; r < R; ++r) {
    const float a = h[i + r];
    for (int l = 0; l < L; ++l) {
      const float d = a - h[j + l];
      acc[r][l] = d * d;
    }
  }
  for (int k = 0; k < joints; ++k) {
    const float wk = w[k];
    if (wk == 0.0f) continue;
    const float* b0 = q + static_cast<std::size_t>(k) * 4 * N;
    const float* b1 = b0 + N;
    const float* b2 = b1 + N;
    const float* b3 = b2 + N;
    for (int r = 0; r < R; ++r) {
      const float a0 = b0[i + r], a1 = b1[i + r], a2 = b2[i + r], a3 = b3[i + r];
      for (int l = 0; l < L; ++l) {
        const float d0 = a0 - b0[j + l], d1 = a1 - b1[j + l], d2 = a2 - b2[j + l], d3 = a3 - b3[j + l];
        float sq = d0 * d0 + d1 * d1 + d2 * d2 + d3 * d3;
        sq = std::min(sq, 4.0f - sq);  // |a - b|^2 or |a + b|^2: q and -q are one rotation
        acc[r][l] += wk * sq * chord_poly(sq);
      }
    }
  }
  for (int d = 0; d < vdims; ++d) {
    const float* b = v + static_cast<std::size_t>(d) * N;
    for (int r = 0; r < R; ++r) {
      const float a = b[i + r];
      for (int l = 0; l < L; ++l) {
        const float t = a - b[j + l];
        acc[r][l] += t * t;
      }
    }
  }
  for (int r = 0; r < R; ++r)
    for (int l = 0; l < lanes; ++l) out_rows[r][l] = acc[r][l];
}

// With GCC: compiled for AVX2+FMA and for the baseline, the loader picks one at run time. (Clang 14
// does not emit target_clones of member functions; its builds, the fuzzers, use the baseline.)
#if defined(__GNUC__) && !defined(__clang__)
#define SEGUE_KERNEL_CLONES __attribute__((target_clones("arch=haswell", "default")))
#else
#define SEGUE_KERNEL_CLONES
#endif
SEGUE_KERNEL_CLONES void DistanceKernel::block(int i0, int i1, int j0, int j1, std::span<float> out) const {
  const int w = j1 - j0;
  SEGUE_ASSERT(0 <= i0 && i0 <= i1 && i1 <= n_ && 0 <= j0 && j0 <= j1 && j1 <= n_, "DistanceKernel::block: range out of bounds");
  SEGUE_ASSERT(out.size() >= static_cast<std::size_t>(i1 - i0) * static_cast<std::size_t>(w), "DistanceKernel::block: output too small");
  const std::size_t N = stride_;
  for (int i = i0; i < i1; i += 4) {
    const int rows = std::min(4, i1 - i);
    for (int j = j0; j < j1; j += kLanes) {
      const int lanes = std::min(kLanes, j1 - j);
      float* rp[4];
      for (int r = 0; r < rows; ++r) rp[r] = out.data() + static_cast<std::size_t>(i - i0 + r) * static_cast<std::size_t>(w) + static_cast<std::size_t>(j - j0);
      switch (rows) {
        case 4: micro<4>(h_.data(), q_.data(), v_.data(), w_.data(), N, joints_, vdims_, i, j, lanes, rp); break;
        case 3: micro<3>(h_.data(), q_.data(), v_.data(), w_.data(), N, joints_, vdims_, i, j, lanes, rp); break;
        case 2: micro<2>(h_.data(), q_.data(), v_.data(), w_.data(), N, joints_, vdims_, i, j, lanes, rp); break;
        default: micro<1>(h_.data(), q_.data(), v_.data(), w_.data(), N, joints_, vdims_, i, j, lanes, rp); break;
      }
    }
  }
}

}  // namespace segue
