#include "segue/math/euler.h"

#include <cmath>

namespace segue {

namespace {
constexpr double kTwoPi = 2.0 * kPi;
// Below this |cos(middle angle)| the first and third axes coincide (gimbal lock). The rotation
// error of fixing the first angle there is at most pi * threshold rad (1.8e-8 degrees).
constexpr double kGimbalCos = 1e-10;

double wrap_near(double v, double ref) { return v + kTwoPi * std::round((ref - v) / kTwoPi); }
double dist2(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  const double d0 = a[0] - b[0], d1 = a[1] - b[1], d2 = a[2] - b[2];
  return d0 * d0 + d1 * d1 + d2 * d2;
}
}  // namespace

std::array<int, 3> euler_axes(EulerOrder order) {
  switch (order) {
    case EulerOrder::XYZ:
      return {0, 1, 2};
    case EulerOrder::XZY:
      return {0, 2, 1};
    case EulerOrder::YXZ:
      return {1, 0, 2};
    case EulerOrder::YZX:
      return {1, 2, 0};
    case EulerOrder::ZXY:
      return {2, 0, 1};
    case EulerOrder::ZYX:
      return {2, 1, 0};
  }
  return {0, 1, 2};
}

std::string_view euler_order_name(EulerOrder order) {
  static constexpr std::string_view names[] = {"XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"};
  return names[static_cast<int>(order)];
}

std::optional<EulerOrder> euler_order_from_axes(int a0, int a1, int a2) {
  for (EulerOrder o : kAllEulerOrders) {
    const auto ax = euler_axes(o);
    if (ax[0] == a0 && ax[1] == a1 && ax[2] == a2) return o;
  }
  return std::nullopt;
}

std::optional<EulerOrder> euler_order_from_name(std::string_view name) {
  if (name.size() != 3) return std::nullopt;
  int ax[3];
  for (int i = 0; i < 3; ++i) {
    const char c = static_cast<char>(name[i] | 0x20);
    if (c < 'x' || c > 'z') return std::nullopt;
    ax[i] = c - 'x';
  }
  return euler_order_from_axes(ax[0], ax[1], ax[2]);
}

Quat quat_from_euler(EulerOrder order, const std::array<double, 3>& e) {
  const auto ax = euler_axes(order);
  return quat_from_axis_index(ax[0], e[0]) * quat_from_axis_index(ax[1], e[1]) * quat_from_axis_index(ax[2], e[2]);
}

std::array<double, 3> euler_wrap_near(const std::array<double, 3>& e, const std::array<double, 3>& reference) {
  return {wrap_near(e[0], reference[0]), wrap_near(e[1], reference[1]), wrap_near(e[2], reference[2])};
}

// With R = R_i(a) R_j(b) R_k(c) and parity s = +1 when j follows i cyclically:
//   R[i][k] = s sin b,  R[j][k] = -s sin a cos b,  R[k][k] = cos a cos b,
// and the third angle comes from M = R_i(a)^T R = R_j(b) R_k(c), whose row j is row j of R_k(c):
//   sin c = s M[j][i], cos c = M[j][j], with M[j][n] = cos a R[j][n] + s sin a R[k][n].
// Taking c from M (not from R[i][i], R[i][j]) keeps the triple consistent near gimbal lock.
std::array<double, 3> euler_from_quat(EulerOrder order, const Quat& qin, const std::array<double, 3>& reference) {
  const auto ax = euler_axes(order);
  const int i = ax[0], j = ax[1], k = ax[2];
  const double s = (j == (i + 1) % 3) ? 1.0 : -1.0;
  const Mat3 mat = quat_to_mat3(quat_normalize(qin));
  const auto& R = mat.m;
  const double cb = std::hypot(R[i][i], R[i][j]);
  const double b = std::atan2(s * R[i][k], cb);
  double a;
  const bool locked = cb < kGimbalCos;
  if (locked) {
    a = reference[0];
  } else {
    a = std::atan2(-s * R[j][k], R[k][k]);
  }
  const double sa = std::sin(a), ca = std::cos(a);
  const double mji = ca * R[j][i] + s * sa * R[k][i];
  const double mjj = ca * R[j][j] + s * sa * R[k][j];
  const double c = std::atan2(s * mji, mjj);

  const std::array<double, 3> first = euler_wrap_near({a, b, c}, reference);
  if (locked) return first;
  const std::array<double, 3> second = euler_wrap_near({a + kPi, kPi - b, c + kPi}, reference);
  return dist2(second, reference) < dist2(first, reference) ? second : first;
}

}  // namespace segue
