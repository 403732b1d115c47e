#include "segue/clip/skin.h"

#include "segue/clip/rebase.h"

#include <algorithm>
#include <atomic>
#include <cmath>

namespace segue {

std::uint64_t next_mesh_id() {
  static std::atomic<std::uint64_t> n{0};
  return ++n;
}

void skin_palette(std::span<const Quat> wr, std::span<const Vec3> wp, std::span<const Vec3> rest, std::vector<float>& out, std::span<const Quat> bind) {
  out.resize(wr.size() * 12);
  for (std::size_t j = 0; j < wr.size(); ++j) {
    const Quat q = bind.empty() ? wr[j] : wr[j] * quat_conj(bind[j]);
    const Mat3 r = quat_to_mat3(q);
    const Vec3 t = wp[j] - quat_rotate(q, rest[j]);
    float* o = out.data() + j * 12;
    const double tv[3] = {t.x, t.y, t.z};
    for (int i = 0; i < 3; ++i) {
      for (int k = 0; k < 3; ++k) o[i * 4 + k] = static_cast<float>(r.m[i][k]);
      o[i * 4 + 3] = static_cast<float>(tv[i]);
    }
  }
}

std::vector<Vec3> skin_positions(const SkinnedMesh& m, std::span<const float> pal) {
  std::vector<Vec3> out(m.positions.size());
  for (std::size_t v = 0; v < m.positions.size(); ++v) {
    const Vec3 x = m.positions[v];
    Vec3 acc{};
    for (int k = 0; k < 4; ++k) {
      const int j = m.joints[v][k];
      const double w = static_cast<double>(m.weights[v][k]);
      if (j < 0 || w <= 0) continue;
      const float* f = pal.data() + static_cast<std::size_t>(j) * 12;
      double o[12];
      for (int i = 0; i < 12; ++i) o[i] = static_cast<double>(f[i]);
      acc += Vec3{o[0] * x.x + o[1] * x.y + o[2] * x.z + o[3], o[4] * x.x + o[5] * x.y + o[6] * x.z + o[7], o[8] * x.x + o[9] * x.y + o[10] * x.z + o[11]} * w;
    }
    out[v] = acc;
  }
  return out;
}

void scale_mesh(SkinnedMesh& m, double f) {
  for (Vec3& p : m.positions) p = p * f;
  m.id = next_mesh_id();
}

namespace {

double segment_distance(Vec3 p, Vec3 a, Vec3 b) {
  const Vec3 ab = b - a;
  const double t = std::clamp(dot(p - a, ab) / std::max(1e-300, dot(ab, ab)), 0.0, 1.0);
  return length(p - (a + ab * t));
}

struct Segment {
  Vec3 a, b;
  int joint;  // the joint whose rotation moves it (the segment's start)
  double r0, r1;
};

// Geometry: a tapered tube with round caps (a capsule) from a to b, 12 around, 6 along + caps.
void emit_capsule(SkinnedMesh& m, Vec3 a, Vec3 b, double r0, double r1) {
  constexpr int kAround = 12, kAlong = 6, kCap = 3;
  const Vec3 axis = b - a;
  const double len = length(axis);
  const Vec3 y = axis / std::max(len, 1e-12);
  const Vec3 helper = std::abs(y.y) < 0.9 ? Vec3{0, 1, 0} : Vec3{1, 0, 0};
  const Vec3 x = normalize(cross(helper, y)), z = cross(x, y);
  const auto base = static_cast<std::uint32_t>(m.positions.size());
  // Rings: caps from the start pole, the tube, caps to the end pole.
  std::vector<std::pair<double, double>> rings;  // (position along axis, radius scale), with normal tilt
  std::vector<double> tilt;
  for (int k = kCap; k >= 1; --k) {
    const double th = kPi / 2 * k / kCap;
    rings.push_back({-r0 * std::sin(th), r0 * std::cos(th)});
    tilt.push_back(-std::sin(th));
  }
  for (int k = 0; k <= kAlong; ++k) {
    const double t = static_cast<double>(k) / kAlong;
    rings.push_back({len * t, r0 + (r1 - r0) * t});
    tilt.push_back(0);
  }
  for (int k = 1; k <= kCap; ++k) {
    const double th = kPi / 2 * k / kCap;
    rings.push_back({len + r1 * std::sin(th), r1 * std::cos(th)});
    tilt.push_back(std::sin(th));
  }
  for (std::size_t k = 0; k < rings.size(); ++k)
    for (int i = 0; i < kAround; ++i) {
      const double ph = 2 * kPi * i / kAround;
      const Vec3 radial = x * std::cos(ph) + z * std::sin(ph);
      m.positions.push_back(a + y * rings[k].first + radial * std::max(rings[k].second, 1e-6));
      m.normals.push_back(normalize(radial * std::sqrt(std::max(0.0, 1 - tilt[k] * tilt[k])) + y * tilt[k], y));
    }
  for (std::size_t k = 0; k + 1 < rings.size(); ++k)
    for (int i = 0; i < kAround; ++i) {
      const auto i1 = static_cast<std::uint32_t>((i + 1) % kAround);
      const auto r = base + static_cast<std::uint32_t>(k * kAround), q = r + kAround;
      m.triangles.push_back({r + static_cast<std::uint32_t>(i), q + static_cast<std::uint32_t>(i), r + i1});
      m.triangles.push_back({r + i1, q + static_cast<std::uint32_t>(i), q + i1});
    }
}

// The body's parts on a skeleton's rest pose: a capsule per bone (radii by where it is on the
// body), one per end site, a nub on leaf joints without one, and a ball for the head.
struct MannequinParts {
  std::vector<Segment> segs;
  double H = 1;  // body height, length units
};
MannequinParts mannequin_parts(const Skeleton& s, int handle) {
  const int n = s.num_joints();
  const std::vector<Vec3> P = rest_positions(s);
  double lo = 1e300, hi = -1e300;
  for (const Vec3& p : P) {
    lo = std::min(lo, p.y);
    hi = std::max(hi, p.y);
  }
  for (const EndSite& e : s.end_sites()) hi = std::max(hi, P[e.parent].y + e.offset.y);
  const double H = std::max(hi - lo, 1e-9);
  const double cx = P[handle == 0 && n > 1 ? 1 : 0].x;
  std::vector<int> children(static_cast<std::size_t>(n), 0);
  for (int j = 1; j < n; ++j)
    if (s.parent(j) >= 0) ++children[s.parent(j)];
  std::vector<Segment> segs;
  auto add = [&](int j, Vec3 a, Vec3 b) {
    const double len = length(b - a);
    if (len < 0.005 * H || j == handle) return;
    const bool centre = std::abs(a.x - cx) < 0.04 * H && std::abs(b.x - cx) < 0.04 * H;
    const bool vertical = std::abs(b.y - a.y) > 0.6 * len;
    double r0, r1;
    const double up = (std::min(a.y, b.y) - lo) / H;  // height on the body, 0 feet .. 1 top
    if (centre && vertical && up > 0.82) {            // neck and head
      r0 = r1 = 0.028 * H;
    } else if (centre && vertical) {  // torso: widest at the chest
      r0 = (0.075 + 0.02 * std::clamp((up - 0.5) / 0.3, 0.0, 1.0)) * H;
      r1 = r0 * 1.05;
    } else if (centre || children[j] >= 3) {  // pelvis and shoulders joining limbs
      r0 = r1 = 0.05 * H;
    } else {
      r0 = std::clamp(0.14 * len, 0.02 * H, 0.045 * H);
      r1 = 0.78 * r0;
    }
    segs.push_back({a, b, j, r0, r1});
  };
  for (int j = 1; j < n; ++j)
    if (const int p = s.parent(j); p >= 0) add(p, P[p], P[j]);
  int head = -1;  // the topmost centre joint: a ball for the head
  for (int j = 0; j < n; ++j)
    if (std::abs(P[j].x - cx) < 0.04 * H && (head < 0 || P[j].y > P[head].y)) head = j;
  for (const EndSite& e : s.end_sites()) add(e.parent, P[e.parent], P[e.parent] + e.offset);
  // Leaf joints without end sites (hands, feet of files without them): a short nub.
  for (int j = 0; j < n; ++j)
    if (children[j] == 0 && j != head) {
      bool has_end = false;
      for (const EndSite& e : s.end_sites()) has_end = has_end || e.parent == j;
      const int p = s.parent(j);
      if (!has_end && p >= 0) {
        const Vec3 d = P[j] - P[p];
        if (length(d) > 1e-9) add(j, P[j], P[j] + normalize(d) * (0.05 * H));
      }
    }
  if (head >= 0) {
    const Vec3 c = P[head] + Vec3{0, 0.04 * H, 0.01 * H};
    segs.push_back({c - Vec3{0, 0.035 * H, 0}, c + Vec3{0, 0.035 * H, 0}, head, 0.055 * H, 0.05 * H});
  }
  return {std::move(segs), H};
}

// Weights: each segment's joint, by distance to the segment's surface, w = 1 / (1 + (d/s)^4)
// with s = 0.04 H; the four largest, normalized. Near a joint both bones share the vertex.
void weight_vertices(SkinnedMesh& m, const std::vector<Segment>& segs, int n, double H) {
  m.joints.assign(m.positions.size(), {-1, -1, -1, -1});
  m.weights.assign(m.positions.size(), {0, 0, 0, 0});
  const double sc = 0.04 * H;
  std::vector<double> best(static_cast<std::size_t>(n));
  for (std::size_t v = 0; v < m.positions.size(); ++v) {
    std::fill(best.begin(), best.end(), 0.0);
    for (const Segment& g : segs) {
      const double d = std::max(0.0, segment_distance(m.positions[v], g.a, g.b) - std::min(g.r0, g.r1));
      const double w = 1.0 / (1.0 + std::pow(d / sc, 4));
      best[g.joint] = std::max(best[g.joint], w);
    }
    std::array<std::pair<double, int>, 4> top{};
    for (auto& t : top) t = {0.0, -1};
    for (int j = 0; j < n; ++j) {
      const double w = best[j];
      auto* lowest = std::min_element(top.begin(), top.end());
      if (w > lowest->first) *lowest = {w, j};
    }
    double sum = 0;
    for (const auto& t : top) sum += t.first;
    for (int k = 0; k < 4; ++k) {
      m.joints[v][k] = top[k].second;
      m.weights[v][k] = sum > 0 ? static_cast<float>(top[k].first / sum) : 0.0f;
    }
  }
}

}  // namespace

SkinnedMesh make_mannequin(const Skeleton& s, int handle) {
  SkinnedMesh m;
  m.name = "mannequin";
  m.id = next_mesh_id();
  if (s.num_joints() == 0) return m;
  const MannequinParts parts = mannequin_parts(s, handle);
  for (const Segment& g : parts.segs) emit_capsule(m, g.a, g.b, g.r0, g.r1);
  weight_vertices(m, parts.segs, s.num_joints(), parts.H);
  return m;
}

Body make_mannequin_body(const Skeleton& s, std::span<const Quat> locals, int handle) {
  Body b;
  const std::vector<Vec3> P = rest_positions(s);
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (const Vec3& p : P) {
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
  }
  const bool stands = hi.y - lo.y >= 1.2 * std::max(hi.x - lo.x, hi.z - lo.z);
  if (stands || static_cast<int>(locals.size()) != s.num_joints()) {
    b.meshes.push_back(make_mannequin(s, handle));
    b.bind_positions = P;
    return b;
  }
  // The pose as the rest (rebase.h).
  b.bind_rotations = pose_world(s, locals);
  const Skeleton posed = rebase_skeleton(s, b.bind_rotations);
  b.meshes.push_back(make_mannequin(posed, handle));
  b.bind_positions = rest_positions(posed);
  return b;
}

}  // namespace segue
