#pragma once
// Unit quaternions for rotations. THE conventions of segue (docs/conventions.md says the same):
//  - components stored w, x, y, z (scalar first); Hamilton product (i*j = k);
//  - right-handed coordinates; rotations are active and act on column vectors: v' = q v q^-1;
//  - composition reads right to left: (a * b) v = a (b v), so world = parent_world * local;
//  - q and -q are the same rotation; comparisons must treat them as equal (quat_angle_between).
#include <cmath>

#include "segue/math/vec3.h"

namespace segue {

struct Quat {
  double w = 1, x = 0, y = 0, z = 0;
  friend constexpr bool operator==(const Quat&, const Quat&) = default;
};

inline constexpr Quat quat_identity() { return {1, 0, 0, 0}; }

// Hamilton product a*b: apply b first, then a.
constexpr Quat operator*(const Quat& a, const Quat& b) {
  return {a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z, a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y, a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
          a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
}
// Inverse of a unit quaternion.
constexpr Quat quat_conj(const Quat& q) { return {q.w, -q.x, -q.y, -q.z}; }
constexpr Quat quat_neg(const Quat& q) { return {-q.w, -q.x, -q.y, -q.z}; }
constexpr double quat_dot(const Quat& a, const Quat& b) { return a.w * b.w + a.x * b.x + a.y * b.y + a.z * b.z; }
// a^-1 * b and a * b^-1 for unit quaternions.
constexpr Quat quat_inv_mul(const Quat& a, const Quat& b) { return quat_conj(a) * b; }
constexpr Quat quat_mul_inv(const Quat& a, const Quat& b) { return a * quat_conj(b); }

// Unit quaternion; identity when |q| <= eps.
inline Quat quat_normalize(const Quat& q, double eps = 1e-300) {
  const double n = std::sqrt(quat_dot(q, q));
  if (!(n > eps)) return quat_identity();
  return {q.w / n, q.x / n, q.y / n, q.z / n};
}

// Rotation of `angle` radians about the unit vector `axis`.
inline Quat quat_from_axis_angle(Vec3 axis, double angle) {
  const double h = 0.5 * angle, s = std::sin(h);
  return {std::cos(h), axis.x * s, axis.y * s, axis.z * s};
}
// Rotation about coordinate axis 0 (x), 1 (y) or 2 (z) by `angle` radians.
inline Quat quat_from_axis_index(int axis, double angle) {
  const double h = 0.5 * angle, s = std::sin(h), c = std::cos(h);
  Quat q{c, 0, 0, 0};
  (axis == 0 ? q.x : axis == 1 ? q.y : q.z) = s;
  return q;
}

// q v q^-1 for a unit q (15 multiplies; no matrix).
constexpr Vec3 quat_rotate(const Quat& q, Vec3 v) {
  const Vec3 u{q.x, q.y, q.z};
  const Vec3 t = cross(u, v) * 2.0;
  return v + t * q.w + cross(u, t);
}

// Angle in radians of the rotation a^-1 b, in [0, pi]; q and -q count as equal. Accurate for
// small angles too (uses atan2 of the vector and scalar parts, not acos).
inline double quat_angle_between(const Quat& a, const Quat& b) {
  const Quat d = quat_inv_mul(a, b);
  const double v = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
  return 2.0 * std::atan2(v, std::fabs(d.w));
}

// Shortest-arc spherical interpolation (t in [0,1]); falls back to normalized lerp when the
// rotations are within ~1e-6 rad, where slerp's sin ratio loses precision.
inline Quat quat_slerp(const Quat& a, Quat b, double t) {
  double c = quat_dot(a, b);
  if (c < 0) {
    b = quat_neg(b);
    c = -c;
  }
  double wa, wb;
  if (c > 1.0 - 1e-12) {
    wa = 1.0 - t;
    wb = t;
  } else {
    const double th = std::acos(c), s = std::sin(th);
    wa = std::sin((1.0 - t) * th) / s;
    wb = std::sin(t * th) / s;
  }
  return quat_normalize({wa * a.w + wb * b.w, wa * a.x + wb * b.x, wa * a.y + wb * b.y, wa * a.z + wb * b.z});
}

// Rotation vector (axis * angle, radians, the shortest way: angle in [0, pi]) of a unit
// quaternion, and back: the log and exp maps used for angular velocities and offsets.
inline Vec3 quat_to_rotvec(Quat q) {
  if (q.w < 0) q = quat_neg(q);
  const double s = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z);
  if (s < 1e-12) return {2 * q.x, 2 * q.y, 2 * q.z};
  const double k = 2 * std::atan2(s, q.w) / s;
  return {q.x * k, q.y * k, q.z * k};
}
inline Quat quat_from_rotvec(const Vec3& v) {
  const double a = std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z);
  if (a < 1e-12) return quat_normalize(Quat{1, v.x / 2, v.y / 2, v.z / 2});
  const double k = std::sin(a / 2) / a;
  return {std::cos(a / 2), v.x * k, v.y * k, v.z * k};
}

// Row-major 3x3 rotation matrix of a unit quaternion: m[r][c], v'_r = sum_c m[r][c] v_c.
struct Mat3 {
  double m[3][3];
};
constexpr Mat3 quat_to_mat3(const Quat& q) {
  const double xx = q.x * q.x, yy = q.y * q.y, zz = q.z * q.z;
  const double xy = q.x * q.y, xz = q.x * q.z, yz = q.y * q.z;
  const double wx = q.w * q.x, wy = q.w * q.y, wz = q.w * q.z;
  return {{{1 - 2 * (yy + zz), 2 * (xy - wz), 2 * (xz + wy)},
           {2 * (xy + wz), 1 - 2 * (xx + zz), 2 * (yz - wx)},
           {2 * (xz - wy), 2 * (yz + wx), 1 - 2 * (xx + yy)}}};
}
// Unit quaternion of a rotation matrix (Shepperd's method: pivots on the largest diagonal term).
Quat quat_from_mat3(const Mat3& m);

// Rotation taking unit vector `from` onto unit vector `to` along the shortest arc.
Quat quat_between(Vec3 from, Vec3 to);

}  // namespace segue
