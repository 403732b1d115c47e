#include "segue/synth/spline.h"

#include <cmath>

namespace segue {

namespace {
GroundPoint lerp(const GroundPoint& a, const GroundPoint& b, double t) { return {a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t}; }
double dist(const GroundPoint& a, const GroundPoint& b) { return std::hypot(b[0] - a[0], b[1] - a[1]); }

// Centripetal Catmull-Rom between p1 and p2 (Barry and Goldman's pyramidal form), t in [0, 1].
GroundPoint catmull_rom(const GroundPoint& p0, const GroundPoint& p1, const GroundPoint& p2, const GroundPoint& p3, double u) {
  const auto knot = [](const GroundPoint& a, const GroundPoint& b) { return std::max(1e-9, std::sqrt(dist(a, b))); };  // alpha 0.5
  const double t0 = 0, t1 = t0 + knot(p0, p1), t2 = t1 + knot(p1, p2), t3 = t2 + knot(p2, p3);
  const double t = t1 + (t2 - t1) * u;
  const GroundPoint a1 = lerp(p0, p1, (t - t0) / (t1 - t0)), a2 = lerp(p1, p2, (t - t1) / (t2 - t1)), a3 = lerp(p2, p3, (t - t2) / (t3 - t2));
  const GroundPoint b1 = lerp(a1, a2, (t - t0) / (t2 - t0)), b2 = lerp(a2, a3, (t - t1) / (t3 - t1));
  return lerp(b1, b2, (t - t1) / (t2 - t1));
}
GroundPoint bezier(const GroundPoint& p0, const GroundPoint& p1, const GroundPoint& p2, const GroundPoint& p3, double t) {
  const double s = 1 - t;
  return {s * s * s * p0[0] + 3 * s * s * t * p1[0] + 3 * s * t * t * p2[0] + t * t * t * p3[0],
          s * s * s * p0[1] + 3 * s * s * t * p1[1] + 3 * s * t * t * p2[1] + t * t * t * p3[1]};
}
}  // namespace

Result<std::vector<GroundPoint>> sample_spline(SplineKind kind, const std::vector<GroundPoint>& c, double spacing) {
  if (!(spacing > 0)) return Error("spline: the spacing must be positive");
  for (const auto& p : c)
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || std::abs(p[0]) > 1e5 || std::abs(p[1]) > 1e5)
      return Error("spline: control points must be finite metres within 100 km");
  // Dense evaluation (64 samples per segment), then arc-length resampling of that polyline.
  std::vector<GroundPoint> dense;
  constexpr int kDense = 64;
  if (kind == SplineKind::CatmullRom) {
    std::vector<GroundPoint> p;
    for (const auto& q : c)
      if (p.empty() || dist(p.back(), q) > 1e-9) p.push_back(q);  // repeated points have no tangent
    if (p.size() < 2) return Error("spline: a Catmull-Rom path needs at least 2 distinct control points");
    const std::size_t n = p.size();
    // Phantom ends: the neighbour reflected through the end point.
    const auto at = [&](std::ptrdiff_t i) -> GroundPoint {
      if (i < 0) return {2 * p[0][0] - p[1][0], 2 * p[0][1] - p[1][1]};
      if (static_cast<std::size_t>(i) >= n) return {2 * p[n - 1][0] - p[n - 2][0], 2 * p[n - 1][1] - p[n - 2][1]};
      return p[i];
    };
    dense.reserve((n - 1) * kDense + 1);
    for (std::ptrdiff_t s = 0; s + 1 < static_cast<std::ptrdiff_t>(n); ++s)
      for (int i = 0; i < kDense; ++i) dense.push_back(catmull_rom(at(s - 1), at(s), at(s + 1), at(s + 2), static_cast<double>(i) / kDense));
    dense.push_back(p[n - 1]);
  } else {
    if (c.size() < 4 || (c.size() - 1) % 3 != 0)
      return Error("spline: a cubic Bezier path needs 3n + 1 control points (4, 7, 10, ...), not " + std::to_string(c.size()));
    for (std::size_t s = 0; s + 3 < c.size(); s += 3)
      for (int i = 0; i < kDense; ++i) dense.push_back(bezier(c[s], c[s + 1], c[s + 2], c[s + 3], static_cast<double>(i) / kDense));
    dense.push_back(c.back());
  }
  double total = 0;
  for (std::size_t k = 1; k < dense.size(); ++k) total += dist(dense[k - 1], dense[k]);
  if (total > 1e5) return Error("spline: the curve is longer than 100 km");
  std::vector<GroundPoint> out;
  out.reserve(static_cast<std::size_t>(total / spacing) + 2);
  out.push_back(dense.front());
  double next = spacing, at = 0;
  for (std::size_t k = 1; k < dense.size(); ++k) {
    const double d = dist(dense[k - 1], dense[k]);
    while (d > 0 && next <= at + d) {
      out.push_back(lerp(dense[k - 1], dense[k], (next - at) / d));
      next += spacing;
    }
    at += d;
  }
  if (dist(out.back(), dense.back()) > 1e-9) out.push_back(dense.back());
  return out;
}

}  // namespace segue
