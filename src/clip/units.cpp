#include "segue/clip/units.h"

#include <algorithm>
#include <vector>

#include "segue/clip/fk.h"

namespace segue {

double rest_height(const Skeleton& s) {
  const Bounds b = motion_bounds(s, Clip(s.num_joints(), 0, 1.0 / 30));  // no frames: the rest pose
  return b.max.y > b.min.y ? b.max.y - b.min.y : 0.0;
}

double standard_metres_per_unit(const Skeleton& s) {
  const double h = rest_height(s);
  return h > 0 ? kStandardBodyHeight / h : 1.0;
}

double metres_per_unit_of_height(double h0) {
  const double h = h0 > 0 ? h0 : 1.0;
  for (const double u : {1.0, 0.01, 0.0254, 0.1, 0.001})
    if (h * u >= 1.0 && h * u <= 2.4) return u;
  return kStandardBodyHeight / h;
}

double guess_metres_per_unit(const Skeleton& s) { return metres_per_unit_of_height(rest_height(s)); }

double standing_height(const Skeleton& s, const Clip& clip) {
  if (clip.num_frames() == 0 || clip.num_joints() != s.num_joints()) return rest_height(s);
  std::vector<double> h;
  std::vector<Quat> wr(s.num_joints());
  std::vector<Vec3> wp(s.num_joints());
  const int n = std::min(9, clip.num_frames());
  for (int k = 0; k < n; ++k) {
    const int f = n == 1 ? 0 : k * (clip.num_frames() - 1) / (n - 1);
    fk_frame(s, clip.rotations(f), clip.translations(f), wr, wp);
    double lo = 1e300, hi = -1e300;
    for (const Vec3& p : wp) lo = std::min(lo, p.y), hi = std::max(hi, p.y);
    for (const EndSite& e : s.end_sites()) {
      const double y = (wp[e.parent] + quat_rotate(wr[e.parent], e.offset)).y;
      lo = std::min(lo, y);
      hi = std::max(hi, y);
    }
    h.push_back(hi - lo);
  }
  std::nth_element(h.begin(), h.begin() + static_cast<std::ptrdiff_t>(h.size() / 2), h.end());
  return h[h.size() / 2];
}

}  // namespace segue
