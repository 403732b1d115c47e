#pragma once
// Frame distances (Lee et al. 2002):
//   D_ij = w_h (y_i - y_j)^2 + sum_k w_k |log(q_jk^-1 q_ik)|^2
//        + nu ( |v_i - v_j|^2 + sum_k w_k |w_ik - w_jk|^2 )
// with the features of graph/features.h. |log(q)| of a unit quaternion is half its rotation angle,
// acos(|q_i . q_j|) for the pair, the same for q and -q.
//
// Two implementations: frame_distance_reference, a plain double per-pair evaluation of the formula,
// and DistanceKernel, a tiled float32 evaluation that computes the rotation term from the chord
// s = |q_i - q_j|^2 (well conditioned for similar poses, where 1 - dot cancels) through a
// polynomial for 4 asin^2(sqrt(s)/2) (max relative error 1e-7 on [0, 2]). The two agree within
// 1e-5 relative (tested).
#include <span>
#include <vector>

#include "segue/graph/features.h"

namespace segue {

double frame_distance_reference(const FrameFeatures& f, int i, int j);

class DistanceKernel {
 public:
  static constexpr int kLanes = 16;  // columns per register tile
  explicit DistanceKernel(const FrameFeatures& f);
  int num_frames() const { return n_; }
  // out[(i - i0) * (j1 - j0) + (j - j0)] = D_ij for rows [i0, i1) and columns [j0, j1).
  // Single-threaded; callers split blocks over threads. No allocation.
  void block(int i0, int i1, int j0, int j1, std::span<float> out) const;

 private:
  int n_ = 0, joints_ = 0;
  std::size_t stride_ = 0;  // array length per dimension: num_frames + kLanes of zero padding
  // Structure of arrays, each stride_ long: height (scaled by sqrt(w_h)), 4 rotation
  // components per joint, 3 velocity components (scaled by sqrt(nu)) for the root and
  // 3 per joint (scaled by sqrt(nu w_k)).
  std::vector<float> h_;
  std::vector<float> q_;    // (joint * 4 + component) * n + frame
  std::vector<float> v_;    // (dim) * n + frame, dims = 3 + 3 * joints
  std::vector<float> w_;    // w_k
  int vdims_ = 0;
};

}  // namespace segue
