#include "segue/clip/units.h"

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

double guess_metres_per_unit(const Skeleton& s) {
  const double h0 = rest_height(s);
  const double h = h0 > 0 ? h0 : 1.0;
  for (const double u : {1.0, 0.01, 0.0254, 0.1, 0.001})
    if (h * u >= 1.0 && h * u <= 2.4) return u;
  return kStandardBodyHeight / h;
}

}  // namespace segue
