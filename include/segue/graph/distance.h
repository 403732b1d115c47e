#pragma once
// Frame distances (Lee et al. 2002):
//   D_ij = w_h (y_i - y_j)^2 + sum_k w_k |log(q_jk^-1 q_ik)|^2
//        + nu ( |v_i - v_j|^2 + sum_k w_k |w_ik - w_jk|^2 )
// with the features of graph/features.h. |log(q)| of a unit quaternion is half its rotation angle,
// acos(|q_i . q_j|) for the pair, the same for q and -q.
//
// Two implementations: frame_distance_reference, a plain double per-pair evaluation of the formula,
// and DistanceKernel, a register-tiled float32 evaluation that computes the rotation term from the
// chord s = |q_i - q_j|^2 (well conditioned for similar poses, where 1 - dot cancels) through a
// degree-6 polynomial for 4 asin^2(sqrt(s)/2) (relative error 4e-7 on [0, 2]). The two agree within
// 1e-5 relative (tested). Joints of weight 0 cost nothing.
//
// Cost: per pair about 18 float operations per weighted joint plus 2 per velocity dimension
// (22-joint humanoid: ~560), evaluated 16 columns at a time (one AVX-512 register, two AVX2).
#include <span>
#include <vector>

#include "segue/base/big_buffer.h"
#include "segue/graph/features.h"

namespace segue {

double frame_distance_reference(const FrameFeatures& f, int i, int j);

// The distance is a sum of non-negative terms, one per "unit": the height, each weighted joint's
// rotation, the root's velocity and each weighted joint's angular velocity. The kernel sums them
// in one fixed order per database, heaviest first (measured on pairs of its first clip's frames,
// so adding clips keeps the order and every distance bit for bit). Float addition of a
// non-negative term never lowers a sum, so a partial sum is an exact lower bound of the final
// one: tiles_bounded stops a tile as soon as every lane's partial sum exceeds its threshold.
class DistanceKernel {
 public:
  static constexpr int kLanes = 16;       // columns per column tile
  static constexpr int kRowsBounded = 4;  // rows that tiles_bounded carries together (and tiles, so both give the same bits)
  static constexpr int kStages = 4;       // checkpoints of tiles_bounded
  explicit DistanceKernel(const FrameFeatures& f);
  int num_frames() const { return n_; }
  int num_tiles() const { return tiles_; }
  // out[(i - i0) * ld + (j - 16 t0)] = D_ij for rows [i0, i1) and the columns of tiles [t0, t1)
  // (columns past num_frames() hold garbage). ld >= 16 (t1 - t0). Single-threaded, no allocation;
  // callers split blocks over threads.
  void tiles(int i0, int i1, int t0, int t1, float* out, std::size_t ld) const;
  // The same, but each group of kRowsBounded rows x 16 columns stops early, its outputs set to
  // +infinity, once every lane's partial sum exceeds thr[(i - i0) * thr_ld + (j - 16 t0)]. Every
  // value it does give is bit for bit the one tiles() gives. stopped[s] counts the pairs (lanes,
  // padding included) stopped at checkpoint s (after stage_cost(s) of the work), stopped[kStages]
  // those evaluated in full.
  void tiles_bounded(int i0, int i1, int t0, int t1, const float* thr, std::size_t thr_ld, float* out, std::size_t ld, long long* stopped) const;
  // Share of a full evaluation done by checkpoint s (s = kStages: 1).
  double stage_cost(int s) const;
  // The same for any column range: out[(i - i0) * (j1 - j0) + (j - j0)] = D_ij. Allocates a scratch row.
  void block(int i0, int i1, int j0, int j1, std::span<float> out) const;

  struct Unit {
    int offset = 0;  // first feature dimension
    int kind = 0;    // 1: one length dimension; 3: three velocity dimensions; 4: a rotation (quaternion, weight w)
    float w = 0;
  };
  const std::vector<Unit>& units() const { return units_; }  // in summation order
  int dims() const { return dims_; }
  const float* features(int i) const {
    return rows_.data() + static_cast<std::size_t>(i) * static_cast<std::size_t>(dims_);
  }  // frame i's dimensions, in unit order

 private:
  int n_ = 0, tiles_ = 0, dims_ = 0;
  // Column tiles: packed_[(tile * dims_ + d) * 16 + lane], the units' dimensions in summation
  // order (lengths scaled by sqrt(w_h), velocities by sqrt(nu) and sqrt(nu w_k)). Rows:
  // rows_[i * dims_ + d], the same values frame-major for broadcasting.
  BigVector<float> packed_, rows_;
  std::vector<Unit> units_;
  std::vector<int> checkpoints_;  // kStages unit counts after which tiles_bounded checks
  std::vector<double> stage_cost_;
};

}  // namespace segue
