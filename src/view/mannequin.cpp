#include "segue/view/mannequin.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <optional>

#include "segue/clip/fk.h"
#include "segue/clip/rebase.h"
#include "segue/clip/units.h"
#include "segue/retarget/retarget.h"
#include "segue/retarget/definition.h"
#include "segue/retarget/joint_map.h"

namespace segue {
namespace {

double smoothstep(double e0, double e1, double x) {
  const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
  return t * t * (3 - 2 * t);
}

// One body part: a tapered capsule from a to b (radii r0 at a, r1 at b), or an ellipsoid centred
// at a with radii (r0 sideways, r1 along b - a's direction, depth `r2`), skinned to `owner` and,
// near its ends, blended with `prev` (at a) and `next` (at b): each -1 for none.
struct Part {
  enum Shape { Capsule, Ellipsoid } shape = Capsule;
  Vec3 a, b;
  double r0 = 0, r1 = 0, r2 = 0;
  Vec3 side{1, 0, 0};  // the cross-section's x axis (made square to the axis)
  double depth = 1;    // the cross-section's z radius over its x radius (capsules)
  int owner = -1, prev = -1, next = -1;
  double blend_prev = 0.5, blend_next = 0.5;  // the weight given to prev (at t = 0) and next (at t = 1)
};

// The frame of a part's axis: y along it, x and z across.
struct AxisFrame {
  Vec3 x, y, z;
};
AxisFrame frame_of(Vec3 axis, Vec3 side_hint) {
  const Vec3 y = normalize(axis, {0, 1, 0});
  Vec3 x = side_hint - y * dot(side_hint, y);
  if (length(x) < 1e-6) x = std::abs(y.y) < 0.9 ? cross(Vec3{0, 1, 0}, y) : cross(Vec3{1, 0, 0}, y);
  x = normalize(x);
  return {x, y, cross(x, y)};
}

// Long: rings, vertices with their weights, and triangles of one surface share the ring layout.
// Appends the part's surface and its weights. Capsules: 12 around, 6 along and 3 rings per cap;
// ellipsoids: 12 around, 9 from pole to pole.
void emit(SkinnedMesh& m, const Part& p) {
  constexpr int kAround = 12, kAlong = 6, kCap = 3;
  const auto base = static_cast<std::uint32_t>(m.positions.size());
  struct Ring {
    double along, radius, tilt, t;  // position on the axis, radius, normal's lean along it, 0..1 for weights
  };
  std::vector<Ring> rings;
  AxisFrame f;
  Vec3 origin = p.a;
  double depth = p.depth;  // z radius over x radius
  if (p.shape == Part::Capsule) {
    const double len = length(p.b - p.a);
    f = frame_of(p.b - p.a, p.side);
    for (int k = kCap; k >= 1; --k) {
      const double th = kPi / 2 * k / kCap;
      rings.push_back({-p.r0 * std::sin(th), p.r0 * std::cos(th), -std::sin(th), 0});
    }
    for (int k = 0; k <= kAlong; ++k) {
      const double t = static_cast<double>(k) / kAlong;
      rings.push_back({len * t, p.r0 + (p.r1 - p.r0) * t, 0, t});
    }
    for (int k = 1; k <= kCap; ++k) {
      const double th = kPi / 2 * k / kCap;
      rings.push_back({len + p.r1 * std::sin(th), p.r1 * std::cos(th), std::sin(th), 1});
    }
  } else {
    f = frame_of(p.b - p.a, p.side);
    depth = p.r2 / p.r0;
    constexpr int kRings = 9;
    for (int k = 0; k < kRings; ++k) {
      const double th = kPi * (k + 0.5) / kRings;  // from the bottom pole to the top
      rings.push_back({-p.r1 * std::cos(th), p.r0 * std::sin(th), -std::cos(th), 0.5 - 0.5 * std::cos(th)});
    }
  }
  for (const Ring& r : rings)
    for (int i = 0; i < kAround; ++i) {
      const double ph = 2 * kPi * i / kAround;
      const Vec3 radial = f.x * std::cos(ph) + f.z * (std::sin(ph) * depth);
      m.positions.push_back(origin + f.y * r.along + radial * std::max(r.radius, 1e-9));
      const Vec3 n_radial = f.x * std::cos(ph) + f.z * (std::sin(ph) / depth);
      m.normals.push_back(normalize(n_radial * std::sqrt(std::max(0.0, 1 - r.tilt * r.tilt)) + f.y * r.tilt, f.y));
      // Weights: the owner, and near the ends the part it joins (only adjacent joints).
      std::array<std::pair<int, double>, 3> w{{{p.owner, 1.0}, {p.prev, 0.0}, {p.next, 0.0}}};
      if (p.prev >= 0) w[1].second = p.blend_prev * smoothstep(0.3, 0.0, r.t);
      if (p.next >= 0) w[2].second = p.blend_next * smoothstep(0.7, 1.0, r.t);
      w[0].second = 1.0 - w[1].second - w[2].second;
      std::array<int, 4> js{-1, -1, -1, -1};
      std::array<float, 4> ws{0, 0, 0, 0};
      int k = 0;
      for (const auto& [j, x] : w)
        if (j >= 0 && x > 1e-6) {
          js[k] = j;
          ws[k] = static_cast<float>(x);
          ++k;
        }
      m.joints.push_back(js);
      m.weights.push_back(ws);
    }
  const auto n = static_cast<std::uint32_t>(rings.size());
  for (std::uint32_t k = 0; k + 1 < n; ++k)
    for (std::uint32_t i = 0; i < kAround; ++i) {
      const std::uint32_t i1 = (i + 1) % kAround, r = base + k * kAround, q = r + kAround;
      m.triangles.push_back({r + i, q + i, r + i1});
      m.triangles.push_back({r + i1, q + i, q + i1});
    }
  if (p.shape == Part::Ellipsoid) {
    // Close the poles with a fan each.
    const auto bottom = static_cast<std::uint32_t>(m.positions.size());
    for (int end = 0; end < 2; ++end) {
      const Vec3 pole = origin + f.y * (end == 0 ? -p.r1 : p.r1);
      m.positions.push_back(pole);
      m.normals.push_back(end == 0 ? -f.y : f.y);
      m.joints.push_back(m.joints[base + (end == 0 ? 0 : (n - 1) * kAround)]);
      m.weights.push_back(m.weights[base + (end == 0 ? 0 : (n - 1) * kAround)]);
    }
    for (std::uint32_t i = 0; i < kAround; ++i) {
      const std::uint32_t i1 = (i + 1) % kAround, top = base + (n - 1) * kAround;
      m.triangles.push_back({bottom, base + i1, base + i});
      m.triangles.push_back({bottom + 1, top + i, top + i1});
    }
  }
}

// What a skeleton's rest pose says about the body standing in it.
struct Extent {
  double lo = 0, hi = 0;  // lowest and highest joint or end site (y)
  double height() const { return std::max(hi - lo, 1e-9); }
};
Extent extent_of(const Skeleton& s, const std::vector<Vec3>& P) {
  Extent e{1e300, -1e300};
  for (const Vec3& p : P) {
    e.lo = std::min(e.lo, p.y);
    e.hi = std::max(e.hi, p.y);
  }
  for (const EndSite& es : s.end_sites()) {
    e.lo = std::min(e.lo, P[es.parent].y + es.offset.y);
    e.hi = std::max(e.hi, P[es.parent].y + es.offset.y);
  }
  return e;
}

// The humanoid body: parts on the paths between mapped joints, and the special parts (hands,
// feet, head, pelvis) sized from the skeleton's proportions.
class HumanoidBody {
 public:
  HumanoidBody(const Skeleton& s, const SkeletonDefinition& def, const JointMap& map, int handle)
      : s_(s), def_(def), map_(map), handle_(handle), P_(rest_positions(s)), n_(s.num_joints()) {
    const Extent e = extent_of(s, P_);
    H_ = e.height();
    ground_ = e.lo;
    children_.assign(n_, {});
    for (int j = 0; j < n_; ++j)
      if (s.parent(j) >= 0) children_[s.parent(j)].push_back(j);
    body_.assign(n_, false);
  }

  std::vector<Part> parts() {
    measure_proportions();
    for (std::size_t d = 0; d < def_.joints.size(); ++d) add_path_to(static_cast<int>(d));
    add_pelvis();
    for (const char* side : {"Left", "Right"}) {
      add_hand(side);
      add_foot(side);
    }
    add_head();
    return std::move(parts_);
  }
  double height() const { return H_; }
  int folded() const {
    int f = 0;
    for (int j = 0; j < n_; ++j) f += !body_[j] && j != handle_;
    return f;
  }

 private:
  int src(const char* name) const {
    const int d = def_.find(name);
    return d >= 0 ? map_.joints[d].source : -1;
  }
  Vec3 at(const char* name, Vec3 fallback) const {
    const int j = src(name);
    return j >= 0 ? P_[j] : fallback;
  }

  // Widths and directions of this body: shoulders and hips across, up, forward.
  void measure_proportions() {
    const Vec3 hips = at("Hips", P_[0]);
    const Vec3 l_leg = at("LeftUpLeg", hips), r_leg = at("RightUpLeg", hips);
    const Vec3 l_arm = at("LeftUpArm", hips), r_arm = at("RightUpArm", hips);
    hip_width_ = std::clamp(length(l_leg - r_leg), 0.08 * H_, 0.25 * H_);
    shoulder_width_ = std::clamp(length(l_arm - r_arm), 0.12 * H_, 0.35 * H_);
    chest_r_ = std::clamp(0.5 * shoulder_width_, 0.07 * H_, 0.12 * H_);
    waist_r_ = std::clamp(0.5 * hip_width_ + 0.035 * H_, 0.07 * H_, 0.11 * H_);
    up_ = {0, 1, 0};
    Vec3 left = (l_leg - r_leg) + (l_arm - r_arm);
    left = left - up_ * dot(left, up_);
    left_ = normalize(left, {1, 0, 0});
    forward_ = normalize(cross(left_, up_), {0, 0, 1});
  }

  // Radii (at the start, at the end) of a bone on the path that ends at definition joint `to`
  // (the path ending at LeftLowArm is the upper arm), at `up_frac` of the height; {0, 0}: no part
  // (the pelvis and the feet are parts of their own).
  std::pair<double, double> radii(const std::string& to, double up_frac) const {
    const auto ends = [&](const char* n) {
      const std::size_t k = std::strlen(n);
      return to.size() >= k && to.compare(to.size() - k, k, n) == 0;
    };
    if (to == "Spine" || to == "Spine1" || to == "Chest") {
      // From the hips' width at the waist to the chest's.
      const double t = std::clamp((up_frac - 0.5) / 0.25, 0.0, 1.0);
      const double r = waist_r_ + (chest_r_ - waist_r_) * t;
      return {r, r * 1.03};
    }
    if (to == "Neck") return {chest_r_, 0.045 * H_};  // the top of the chest, into the neck
    if (to == "Head") return {0.028 * H_, 0.026 * H_};
    if (ends("Collar")) return {0.045 * H_, 0.04 * H_};
    if (ends("UpArm")) return {0.04 * H_, 0.036 * H_};    // collar to shoulder
    if (ends("LowArm")) return {0.034 * H_, 0.028 * H_};  // upper arm
    if (ends("Hand")) return {0.028 * H_, 0.021 * H_};    // forearm
    if (ends("LowLeg")) return {0.056 * H_, 0.04 * H_};   // thigh
    if (ends("Foot")) return {0.039 * H_, 0.027 * H_};    // shin
    if (ends("UpLeg") || ends("Toe")) return {0, 0};
    return {0.02 * H_, 0.02 * H_};
  }

  // The source bones from definition joint d's nearest mapped ancestor down to d, each a part
  // owned by its start joint (thighs start at the hips' side joints: the pelvis part covers
  // from the hips to them).
  void add_path_to(int d) {
    const int j = map_.joints[d].source;
    if (j < 0) return;
    body_[j] = true;
    int a = def_.joints[d].parent;
    while (a >= 0 && map_.joints[a].source < 0) a = def_.joints[a].parent;
    if (a < 0) return;  // the hips: whatever lies above them only places the body
    const int ja = map_.joints[a].source;
    const std::string& to = def_.joints[d].name;
    std::vector<int> path;  // joints from j up to (not including) ja
    for (int k = j; k >= 0 && k != ja; k = s_.parent(k)) path.push_back(k);
    std::reverse(path.begin(), path.end());
    int from = ja;
    const bool torso = to == "Spine" || to == "Spine1" || to == "Chest" || to == "Neck";
    for (int k : path) {
      body_[k] = true;
      const Vec3 A = P_[from], B = P_[k];
      const double len = length(B - A);
      const double up_frac = (std::min(A.y, B.y) - ground_) / H_;
      const auto [r0, r1] = radii(to, up_frac);
      if (len >= 0.01 * H_ && from != handle_ && r0 > 0) {
        Part p;
        p.side = left_;
        p.depth = torso ? 0.68 : 1.0;
        p.a = A;
        p.b = B;
        p.r0 = r0;
        p.r1 = r1;
        p.owner = from;
        p.prev = s_.parent(from) >= 0 && body_[s_.parent(from)] ? s_.parent(from) : -1;
        p.next = k;
        // The torso bends evenly along the spine; limbs bend at their joints, half each side.
        p.blend_prev = p.blend_next = 0.5;
        parts_.push_back(p);
      }
      from = k;
    }
  }

  // From the hips down to the thighs: a capsule across between the two thigh joints.
  void add_pelvis() {
    const int hips = src("Hips"), l = src("LeftUpLeg"), r = src("RightUpLeg");
    if (hips < 0 || l < 0 || r < 0) return;
    const Vec3 c = (P_[l] + P_[r]) * 0.5;
    const double rad = std::clamp(0.5 * hip_width_ + 0.015 * H_, 0.05 * H_, 0.09 * H_);
    Part p;
    p.a = P_[hips] * 0.6 + c * 0.4 + left_ * (0.5 * hip_width_ - rad * 0.35);
    p.b = P_[hips] * 0.6 + c * 0.4 - left_ * (0.5 * hip_width_ - rad * 0.35);
    p.r0 = p.r1 = rad;
    p.side = forward_;
    p.depth = 0.9;
    p.owner = hips;
    parts_.push_back(p);
  }

  // The farthest point of j's descendants (and their end sites) along `dir` from P_[j].
  double reach(int j, Vec3 dir) const {
    double best = 0;
    std::vector<int> stack{j};
    while (!stack.empty()) {
      const int k = stack.back();
      stack.pop_back();
      best = std::max(best, dot(P_[k] - P_[j], dir));
      for (const EndSite& e : s_.end_sites())
        if (e.parent == k) best = std::max(best, dot(P_[k] + e.offset - P_[j], dir));
      for (int c : children_[k]) stack.push_back(c);
    }
    return best;
  }

  // The palm and fingers as one part from the wrist toward the fingers, as long as they reach
  // (a hand's length when the rig has no fingers), owned by the hand.
  void add_hand(const std::string& side) {
    const int hand = src((side + "Hand").c_str()), fore = src((side + "LowArm").c_str());
    if (hand < 0) return;
    Vec3 dir = fore >= 0 ? P_[hand] - P_[fore] : (side == "Left" ? left_ : -left_);
    // Toward the fingers when the rig has them: the mean of the hand's children.
    if (!children_[hand].empty()) {
      Vec3 mean{};
      for (int c : children_[hand]) mean += P_[c];
      mean = mean / static_cast<double>(children_[hand].size());
      if (length(mean - P_[hand]) > 0.01 * H_) dir = mean - P_[hand];
    }
    dir = normalize(dir, side == "Left" ? left_ : -left_);
    const double len = std::clamp(reach(hand, dir), 0.075 * H_, 0.11 * H_);
    Part p;
    p.a = P_[hand] + dir * (0.012 * H_);
    p.b = P_[hand] + dir * (len - 0.012 * H_);
    p.r0 = 0.024 * H_;
    p.r1 = 0.018 * H_;
    p.side = up_;
    p.depth = 0.55;  // a flat hand: the palm's width across, its thickness small
    p.owner = hand;
    p.prev = fore;
    p.blend_prev = 0.3;
    parts_.push_back(p);
  }

  // From the heel (under and a little behind the ankle) to the toe tip, on the ground; the front
  // follows the toe joint when there is one.
  void add_foot(const std::string& side) {
    const int foot = src((side + "Foot").c_str()), toe = src((side + "Toe").c_str()), shin = src((side + "LowLeg").c_str());
    if (foot < 0) return;
    Vec3 fwd = forward_;
    if (toe >= 0) {
      const Vec3 d = P_[toe] - P_[foot];
      const Vec3 flat = d - up_ * dot(d, up_);
      if (length(flat) > 0.02 * H_) fwd = normalize(flat);
    }
    const double tip = std::clamp(reach(foot, fwd), 0.08 * H_, 0.16 * H_);
    const double r = 0.026 * H_;
    // The sole: the foot's own lowest point (a toe or its end), at most an ankle's height below the
    // ankle; on the ground for a foot standing in the rest pose.
    const double lowest = P_[foot].y - reach(foot, -up_);
    const double sole = std::max(lowest - 0.004 * H_, P_[foot].y - 0.05 * H_);
    Vec3 heel = P_[foot] - fwd * (0.035 * H_);
    heel.y = sole + r;
    Vec3 front = P_[foot] + fwd * (tip - r);
    front.y = sole + r * 0.8;
    Part p;
    p.a = heel;
    p.b = front;
    p.r0 = r;
    p.r1 = r * 0.8;
    p.side = left_;
    p.depth = 0.75;
    p.owner = foot;
    p.next = toe;
    p.blend_next = 0.9;
    p.prev = shin;
    p.blend_prev = 0.15;
    parts_.push_back(p);
    // The ankle: from the shin's end down to the heel.
    Part ankle;
    ankle.a = P_[foot];
    ankle.b = heel * 0.5 + front * 0.5 - fwd * (0.02 * H_);
    ankle.r0 = 0.027 * H_;
    ankle.r1 = r;
    ankle.owner = foot;
    ankle.prev = shin;
    ankle.blend_prev = 0.4;
    parts_.push_back(ankle);
  }

  // The skull from the head joint to the top of the head (the highest of the head's descendants
  // and end sites, or 12% of the height when none reaches that far).
  void add_head() {
    const int head = src("Head"), neck = src("Neck");
    if (head < 0) return;
    const double top = std::clamp(reach(head, up_), 0.1 * H_, 0.14 * H_);
    Part p;
    p.shape = Part::Ellipsoid;
    p.a = P_[head] + up_ * (0.5 * top) + forward_ * (0.012 * H_);
    p.b = p.a + up_;
    p.r0 = 0.052 * H_;  // half the head's width
    p.r1 = 0.5 * top + 0.01 * H_;
    p.r2 = 0.062 * H_;  // half its depth
    p.side = left_;
    p.owner = head;
    p.prev = neck;
    p.blend_prev = 0.2;
    parts_.push_back(p);
  }

  const Skeleton& s_;
  const SkeletonDefinition& def_;
  const JointMap& map_;
  const int handle_;
  const std::vector<Vec3> P_;
  const int n_;
  double H_ = 1, ground_ = 0, hip_width_ = 0, shoulder_width_ = 0, chest_r_ = 0, waist_r_ = 0;  // torso radii sideways
  Vec3 up_, left_, forward_;
  std::vector<std::vector<int>> children_;
  std::vector<bool> body_;  // joints on the body's paths (the rest are folded into them)
  std::vector<Part> parts_;
};

// Any other skeleton: a part per bone long enough to see, unless it lies along its parent's
// bone (a twist or roll helper), with a ball-ended nub on leaves without end sites.
std::vector<Part> generic_parts(const Skeleton& s, int handle, double& size, int& folded) {
  const int n = s.num_joints();
  const std::vector<Vec3> P = rest_positions(s);
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (const Vec3& p : P) {
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
  }
  size = std::max(length(hi - lo), 1e-9);
  std::vector<std::vector<int>> children(n);
  for (int j = 1; j < n; ++j)
    if (s.parent(j) >= 0) children[s.parent(j)].push_back(j);
  std::vector<Part> parts;
  folded = 0;
  const auto add = [&](int owner, Vec3 a, Vec3 b) {
    const double len = length(b - a);
    if (len < 0.02 * size) return false;
    Part p;
    p.a = a;
    p.b = b;
    p.r0 = std::clamp(0.16 * len, 0.006 * size, 0.035 * size);
    p.r1 = 0.8 * p.r0;
    p.owner = owner;
    p.prev = s.parent(owner);
    p.blend_prev = 0.4;
    parts.push_back(p);
    return true;
  };
  for (int j = 1; j < n; ++j) {
    const int p = s.parent(j);
    if (p < 0 || p == handle) {
      ++folded;
      continue;
    }
    // A helper along its parent's bone: within 2% of the size of the segment from the
    // grandparent to the parent, or of a sibling's bone.
    bool along = false;
    for (int c : children[p])
      if (c != j && length(P[c] - P[p]) > length(P[j] - P[p])) {
        const Vec3 ab = P[c] - P[p];
        const double t = std::clamp(dot(P[j] - P[p], ab) / std::max(dot(ab, ab), 1e-18), 0.0, 1.0);
        along = along || length(P[j] - (P[p] + ab * t)) < 0.02 * size;
      }
    if (along || !add(p, P[p], P[j])) ++folded;
  }
  for (const EndSite& e : s.end_sites())
    if (e.parent != handle) add(e.parent, P[e.parent], P[e.parent] + e.offset);
  return parts;
}

const SkeletonDefinition* humanoid_definition() {
  static const std::optional<SkeletonDefinition> def = [] {
    auto d = find_definition("humanoid");
    return d ? std::optional<SkeletonDefinition>(std::move(d).value()) : std::nullopt;
  }();
  return def ? &*def : nullptr;
}

// The mannequin mesh of a skeleton in the pose it stands in. `given`: the skeleton's map onto
// the humanoid (joint indices are the same in every pose), or null to map it here.
SkinnedMesh make_mesh(const Skeleton& s, int handle, const JointMap* given, MannequinInfo& info) {
  SkinnedMesh m;
  m.name = "mannequin";
  m.material.name = "mannequin";  // not authored: drawn and exported in its character's colour
  m.id = next_mesh_id();
  if (s.num_joints() == 0) return m;
  std::vector<Part> parts;
  const SkeletonDefinition* humanoid = humanoid_definition();
  std::optional<JointMap> map;
  if (given) {
    map = *given;
  } else if (humanoid) {
    if (auto jm = map_joints(s, nullptr, *humanoid)) map = std::move(jm).value();
  }
  if (map) {
    HumanoidBody body(s, *humanoid, *map, handle);
    parts = body.parts();
    info.humanoid = true;
    info.height = body.height();
    info.folded = body.folded();
  } else {
    parts = generic_parts(s, handle, info.height, info.folded);
  }
  for (const Part& p : parts) emit(m, p);
  info.parts = static_cast<int>(parts.size());
  return m;
}

// The mannequin shaped in the rest pose when it stands (taller than 1.2 times its width), else in
// `locals` as the rest (rebase.h); `map`: the skeleton's humanoid map, or null to map it here.
Body make_body(const Skeleton& s, std::span<const Quat> locals, int handle, const JointMap* map, MannequinInfo* info) {
  MannequinInfo local;
  MannequinInfo& in = info ? *info : local;
  Body b;
  const std::vector<Vec3> P = rest_positions(s);
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (const Vec3& p : P) {
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
  }
  const bool stands = hi.y - lo.y >= 1.2 * std::max(hi.x - lo.x, hi.z - lo.z);
  if (stands || static_cast<int>(locals.size()) != s.num_joints()) {
    b.meshes.push_back(make_mesh(s, handle, map, in));
    b.bind_positions = P;
    return b;
  }
  b.bind_rotations = pose_world(s, locals);
  const Skeleton posed = rebase_skeleton(s, b.bind_rotations);
  b.meshes.push_back(make_mesh(posed, handle, map, in));
  b.bind_positions = rest_positions(posed);
  return b;
}

}  // namespace

Body make_mannequin_body(const Skeleton& s, std::span<const Quat> locals, int handle, MannequinInfo* info) {
  return make_body(s, locals, handle, nullptr, info);
}

int travelling_joint(const Skeleton& s, const Clip& clip) {
  const double still = 0.01 / metres_per_unit_of_height(standing_height(s, clip));  // 1 cm in the skeleton's units
  const auto travel = [&](int j) {
    double most = 0;
    for (int f = 1; f < clip.num_frames(); ++f) most = std::max(most, length(clip.translation(f, j) - clip.translation(0, j)));
    return most;
  };
  if (s.num_joints() < 2 || clip.num_joints() != s.num_joints() || travel(0) >= still) return 0;
  int body = 0;
  double best = still;
  for (int j = 1; j < s.num_joints(); ++j)
    if (s.parent(j) == 0)
      if (const double t = travel(j); t > best) {
        best = t;
        body = j;
      }
  return body;
}

namespace {
// How well a pose (local rotations) stands: the lower foot's drop below the hips, against the
// body's height, if the head is above the hips and both feet below them; negative otherwise.
double standing(const Skeleton& s, std::span<const Quat> locals, const BodyJoints& b, int head) {
  if (b.hips < 0 || b.left_foot < 0 || b.right_foot < 0 || head < 0) return -1;
  std::vector<Quat> wr(s.num_joints());
  std::vector<Vec3> P(s.num_joints());
  fk_frame(s, locals, s.offsets(), wr, P);
  const double hy = P[b.hips].y, top = P[head].y, foot = std::max(P[b.left_foot].y, P[b.right_foot].y);
  const double height = top - std::min(P[b.left_foot].y, P[b.right_foot].y);
  if (!(top > hy) || height <= 0) return -1;
  return (hy - foot) / height;
}
}  // namespace

Body mannequin_for_motion(const Skeleton& s, const Clip& clip, MannequinInfo* info) {
  // The map with the clip's first frame for the left/right check (the rest of some rigs lies
  // along one axis), as find_body_joints makes it.
  const bool frames = clip.num_frames() > 0 && clip.num_joints() == s.num_joints();
  std::optional<JointMap> map;
  BodyJoints b;
  int head = -1;
  if (const SkeletonDefinition* def = humanoid_definition())
    if (auto m = map_joints(s, frames ? &clip : nullptr, *def)) {
      map = std::move(m).value();
      b = body_joints(*map, *def);
      head = mapped_joint(*map, *def, "Head");
    }
  const int handle = frames && travelling_joint(s, clip) != 0 ? 0 : -1;
  // The pose to shape the body in, when the rest does not stand: the rig's neutral pose, unless
  // its legs do not hang below the hips (a mean rotation snapped to the wrong axis), then the
  // frame of the clip that stands best.
  std::vector<Quat> pose = frames ? neutral_pose(s, clip, std::max(0, b.hips)) : std::vector<Quat>{};
  if (frames && map && standing(s, pose, b, head) < 0.3) {
    double best = standing(s, pose, b, head);
    for (int k = 0; k < 8; ++k) {
      const int f = k * (clip.num_frames() - 1) / 7;
      const std::vector<Quat> locals(clip.rotations(f).begin(), clip.rotations(f).end());
      if (const double st = standing(s, locals, b, head); st > best + 0.05) {
        best = st;
        pose = locals;
      }
    }
  }
  return make_body(s, pose, handle, map ? &*map : nullptr, info);
}

// ---- the shape check ------------------------------------------------------------------------

BodyShape measure_body_shape(const Skeleton& s, const Body& body, std::span<const Quat> wr, std::span<const Vec3> wp) {
  BodyShape out;
  const int n = s.num_joints();
  std::vector<float> palette;
  skin_palette(wr, wp, body.bind_positions.empty() ? rest_positions(s) : body.bind_positions, palette, body.bind_rotations);
  // The bones each joint moves: to its children and end sites, and from its parent.
  std::vector<std::vector<std::pair<Vec3, Vec3>>> bones(n);
  for (int j = 0; j < n; ++j) {
    bones[j].push_back({wp[j], wp[j]});
    if (const int p = s.parent(j); p >= 0) {
      bones[j].push_back({wp[p], wp[j]});
      bones[p].push_back({wp[p], wp[j]});
    }
  }
  for (const EndSite& e : s.end_sites()) bones[e.parent].push_back({wp[e.parent], wp[e.parent] + quat_rotate(wr[e.parent], e.offset)});
  const auto seg_dist = [](Vec3 p, Vec3 a, Vec3 b) {
    const Vec3 ab = b - a;
    const double t = std::clamp(dot(p - a, ab) / std::max(dot(ab, ab), 1e-18), 0.0, 1.0);
    return length(p - (a + ab * t));
  };
  // The height of the body standing: the rest pose's, whatever the frame does.
  const Extent e = extent_of(s, body.bind_positions.empty() ? rest_positions(s) : body.bind_positions);
  out.height = e.height();
  const double H = out.height;
  int vertex_base = 0;
  std::vector<Vec3> all;                 // every skinned vertex, for coverage
  std::vector<bool> weighted(n, false);  // joints some vertex follows with a weight of 0.5 or more
  for (const SkinnedMesh& m : body.meshes) {
    const std::vector<Vec3> v = skin_positions(m, palette);
    all.insert(all.end(), v.begin(), v.end());
    for (std::size_t i = 0; i < m.joints.size(); ++i)
      for (int k = 0; k < 4; ++k)
        if (m.joints[i][k] >= 0 && m.weights[i][k] >= 0.5f) weighted[m.joints[i][k]] = true;
    for (std::size_t i = 0; i < v.size(); ++i) {
      double worst = 0;
      int worst_joint = -1;
      for (int k = 0; k < 4; ++k) {
        const int j = m.joints[i][k];
        if (j < 0 || m.weights[i][k] < 0.1f) continue;
        double best = 1e300;
        for (const auto& [a, b] : bones[j]) best = std::min(best, seg_dist(v[i], a, b));
        if (best > worst) worst = best, worst_joint = j;
      }
      if (worst / H > out.bone_distance) {
        out.bone_distance = worst / H;
        out.worst_vertex = vertex_base + static_cast<int>(i);
        out.worst_joint = worst_joint;
      }
    }
    for (const auto& t : m.triangles)
      for (int k = 0; k < 3; ++k) out.edge = std::max(out.edge, length(v[t[k]] - v[t[(k + 1) % 3]]) / H);
    vertex_base += static_cast<int>(v.size());
  }
  // Coverage: the bones between two joints the body is weighted to, 5% of the height or longer.
  int bones_seen = 0, covered = 0;
  for (int j = 0; j < n; ++j) {
    const int p = s.parent(j);
    if (p < 0 || !weighted[p] || !weighted[j] || length(wp[j] - wp[p]) < 0.05 * H) continue;
    const Vec3 mid = (wp[j] + wp[p]) * 0.5;
    ++bones_seen;
    double near = 1e300;
    for (const Vec3& v : all) near = std::min(near, length(v - mid));
    covered += near <= 0.08 * H;
  }
  out.coverage = bones_seen ? static_cast<double>(covered) / bones_seen : 1.0;
  return out;
}

}  // namespace segue
