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
  const auto N = static_cast<std::size_t>(n_), J = static_cast<std::size_t>(joints_);
  vdims_ = 3 + 3 * joints_;
  h_.resize(N);
  q_.resize(J * 4 * N);
  v_.resize(static_cast<std::size_t>(vdims_) * N);
  w_.resize(J);
  const double sh = std::sqrt(f.weights.height), snu = std::sqrt(f.weights.nu);
  for (std::size_t k = 0; k < J; ++k) w_[k] = static_cast<float>(f.weights.joint[k]);
  for (std::size_t i = 0; i < N; ++i) {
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

// Compiled for AVX2+FMA and for the baseline; the loader picks one at run time.
__attribute__((target_clones("arch=haswell", "default"))) void DistanceKernel::block(int i0, int i1, int j0, int j1, std::span<float> out) const {
  const int w = j1 - j0;
  SEGUE_ASSERT(out.size() >= static_cast<std::size_t>(i1 - i0) * static_cast<std::size_t>(w), "DistanceKernel::block: output too small");
  const auto N = static_cast<std::size_t>(n_);
  for (int i = i0; i < i1; ++i) {
    float* __restrict o = out.data() + static_cast<std::size_t>(i - i0) * static_cast<std::size_t>(w);
    const float hi = h_[static_cast<std::size_t>(i)];
    const float* __restrict hj = h_.data() + j0;
    for (int j = 0; j < w; ++j) {
      const float d = hi - hj[j];
      o[j] = d * d;
    }
    for (int k = 0; k < joints_; ++k) {
      const std::size_t base = static_cast<std::size_t>(k) * 4 * N;
      const float a0 = q_[base + static_cast<std::size_t>(i)], a1 = q_[base + N + static_cast<std::size_t>(i)];
      const float a2 = q_[base + 2 * N + static_cast<std::size_t>(i)], a3 = q_[base + 3 * N + static_cast<std::size_t>(i)];
      const float* __restrict b0 = q_.data() + base + j0;
      const float* __restrict b1 = b0 + N;
      const float* __restrict b2 = b1 + N;
      const float* __restrict b3 = b2 + N;
      const float wk = w_[static_cast<std::size_t>(k)];
      if (wk == 0.0f) continue;
      for (int j = 0; j < w; ++j) {
        const float d0 = a0 - b0[j], d1 = a1 - b1[j], d2 = a2 - b2[j], d3 = a3 - b3[j];
        float s = d0 * d0 + d1 * d1 + d2 * d2 + d3 * d3;
        s = std::min(s, 4.0f - s);  // |a - b|^2 or |a + b|^2: q and -q are one rotation
        o[j] += wk * s * chord_poly(s);
      }
    }
    for (int d = 0; d < vdims_; ++d) {
      const float a = v_[static_cast<std::size_t>(d) * N + static_cast<std::size_t>(i)];
      const float* __restrict b = v_.data() + static_cast<std::size_t>(d) * N + j0;
      for (int j = 0; j < w; ++j) {
        const float t = a - b[j];
        o[j] += t * t;
      }
    }
  }
}

}  // namespace segue
