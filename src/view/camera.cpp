#include "segue/view/camera.h"

#include <algorithm>
#include <cmath>

namespace segue {

Mat4 mat4_mul(const Mat4& a, const Mat4& b) {
  Mat4 r{};
  for (int c = 0; c < 4; ++c)
    for (int rr = 0; rr < 4; ++rr) {
      float s = 0;
      for (int k = 0; k < 4; ++k) s += a[k * 4 + rr] * b[c * 4 + k];
      r[c * 4 + rr] = s;
    }
  return r;
}

Mat4 mat4_look_at(const Vec3& eye, const Vec3& target, const Vec3& up) {
  const Vec3 f = normalize(target - eye);
  const Vec3 s = normalize(cross(f, up));
  const Vec3 u = cross(s, f);
  return {static_cast<float>(s.x),          static_cast<float>(u.x),          static_cast<float>(-f.x),        0,
          static_cast<float>(s.y),          static_cast<float>(u.y),          static_cast<float>(-f.y),        0,
          static_cast<float>(s.z),          static_cast<float>(u.z),          static_cast<float>(-f.z),        0,
          static_cast<float>(-dot(s, eye)), static_cast<float>(-dot(u, eye)), static_cast<float>(dot(f, eye)), 1};
}

Mat4 mat4_perspective(double fov_y, double aspect, double n, double f) {
  const double t = 1.0 / std::tan(fov_y / 2);
  Mat4 m{};
  m[0] = static_cast<float>(t / aspect);
  m[5] = static_cast<float>(t);
  m[10] = static_cast<float>((f + n) / (n - f));
  m[11] = -1;
  m[14] = static_cast<float>(2 * f * n / (n - f));
  return m;
}

Vec3 Camera::eye() const {
  if (mode == CameraMode::Glue && glue_set) return eye_glued;
  const double c = std::cos(pitch);
  return target + Vec3{std::sin(yaw) * c, std::sin(pitch), std::cos(yaw) * c} * distance;
}

Mat4 Camera::view() const { return mat4_look_at(eye(), target, {0, 1, 0}); }

Mat4 Camera::projection(double aspect) const {
  const double d = length(eye() - target);
  return mat4_perspective(fov_y, aspect, std::max(1e-3, d * 0.01), d * 100 + 1);
}

bool Camera::project(const Vec3& p, int w, int h, double& x, double& y) const {
  const Mat4 m = mat4_mul(projection(static_cast<double>(w) / h), view());
  const double v[4] = {p.x, p.y, p.z, 1};
  double o[4] = {0, 0, 0, 0};
  for (int r = 0; r < 4; ++r)
    for (int k = 0; k < 4; ++k) o[r] += static_cast<double>(m[k * 4 + r]) * v[k];
  if (o[3] <= 0) return false;
  x = (o[0] / o[3] * 0.5 + 0.5) * w;
  y = (1 - (o[1] / o[3] * 0.5 + 0.5)) * h;
  return true;
}

void Camera::ray(double x, double y, int w, int h, Vec3& origin, Vec3& dir) const {
  origin = eye();
  const Vec3 f = normalize(target - origin);
  const Vec3 s = normalize(cross(f, {0, 1, 0}));
  const Vec3 u = cross(s, f);
  const double t = std::tan(fov_y / 2), aspect = static_cast<double>(w) / std::max(1, h);
  const double nx = (2 * x / w - 1) * t * aspect, ny = (1 - 2 * y / h) * t;
  dir = normalize(f + s * nx + u * ny);
}

bool Camera::ground_point(double x, double y, int w, int h, Vec3& out) const {
  Vec3 o, d;
  ray(x, y, w, h, o, d);
  if (d.y > -1e-9) return false;
  const double t = -o.y / d.y;
  out = o + d * t;
  out.y = 0;
  return true;
}

void Camera::follow(const Vec3& root) {
  switch (mode) {
    case CameraMode::Fixed:
      break;
    case CameraMode::Glue:
      if (!glue_set) {
        const CameraMode m = mode;
        mode = CameraMode::Fixed;
        eye_glued = eye();
        mode = m;
        glue_set = true;
      }
      target = root;
      break;
    case CameraMode::Track:
      target = root;
      break;
  }
}

void Camera::frame_box(const Vec3& lo, const Vec3& hi) {
  target = (lo + hi) * 0.5;
  const double r = std::max(1e-6, length(hi - lo) * 0.5);
  distance = r / std::sin(fov_y / 2) * 1.05;
  glue_set = false;
}

void Camera::fit_box(const Vec3& lo, const Vec3& hi, double aspect) {
  target = (lo + hi) * 0.5;
  glue_set = false;
  const double c = std::cos(pitch);
  const Vec3 back{std::sin(yaw) * c, std::sin(pitch), std::cos(yaw) * c};  // target -> eye
  const Vec3 f = back * -1.0;
  const Vec3 s = normalize(cross(f, {0, 1, 0}), {1, 0, 0});
  const Vec3 u = cross(s, f);
  const double ty = std::tan(fov_y / 2), tx = ty * std::max(1e-3, aspect);
  double d = 1e-3;
  for (int k = 0; k < 8; ++k) {
    const Vec3 corner{k & 1 ? hi.x : lo.x, k & 2 ? hi.y : lo.y, k & 4 ? hi.z : lo.z};
    const Vec3 v = corner - target;
    const double x = dot(v, s), y = dot(v, u), z = dot(v, f);
    d = std::max({d, std::abs(x) / (0.95 * tx) - z, std::abs(y) / (0.95 * ty) - z});
  }
  distance = d;
}

void Camera::orbit(double dx, double dy) {
  if (mode == CameraMode::Glue && glue_set) glue_set = false;  // orbiting re-places the glued eye
  yaw -= dx * 0.008;
  pitch = std::clamp(pitch + dy * 0.008, -1.45, 1.45);
}

void Camera::pan(double dx, double dy, int h) {
  const Vec3 f = normalize(target - eye());
  const Vec3 s = normalize(cross(f, {0, 1, 0}));
  const Vec3 u = cross(s, f);
  const double k = 2 * distance * std::tan(fov_y / 2) / std::max(1, h);
  target = target + s * (-dx * k) + u * (dy * k);
  glue_set = false;
}

void Camera::zoom(double steps) { distance = std::clamp(distance * std::pow(0.88, steps), 1e-3, 1e7); }

void Camera::reset() {
  target = {0, 0, 0};
  mode = CameraMode::Fixed;
  glue_set = false;
}

}  // namespace segue
