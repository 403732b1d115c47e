#include "segue/graph/features.h"

#include <algorithm>
#include <cmath>

#include "segue/base/parallel.h"
#include "segue/clip/fk.h"
#include "segue/clip/heading.h"
#include "segue/graph/distance.h"

namespace segue {

namespace {
// log of a unit quaternion (shortest way), as a 3-vector of half-angle * axis.
Vec3 quat_log_short(Quat q) {
  if (q.w < 0) q = quat_neg(q);
  const double s = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z);
  if (s < 1e-300) return {};
  const double half = std::atan2(s, q.w);
  return Vec3{q.x, q.y, q.z} * (half / s);
}
Quat hemisphere(Quat q) { return q.w < 0 ? quat_neg(q) : q; }
}  // namespace

int FrameFeatures::clip_of(int row) const {
  const auto it = std::upper_bound(clip_start.begin(), clip_start.end(), row);
  return static_cast<int>(it - clip_start.begin()) - 1;
}

FrameFeatures compute_features(const Skeleton& skeleton, const std::vector<const Clip*>& clips, FeatureWeights weights) {
  FrameFeatures F;
  const int nj = skeleton.num_joints();
  F.num_joints = nj;
  if (weights.joint.empty()) weights.joint.assign(nj, 1.0);
  weights.joint.resize(nj, 0.0);
  F.weights = weights;
  int total = 0;
  for (const Clip* c : clips) {
    SEGUE_ASSERT(c->num_joints() == nj, "compute_features: clip does not match the skeleton");
    F.clip_start.push_back(total);
    F.frame_time.push_back(c->frame_time());
    total += c->num_frames();
  }
  F.clip_start.push_back(total);
  F.num_frames = total;
  const auto N = static_cast<std::size_t>(total), J = static_cast<std::size_t>(nj);
  F.height.resize(N);
  F.rotation.resize(N * J);
  F.root_velocity.resize(N);
  F.angular_velocity.resize(N * J);

  // Clips are independent: they fill their own rows, in parallel.
  parallel_for(0, static_cast<long long>(clips.size()), 1, 0, [&](long long c0, long long c1) {
    for (long long ci = c0; ci < c1; ++ci) {
      const Clip* c = clips[ci];
      std::size_t row = static_cast<std::size_t>(F.clip_start[ci]);
      const int n = c->num_frames();
      // The root's world transform per frame (joint 0 is a root: world = local).
      std::vector<Quat> root_rot(static_cast<std::size_t>(n));
      std::vector<Vec3> root_pos(static_cast<std::size_t>(n));
      std::vector<double> head(static_cast<std::size_t>(n));
      for (int f = 0; f < n; ++f) {
        root_rot[f] = c->rotation(f, 0);
        root_pos[f] = c->translation(f, 0);
        head[f] = heading_of(c->rotation(f, 0));
      }
      for (int f = 0; f < n; ++f, ++row) {
        const auto uf = static_cast<std::size_t>(f);
        const int a = std::max(0, f - 1), b = std::min(n - 1, f + 1);
        const double dt = (b - a) * c->frame_time();
        const Quat unyaw = quat_from_axis_index(1, -head[uf]);
        F.height[row] = root_pos[uf].y;
        F.rotation[row * J] = hemisphere(quat_normalize(unyaw * root_rot[uf]));
        for (int k = 1; k < nj; ++k) F.rotation[row * J + static_cast<std::size_t>(k)] = hemisphere(quat_normalize(c->rotation(f, k)));
        if (b == a) {
          F.root_velocity[row] = {};
          for (std::size_t k = 0; k < J; ++k) F.angular_velocity[row * J + k] = {};
          continue;
        }
        F.root_velocity[row] = quat_rotate(unyaw, (root_pos[b] - root_pos[a]) / dt);
        for (int k = 0; k < nj; ++k) {
          const Quat qa = c->rotation(a, k), qb = c->rotation(b, k);
          F.angular_velocity[row * J + static_cast<std::size_t>(k)] = quat_log_short(quat_inv_mul(qa, qb)) * (2.0 / dt);
        }
      }
    }
  });
  F.variation.assign(clips.size(), kMinVariation);
  parallel_for(0, static_cast<long long>(clips.size()), 1, 0, [&](long long c0, long long c1) {
    std::vector<double> d;
    for (long long ci = c0; ci < c1; ++ci) {
      const Clip* c = clips[ci];
      const int n = c->num_frames(), first = F.clip_start[ci];
      // Frames about 1/30 s apart (k frames at this clip's rate), so that capture noise, which does
      // not shrink with the frame time, is not magnified at 120 fps.
      const int k = std::max(1, static_cast<int>(std::lround(kVariationSeconds / c->frame_time())));
      if (n <= k) continue;
      const double scale = kVariationSeconds / (k * c->frame_time());
      d.clear();
      for (int f = 0; f + k < n; ++f) d.push_back(frame_distance_reference(F, first + f, first + f + k) * scale * scale);
      std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
      F.variation[ci] = std::max(kMinVariation, d[d.size() / 2]);
    }
  });
  return F;
}

}  // namespace segue
