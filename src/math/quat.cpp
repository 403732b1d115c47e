#include "segue/math/quat.h"

namespace segue {

Quat quat_from_mat3(const Mat3& mm) {
  const auto& m = mm.m;
  const double tr = m[0][0] + m[1][1] + m[2][2];
  Quat q;
  if (tr > 0) {
    const double s = std::sqrt(tr + 1.0) * 2.0;  // s = 4w
    q = {0.25 * s, (m[2][1] - m[1][2]) / s, (m[0][2] - m[2][0]) / s, (m[1][0] - m[0][1]) / s};
  } else if (m[0][0] > m[1][1] && m[0][0] > m[2][2]) {
    const double s = std::sqrt(1.0 + m[0][0] - m[1][1] - m[2][2]) * 2.0;  // s = 4x
    q = {(m[2][1] - m[1][2]) / s, 0.25 * s, (m[0][1] + m[1][0]) / s, (m[0][2] + m[2][0]) / s};
  } else if (m[1][1] > m[2][2]) {
    const double s = std::sqrt(1.0 + m[1][1] - m[0][0] - m[2][2]) * 2.0;  // s = 4y
    q = {(m[0][2] - m[2][0]) / s, (m[0][1] + m[1][0]) / s, 0.25 * s, (m[1][2] + m[2][1]) / s};
  } else {
    const double s = std::sqrt(1.0 + m[2][2] - m[0][0] - m[1][1]) * 2.0;  // s = 4z
    q = {(m[1][0] - m[0][1]) / s, (m[0][2] + m[2][0]) / s, (m[1][2] + m[2][1]) / s, 0.25 * s};
  }
  return quat_normalize(q);
}

Quat quat_between(Vec3 from, Vec3 to) {
  const double d = dot(from, to);
  if (d < -1.0 + 1e-12) {
    // Opposite vectors: half turn about any axis orthogonal to `from`.
    Vec3 axis = cross(Vec3{1, 0, 0}, from);
    if (length_sq(axis) < 1e-12) axis = cross(Vec3{0, 1, 0}, from);
    axis = normalize(axis);
    return {0, axis.x, axis.y, axis.z};
  }
  const Vec3 c = cross(from, to);
  return quat_normalize({1.0 + d, c.x, c.y, c.z});
}

}  // namespace segue
