#include "segue/clip/edit.h"

#include <algorithm>
#include <cmath>

namespace segue {

Clip clip_slice(const Clip& clip, int first, int last) {
  SEGUE_ASSERT(0 <= first && first <= last && last <= clip.num_frames(), "clip_slice: bad range");
  Clip out(clip.num_joints(), last - first, clip.frame_time());
  for (int f = first; f < last; ++f) {
    std::copy_n(clip.rotations(f).begin(), clip.num_joints(), out.rotations(f - first).begin());
    std::copy_n(clip.translations(f).begin(), clip.num_joints(), out.translations(f - first).begin());
  }
  return out;
}

Clip clip_resample(const Clip& clip, double frame_time) {
  SEGUE_ASSERT(frame_time > 0, "clip_resample: frame time must be positive");
  const int n = clip.num_frames();
  if (n < 2) {
    Clip out = clip;
    out.set_frame_time(frame_time);
    return out;
  }
  // Enough frames to cover the source span; the last sample lands on or just before its end
  // (a tiny tolerance keeps e.g. 120 -> 60 fps from dropping the final frame to rounding).
  const double span = clip.duration();
  const int m = static_cast<int>(std::floor(span / frame_time + 1e-9)) + 1;
  Clip out(clip.num_joints(), m, frame_time);
  for (int f = 0; f < m; ++f) {
    const double t = f * frame_time / clip.frame_time();
    const int a = std::min(static_cast<int>(std::floor(t)), n - 1);
    const int b = std::min(a + 1, n - 1);
    const double u = std::clamp(t - a, 0.0, 1.0);
    for (int j = 0; j < clip.num_joints(); ++j) {
      out.rotation(f, j) = u == 0.0 ? clip.rotation(a, j) : quat_slerp(clip.rotation(a, j), clip.rotation(b, j), u);
      out.translation(f, j) = u == 0.0 ? clip.translation(a, j) : lerp(clip.translation(a, j), clip.translation(b, j), u);
    }
  }
  return out;
}

Skeleton skeleton_scaled(const Skeleton& skeleton, double s) {
  SkeletonBuilder b;
  for (int j = 0; j < skeleton.num_joints(); ++j) b.add_joint(skeleton.name(j), skeleton.parent(j), skeleton.offset(j) * s, skeleton.layout(j));
  for (const EndSite& e : skeleton.end_sites()) b.add_end_site(e.parent, e.offset * s, e.slot);
  return std::move(b.build()).value();  // same structure as a valid skeleton: cannot fail
}

void clip_scale(Clip& clip, double s) {
  for (int f = 0; f < clip.num_frames(); ++f)
    for (Vec3& t : clip.translations(f)) t = t * s;
}

}  // namespace segue
