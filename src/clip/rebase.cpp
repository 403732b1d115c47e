#include "segue/clip/rebase.h"

#include <array>
#include <cmath>

namespace segue {

std::vector<Quat> pose_world(const Skeleton& s, std::span<const Quat> locals) {
  const int n = s.num_joints();
  SEGUE_ASSERT(static_cast<int>(locals.size()) == n, "one local rotation per joint");
  std::vector<Quat> w(static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j) {
    const int p = s.parent(j);
    w[j] = quat_normalize(p >= 0 ? w[p] * locals[j] : locals[j]);
  }
  return w;
}

Skeleton rebase_skeleton(const Skeleton& s, std::span<const Quat> world) {
  SkeletonBuilder b;
  for (int j = 0; j < s.num_joints(); ++j) {
    const int p = s.parent(j);
    const Vec3 off = p >= 0 ? quat_rotate(world[p], s.offset(j)) : s.offset(j);
    b.add_joint(s.name(j), p, off, s.layout(j));
  }
  for (const EndSite& e : s.end_sites()) b.add_end_site(e.parent, quat_rotate(world[e.parent], e.offset), e.slot);
  return std::move(b.build()).value();
}

namespace {
Clip change(const Skeleton& s, const Clip& clip, std::span<const Quat> world, bool forward) {
  const int n = s.num_joints();
  SEGUE_ASSERT(clip.num_joints() == n && static_cast<int>(world.size()) == n, "clip and pose fit the skeleton");
  Clip out(n, clip.num_frames(), clip.frame_time());
  for (int f = 0; f < clip.num_frames(); ++f) {
    for (int j = 0; j < n; ++j) {
      const int p = s.parent(j);
      const Quat tp = p >= 0 ? world[p] : quat_identity();
      const Quat tj = world[j];
      if (forward) {
        out.rotation(f, j) = quat_normalize(tp * clip.rotation(f, j) * quat_conj(tj));
        out.translation(f, j) = quat_rotate(tp, clip.translation(f, j));
      } else {
        out.rotation(f, j) = quat_normalize(quat_conj(tp) * clip.rotation(f, j) * tj);
        out.translation(f, j) = quat_rotate(quat_conj(tp), clip.translation(f, j));
      }
    }
  }
  return out;
}
}  // namespace

Clip rebase_clip(const Skeleton& s, const Clip& clip, std::span<const Quat> world) { return change(s, clip, world, true); }
Clip unbase_clip(const Skeleton& s, const Clip& rebased, std::span<const Quat> world) { return change(s, rebased, world, false); }

Quat nearest_axis_rotation(const Quat& q) {
  // The 24 as quaternions: identity, 90/180/270 about each axis, 180 about the 6 face diagonals,
  // 120/240 about the 4 body diagonals.
  static const std::array<Quat, 24> all = [] {
    std::array<Quat, 24> a{};
    const double h = std::sqrt(0.5);
    std::size_t k = 0;
    a[k++] = {1, 0, 0, 0};
    for (int axis = 0; axis < 3; ++axis) {
      Vec3 e{};
      (axis == 0 ? e.x : axis == 1 ? e.y : e.z) = 1;
      a[k++] = {h, h * e.x, h * e.y, h * e.z};
      a[k++] = {0, e.x, e.y, e.z};
      a[k++] = {h, -h * e.x, -h * e.y, -h * e.z};
    }
    const Vec3 faces[6] = {{1, 1, 0}, {1, -1, 0}, {1, 0, 1}, {1, 0, -1}, {0, 1, 1}, {0, 1, -1}};
    for (const Vec3& d : faces) a[k++] = {0, d.x * h, d.y * h, d.z * h};
    for (int sx = -1; sx <= 1; sx += 2)
      for (int sy = -1; sy <= 1; sy += 2) {
        a[k++] = {0.5, 0.5 * sx, 0.5 * sy, 0.5};
        a[k++] = {0.5, -0.5 * sx, -0.5 * sy, -0.5};
      }
    return a;
  }();
  Quat best = all[0];
  double d = -1;
  for (const Quat& c : all)
    if (const double x = std::abs(quat_dot(c, q)); x > d) {
      d = x;
      best = c;
    }
  return best;
}

}  // namespace segue
