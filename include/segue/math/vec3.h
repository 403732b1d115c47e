#pragma once
// 3-vectors of double. Units are whatever the data carries (BVH: the file's length unit, usually cm).
#include <cmath>

namespace segue {

constexpr double kPi = 3.14159265358979323846;
// Degrees appear only at file boundaries (BVH, ASF/AMC); everything inside is radians.
constexpr double deg_to_rad(double d) { return d * (kPi / 180.0); }
constexpr double rad_to_deg(double r) { return r * (180.0 / kPi); }

struct Vec3 {
  double x = 0, y = 0, z = 0;

  constexpr double operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
  constexpr double& operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }
  friend constexpr bool operator==(const Vec3&, const Vec3&) = default;
};

constexpr Vec3 operator+(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
constexpr Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
constexpr Vec3 operator-(Vec3 a) { return {-a.x, -a.y, -a.z}; }
constexpr Vec3 operator*(Vec3 a, double s) { return {a.x * s, a.y * s, a.z * s}; }
constexpr Vec3 operator*(double s, Vec3 a) { return {a.x * s, a.y * s, a.z * s}; }
constexpr Vec3 operator/(Vec3 a, double s) { return {a.x / s, a.y / s, a.z / s}; }
constexpr Vec3& operator+=(Vec3& a, Vec3 b) {
  a = a + b;
  return a;
}
constexpr Vec3& operator-=(Vec3& a, Vec3 b) {
  a = a - b;
  return a;
}

constexpr double dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
constexpr Vec3 cross(Vec3 a, Vec3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
inline double length(Vec3 a) { return std::sqrt(dot(a, a)); }
constexpr double length_sq(Vec3 a) { return dot(a, a); }
// Unit vector along `a`; returns `fallback` when |a| <= eps (explicit, never a NaN).
inline Vec3 normalize(Vec3 a, Vec3 fallback = {0, 0, 0}, double eps = 1e-12) {
  const double l = length(a);
  return l > eps ? a / l : fallback;
}
constexpr Vec3 lerp(Vec3 a, Vec3 b, double t) { return a + (b - a) * t; }

}  // namespace segue
