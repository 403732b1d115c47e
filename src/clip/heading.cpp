#include "segue/clip/heading.h"

#include <cmath>

namespace segue {

double heading_of(const Quat& r) {
  const Vec3 f = quat_rotate(r, Vec3{0, 0, 1});
  return std::atan2(f.x, f.z);
}

}  // namespace segue
