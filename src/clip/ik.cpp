#include "segue/clip/ik.h"

#include <algorithm>
#include <cmath>

namespace segue {

bool two_bone_ik(const Skeleton& s, Clip& clip, int f, int a, int b, int c, const Vec3& goal, std::span<const Quat> wt, std::span<const Vec3> pt) {
  const auto ua = static_cast<std::size_t>(a), ub = static_cast<std::size_t>(b), uc = static_cast<std::size_t>(c);
  const Vec3 pa = pt[ua], pb = pt[ub], pc = pt[uc];
  const double la = length(pb - pa), lb = length(pc - pb);
  if (la <= 0 || lb <= 0) return false;
  const double d = std::clamp(length(goal - pa), std::fabs(la - lb) + 1e-9, la + lb - 1e-9);
  auto angle = [](Vec3 u, Vec3 v) { return std::atan2(length(cross(u, v)), dot(u, v)); };
  Vec3 axis = cross(pc - pa, pb - pa);
  if (length(axis) < 1e-12) axis = quat_rotate(wt[ua], Vec3{1, 0, 0});  // straight leg: bend about the thigh's side axis
  axis = normalize(axis);
  const double a0 = angle(pc - pa, pb - pa), b0 = angle(pa - pb, pc - pb);
  const double a1 = std::acos(std::clamp((la * la + d * d - lb * lb) / (2 * la * d), -1.0, 1.0));
  const double b1 = std::acos(std::clamp((la * la + lb * lb - d * d) / (2 * la * lb), -1.0, 1.0));
  const Quat ra = quat_from_axis_angle(axis, a1 - a0), rb = quat_from_axis_angle(axis, b1 - b0);
  Quat wa = ra * wt[ua];
  Quat wb = rb * ra * wt[ub];
  // Point the bent leg at the goal.
  const Vec3 knee = pa + quat_rotate(wa, s.offset(b));
  const Vec3 foot = knee + quat_rotate(wb, s.offset(c));
  const Quat sw = quat_between(normalize(foot - pa), normalize(goal - pa));
  wa = quat_normalize(sw * wa);
  wb = quat_normalize(sw * wb);
  const int pp = s.parent(a);
  const Quat wparent = pp >= 0 ? wt[pp] : quat_identity();
  clip.rotation(f, a) = quat_normalize(quat_inv_mul(wparent, wa));
  clip.rotation(f, b) = quat_normalize(quat_inv_mul(wa, wb));
  clip.rotation(f, c) = quat_normalize(quat_inv_mul(wb, wt[uc]));  // the foot keeps its world orientation
  return true;
}

}  // namespace segue
