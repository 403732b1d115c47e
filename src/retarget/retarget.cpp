#include "segue/retarget/retarget.h"

#include "segue/clip/ik.h"
#include "segue/clip/rebase.h"

#include <algorithm>
#include <cmath>

#include "segue/clip/fk.h"

namespace segue {

namespace {

// Rest-pose translation from joint a down to its descendant d (rest rotations are identity, so
// offsets along the path simply add).
Vec3 rest_path(const Skeleton& s, int a, int d) {
  Vec3 v{};
  for (int j = d; j != a && j >= 0; j = s.parent(j)) v += s.offset(j);
  return v;
}
double path_length(const Skeleton& s, int a, int d) {
  double l = 0;
  for (int j = d; j != a && j >= 0; j = s.parent(j)) l += length(s.offset(j));
  return l;
}

// Rotation taking the orthonormal frame built from (a, b) to the one built from (c, d).
Quat frame_of(Vec3 a, Vec3 b) {
  const Vec3 x = normalize(a, {1, 0, 0});
  const Vec3 z = normalize(cross(a, b), {0, 0, 1});
  const Vec3 y = cross(z, x);
  return quat_from_mat3({{{x.x, y.x, z.x}, {x.y, y.y, z.y}, {x.z, y.z, z.z}}});
}

bool independent(Vec3 a, Vec3 b) { return length(cross(normalize(a), normalize(b))) > 1e-3; }

double wrap_pi(double a) {
  while (a > kPi) a -= 2 * kPi;
  while (a <= -kPi) a += 2 * kPi;
  return a;
}

}  // namespace

double twist_about(const Quat& q, Vec3 axis) {
  const double p = q.x * axis.x + q.y * axis.y + q.z * axis.z;
  if (std::abs(p) < 1e-300 && std::abs(q.w) < 1e-300) return kPi;  // a half turn about a perpendicular axis: no twist part
  return wrap_pi(2 * std::atan2(p, q.w));
}

RetargetPlan plan_retarget(const Skeleton& target, std::vector<int> source_of, const std::vector<int>& preferred_aim, std::vector<int> leg,
                           const std::vector<int>& key, std::vector<int> anchor, std::vector<int> contacts) {
  const int n = target.num_joints();
  RetargetPlan p;
  p.source_of = std::move(source_of);
  p.leg = std::move(leg);
  for (int a : anchor)
    if (a >= 0 && p.source_of[a] >= 0) p.anchor.push_back(a);
  for (int c : contacts)
    if (c >= 0 && p.source_of[c] >= 0) p.contacts.push_back(c);
  p.aim.assign(n, -1);
  p.second.assign(n, -1);
  // The mapped frontier below each joint: mapped descendants reached through unmapped joints only.
  std::vector<std::vector<int>> frontier(static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j) {
    if (p.source_of[j] < 0) continue;
    for (int a = target.parent(j); a >= 0; a = target.parent(a)) {
      frontier[a].push_back(j);
      if (p.source_of[a] >= 0) break;
    }
  }
  for (int j = 0; j < n; ++j) {
    auto& f = frontier[j];
    if (p.source_of[j] < 0 || f.empty()) continue;
    int aim = f.front();
    const int pref = preferred_aim.empty() ? -1 : preferred_aim[j];
    for (int c : f) {
      // The frontier joint through which the preferred aim is reached (or the aim itself).
      for (int x = pref; x >= 0 && x != j; x = target.parent(x))
        if (x == c) aim = c;
    }
    p.aim[j] = aim;
    const Vec3 av = rest_path(target, j, aim);
    if (!key.empty()) std::stable_sort(f.begin(), f.end(), [&key](int a, int b) { return key[a] < key[b]; });
    for (int c : f)
      if (c != aim && independent(av, rest_path(target, j, c))) {
        p.second[j] = c;
        break;
      }
  }
  return p;
}

RetargetPlan plan_onto_definition(const SkeletonDefinition& def, const JointMap& map) {
  std::vector<int> src, aim;
  for (std::size_t d = 0; d < def.joints.size(); ++d) {
    src.push_back(map.joints[d].source);
    aim.push_back(def.joints[d].aim);
  }
  std::vector<int> key(def.joints.size());
  for (std::size_t d = 0; d < key.size(); ++d) key[d] = static_cast<int>(d);
  return plan_retarget(def.skeleton(), std::move(src), aim, def.leg, key, def.root_anchor, def.contacts);
}

RetargetPlan plan_between(const SkeletonDefinition& def, const JointMap& source_map, const Skeleton& target, const JointMap& target_map) {
  const int n = target.num_joints();
  std::vector<int> src(static_cast<std::size_t>(n), -1), aim(static_cast<std::size_t>(n), -1), leg, key(static_cast<std::size_t>(n), 1 << 30);
  for (std::size_t d = 0; d < def.joints.size(); ++d) {
    const int t = target_map.joints[d].source;
    if (t < 0) continue;
    key[t] = static_cast<int>(d);
    src[t] = source_map.joints[d].source;
    if (const int a = def.joints[d].aim; a >= 0) aim[t] = target_map.joints[a].source;
  }
  for (int d : def.leg)
    if (const int t = target_map.joints[d].source; t >= 0) leg.push_back(t);
  std::vector<int> anchor, contacts;
  for (int d : def.root_anchor)
    if (const int t = target_map.joints[d].source; t >= 0) anchor.push_back(t);
  for (int d : def.contacts)
    if (const int t = target_map.joints[d].source; t >= 0) contacts.push_back(t);
  return plan_retarget(target, std::move(src), aim, std::move(leg), key, std::move(anchor), std::move(contacts));
}

namespace {

// What retarget() derives once from the two skeletons and the plan.
struct Setup {
  std::vector<int> aim, second;  // the plan's, with zero-length source bones dropped
  std::vector<Vec3> aim_rest;    // per target joint: rest vector to its aim (target rest frame = world)
  std::vector<Quat> offset;      // per target joint: O_b = M_src(b)^-1, identity for unmapped joints
  std::vector<Quat> match;       // per source joint: its world rotation in the match pose
  // Aim chains: per target joint, the mapped joint whose aim chain it lies on (strictly inside),
  // or -1; and per mapped joint the number of bones from it to its aim.
  std::vector<int> chain_owner, chain_bones;
  double leg_target = 0, leg_source = 0;
};

// The match pose: per source joint, its world rotation when the source is posed so each mapped
// bone points along the target's rest bone (joints with two limbs: both, the first exactly).
// Top-down, so a joint's turn carries its descendants; folded joints keep identity local rotations,
// which is what the per-frame offsets assume. Each turn is the smallest that aligns the bone, so
// the roll between the rigs stays in the offset, not in the pose.
std::vector<Quat> match_from_rest(const Skeleton& src, const Skeleton& tgt, const RetargetPlan& plan, const Setup& su) {
  const int ns = src.num_joints(), nt = tgt.num_joints();
  std::vector<int> target_of(static_cast<std::size_t>(ns), -1);
  for (int t = 0; t < nt; ++t)
    if (const int s = plan.source_of[t]; s >= 0) target_of[s] = t;
  std::vector<Quat> m(static_cast<std::size_t>(ns), quat_identity());
  for (int s = 0; s < ns; ++s) {
    const auto us = static_cast<std::size_t>(s);
    const int p = src.parent(s);
    m[us] = p >= 0 ? m[p] : quat_identity();
    const int t = target_of[us];
    if (t < 0) continue;
    const auto ut = static_cast<std::size_t>(t);
    const int a = su.aim[ut], b = su.second[ut];
    if (a < 0) continue;
    const Vec3 want_a = su.aim_rest[ut];
    const Vec3 have_a = quat_rotate(m[us], rest_path(src, s, plan.source_of[a]));
    if (b >= 0) {
      const Vec3 want_b = rest_path(tgt, t, b);
      const Vec3 have_b = quat_rotate(m[us], rest_path(src, s, plan.source_of[b]));
      if (independent(want_a, want_b) && independent(have_a, have_b)) {
        m[us] = quat_normalize(frame_of(want_a, want_b) * quat_conj(frame_of(have_a, have_b)) * m[us]);
        continue;
      }
    }
    m[us] = quat_normalize(quat_between(normalize(have_a, {0, 1, 0}), normalize(want_a, {0, 1, 0})) * m[us]);
  }
  return m;
}

Setup make_setup(const Skeleton& src, const Skeleton& tgt, const Skeleton& skel, const RetargetPlan& plan, const Clip& clip, int match_frame) {
  const int nt = tgt.num_joints(), ns = src.num_joints();
  Setup su;
  for (std::size_t i = 1; i < plan.leg.size(); ++i) {
    const int a = plan.leg[i - 1], b = plan.leg[i];
    const int sa = plan.source_of[a], sb = plan.source_of[b];
    if (sa < 0 || sb < 0) continue;
    su.leg_target += path_length(tgt, a, b);
    su.leg_source += path_length(src, sa, sb);
  }
  // A source bone of zero length (the CMU BVH puts Neck on Spine1) has no direction to follow:
  // such joints aim along their second limb, or are driven like leaves.
  const std::vector<Vec3> src_rest = rest_positions(src);
  double src_size = 0;
  for (int j = 0; j < ns; ++j) src_size = std::max(src_size, length(src_rest[j] - src_rest[0]));
  su.aim = plan.aim;
  su.second = plan.second;
  for (int t = 0; t < nt; ++t) {
    const auto ut = static_cast<std::size_t>(t);
    const int s = plan.source_of[ut];
    if (s < 0) continue;
    auto degenerate = [&](int d) { return d >= 0 && length(src_rest[plan.source_of[static_cast<std::size_t>(d)]] - src_rest[s]) <= 1e-9 * src_size; };
    if (degenerate(su.second[ut])) su.second[ut] = -1;
    if (degenerate(su.aim[ut])) {
      su.aim[ut] = su.second[ut];
      su.second[ut] = -1;
    }
  }
  su.aim_rest.assign(nt, Vec3{});
  su.chain_owner.assign(nt, -1);
  su.chain_bones.assign(nt, 0);
  for (int t = 0; t < nt; ++t) {
    const auto ut = static_cast<std::size_t>(t);
    const int a = su.aim[ut];
    if (plan.source_of[ut] < 0 || a < 0) continue;
    su.aim_rest[ut] = rest_path(skel, t, a);
    for (int j = skel.parent(a); j != t && j >= 0; j = skel.parent(j)) {
      su.chain_owner[j] = t;
      ++su.chain_bones[ut];
    }
    ++su.chain_bones[ut];
  }
  // The offsets from the match pose.
  std::vector<Quat> m;
  if (match_frame >= 0) {
    m.resize(ns);
    std::vector<Vec3> pos(static_cast<std::size_t>(ns));
    fk_frame(src, clip.rotations(match_frame), clip.translations(match_frame), m, pos);
  } else {
    m = match_from_rest(src, skel, plan, su);
  }
  su.match = m;
  su.offset.assign(nt, quat_identity());
  for (int t = 0; t < nt; ++t)
    if (const int s = plan.source_of[t]; s >= 0) su.offset[t] = quat_conj(m[s]);
  return su;
}

// Lengths keeps the source's rest directions with the target's bone lengths.
Skeleton lengths_skeleton(const Skeleton& src, const Skeleton& tgt, const RetargetPlan& plan) {
  SkeletonBuilder b;
  for (int t = 0; t < tgt.num_joints(); ++t) {
    Vec3 off = tgt.offset(t);
    const int s = plan.source_of[t], p = tgt.parent(t);
    const int sp = p >= 0 ? plan.source_of[p] : -1;
    if (s >= 0 && sp >= 0) off = normalize(rest_path(src, sp, s), normalize(off)) * length(tgt.offset(t));
    b.add_joint(tgt.name(t), p, off, tgt.layout(t));
  }
  for (const EndSite& e : tgt.end_sites()) b.add_end_site(e.parent, e.offset, e.slot);
  return std::move(b.build()).value();
}

// One frame's target local rotations by the match-pose offsets (method Align). `ws`, `ps`: the
// source's world rotations and positions; `wt`: scratch for the target's world rotations.
void align_frame(const Skeleton& skel, const RetargetPlan& plan, const Setup& su, std::span<const Quat> ws, std::span<const Vec3> ps, std::span<Quat> wt,
                 Quat* lr) {
  const int nt = skel.num_joints();
  for (int t = 0; t < nt; ++t) {
    const auto ut = static_cast<std::size_t>(t);
    const int s = plan.source_of[ut], p = skel.parent(t);
    const Quat parent_w = p >= 0 ? wt[p] : quat_identity();
    if (s < 0) {
      // Inside an aim chain the local rotation was set with the chain's owner; else the rest pose.
      if (su.chain_owner[ut] < 0) lr[t] = quat_identity();
      wt[ut] = parent_w * lr[t];
      continue;
    }
    Quat w = ws[s] * su.offset[ut];
    const int a = su.aim[ut];
    if (a >= 0) {
      const int m = su.chain_bones[ut];
      Quat share = quat_identity();
      if (m > 1) {
        // Equal shares of the rotation from this joint to its aim, for the joints in between.
        const Quat wa = ws[plan.source_of[static_cast<std::size_t>(a)]] * su.offset[a];
        share = quat_slerp(quat_identity(), quat_normalize(quat_inv_mul(w, wa)), 1.0 / m);
        for (int j = skel.parent(a); j != t; j = skel.parent(j)) lr[j] = share;
      }
      // The aim vector with the shares applied, in this joint's frame.
      Vec3 v{};
      if (m > 1) {
        std::vector<int> path;
        for (int j = a; j != t; j = skel.parent(j)) path.push_back(j);
        Quat acc = quat_identity();
        for (auto it = path.rbegin(); it != path.rend(); ++it) {
          v += quat_rotate(acc, skel.offset(*it));
          acc = acc * share;
        }
      } else {
        v = su.aim_rest[ut];
      }
      const Vec3 want = ps[plan.source_of[static_cast<std::size_t>(a)]] - ps[s];
      w = quat_normalize(quat_between(normalize(quat_rotate(w, v), {0, 1, 0}), normalize(want, {0, 1, 0})) * w);
    }
    wt[ut] = w;
    lr[t] = quat_normalize(quat_inv_mul(parent_w, w));
  }
}

double smoothstep_down(double lo, double hi, double x) {  // 1 at or below lo, 0 at or above hi
  const double t = std::clamp((hi - x) / (hi - lo), 0.0, 1.0);
  return t * t * (3 - 2 * t);
}

// The per-frame corrections after the rotations: root placement by the anchors, support-foot
// height (keep_feet) and leg IK on planted feet (fix_feet).
struct Feet {
  const Skeleton& src;
  const Skeleton& skel;
  const RetargetPlan& plan;
  const RetargetOptions& options;
  double scale, leg_source, ground, frame_time;
  std::vector<Quat> wt;
  std::vector<Vec3> pt;
  std::vector<Vec3> prev_foot;

  void place_root(Clip& out, int f, std::span<const Vec3> ps) {
    if (plan.anchor.empty()) return;
    fk_frame(skel, out.rotations(f), out.translations(f), wt, pt);
    Vec3 want{}, have{};
    for (int a : plan.anchor) {
      want += ps[plan.source_of[static_cast<std::size_t>(a)]] * scale;
      have += pt[a];
    }
    shift_roots(out, f, (want - have) * (1.0 / static_cast<double>(plan.anchor.size())));
  }
  void shift_roots(Clip& out, int f, Vec3 d) const {
    for (int t = 0; t < skel.num_joints(); ++t)
      if (skel.parent(t) < 0) out.translation(f, t) += d;
  }
  void keep(Clip& out, int f, std::span<const Vec3> ps) {
    if (!options.keep_feet || plan.contacts.empty() || leg_source <= 0) return;
    fk_frame(skel, out.rotations(f), out.translations(f), wt, pt);
    const double sigma = 0.03 * leg_source;
    double num = 0, den = 0;
    for (int c : plan.contacts) {
      const double ys = ps[plan.source_of[static_cast<std::size_t>(c)]].y;
      const double w = std::exp(-std::max(0.0, ys - ground) / sigma) + 1e-12;
      num += w * (ys * scale - pt[c].y);
      den += w;
    }
    shift_roots(out, f, {0, num / den, 0});
  }
  // Two-bone IK toward the scaled source height of each planted contact joint (see RetargetOptions).
  void fix(Clip& out, int f, std::span<const Vec3> src_pos) {
    if (!options.fix_feet || plan.contacts.empty() || leg_source <= 0) return;
    const double ls = leg_source;
    std::vector<double> weight(plan.contacts.size(), 0.0);
    for (std::size_t k = 0; k < plan.contacts.size(); ++k) {
      const Vec3 sp = src_pos[plan.source_of[static_cast<std::size_t>(plan.contacts[k])]];
      const double speed = f > 0 ? length(Vec3{sp.x - prev_foot[k].x, 0, sp.z - prev_foot[k].z}) / frame_time : 0.0;
      prev_foot[k] = sp;
      weight[k] = smoothstep_down(0.03 * ls, 0.06 * ls, sp.y - ground) * smoothstep_down(0.15 * ls, 0.3 * ls, speed);
    }
    // A planted foot the straight leg cannot reach lowers the root first (the other leg then bends).
    fk_frame(skel, out.rotations(f), out.translations(f), wt, pt);
    double drop = 0;
    for (std::size_t k = 0; k < plan.contacts.size(); ++k) {
      const int c = plan.contacts[k], b = skel.parent(c), a = b >= 0 ? skel.parent(b) : -1;
      if (a < 0 || weight[k] <= 0) continue;
      const Vec3 sp = src_pos[plan.source_of[static_cast<std::size_t>(c)]];
      const Vec3 hip = pt[a];
      Vec3 goal = pt[c];
      goal.y += weight[k] * (sp.y * scale - goal.y);
      const double reach = 0.995 * (length(skel.offset(b)) + length(skel.offset(c)));
      const double horiz2 = (hip.x - goal.x) * (hip.x - goal.x) + (hip.z - goal.z) * (hip.z - goal.z);
      if (length(goal - hip) > reach && reach * reach > horiz2) drop = std::max(drop, weight[k] * ((hip.y - goal.y) - std::sqrt(reach * reach - horiz2)));
    }
    if (drop > 0) shift_roots(out, f, {0, -drop, 0});
    for (std::size_t k = 0; k < plan.contacts.size(); ++k) {
      const int c = plan.contacts[k], b = skel.parent(c), a = b >= 0 ? skel.parent(b) : -1;
      if (a < 0 || weight[k] <= 0) continue;
      const Vec3 sp = src_pos[plan.source_of[static_cast<std::size_t>(c)]];
      fk_frame(skel, out.rotations(f), out.translations(f), wt, pt);
      Vec3 goal = pt[c];
      goal.y += weight[k] * (sp.y * scale - goal.y);
      two_bone_ik(skel, out, f, a, b, c, goal, wt, pt);
    }
  }
};

// The source's ground: the lowest any contact joint gets in the clip.
double source_ground(const Skeleton& src, const Clip& clip, const RetargetPlan& plan) {
  double ground = 1e300;
  std::vector<Quat> r(static_cast<std::size_t>(src.num_joints()));
  std::vector<Vec3> q(r.size());
  for (int f = 0; f < clip.num_frames(); ++f) {
    fk_frame(src, clip.rotations(f), clip.translations(f), r, q);
    for (int c : plan.contacts) ground = std::min(ground, q[plan.source_of[static_cast<std::size_t>(c)]].y);
  }
  return ground;
}

// The report's bone directions and twists, accumulated frame by frame.
struct Measure {
  const Skeleton& src;
  const Skeleton& skel;
  const RetargetPlan& plan;
  const Setup& su;
  const Clip& clip;
  std::vector<double> sum, worst, twist, src_twist, twist_diff;
  std::vector<Vec3> src_axis;
  std::vector<bool> one_to_one;
  std::vector<Quat> wt;
  std::vector<Vec3> pt;

  Measure(const Skeleton& s, const Skeleton& k, const RetargetPlan& p, const Setup& u, const Clip& c)
      : src(s), skel(k), plan(p), su(u), clip(c), wt(static_cast<std::size_t>(k.num_joints())), pt(wt.size()) {
    const auto n = wt.size();
    sum.assign(n, 0);
    worst.assign(n, 0);
    twist.assign(n, 0);
    src_twist.assign(n, 0);
    twist_diff.assign(n, 0);
    src_axis.assign(n, Vec3{});
    one_to_one.assign(n, false);
    for (int t = 0; t < skel.num_joints(); ++t) {
      const auto ut = static_cast<std::size_t>(t);
      const int sj = plan.source_of[ut], a = su.aim[ut];
      if (sj < 0 || a < 0) continue;
      const int sa = plan.source_of[a];
      src_axis[ut] = normalize(rest_path(src, sj, sa), {0, 1, 0});
      const int tp = skel.parent(t);
      const bool parent_1to1 = tp < 0 ? src.parent(sj) < 0 : plan.source_of[tp] == src.parent(sj);
      one_to_one[ut] = parent_1to1 && skel.parent(a) == t && src.parent(sa) == sj;
    }
    // A parent whose own bone bends in the source (folded joints on its way to its aim) is swung
    // each frame to point exactly; that swing turns its children's frames: not one to one.
    for (int t = 0; t < skel.num_joints(); ++t) {
      const int tp = skel.parent(t);
      if (tp < 0 || !one_to_one[t]) continue;
      const int pa = su.aim[tp], sp = plan.source_of[tp];
      if (pa < 0 || sp < 0 || src.parent(plan.source_of[pa]) != sp) one_to_one[t] = false;
    }
  }
  // The source joint's rotation from its match pose to frame f, in its own frame: its local
  // rotation relative to its mapped parent's source (folded joints composed), against the same
  // in the match pose. Its twist is what the target's twist relative to the bind pose keeps.
  Quat source_delta(int t, std::span<const Quat> ws) const {
    const int sj = plan.source_of[t];
    int p = skel.parent(t);
    while (p >= 0 && plan.source_of[p] < 0) p = skel.parent(p);
    const int sp = p >= 0 ? plan.source_of[p] : -1;
    const auto us = static_cast<std::size_t>(sj);
    const Quat ls = sp >= 0 ? quat_inv_mul(ws[sp], ws[us]) : ws[us];
    const Quat lm = sp >= 0 ? quat_inv_mul(su.match[sp], su.match[us]) : su.match[us];
    return quat_normalize(quat_inv_mul(lm, ls));
  }
  void frame(const Clip& out, int f, std::span<const Quat> ws, std::span<const Vec3> ps) {
    fk_frame(skel, out.rotations(f), out.translations(f), wt, pt);
    for (int t = 0; t < skel.num_joints(); ++t) {
      const auto ut = static_cast<std::size_t>(t);
      const int a = su.aim[ut];
      if (plan.source_of[ut] < 0 || a < 0) continue;
      const Vec3 va = pt[a] - pt[ut];
      const Vec3 vb = ps[plan.source_of[static_cast<std::size_t>(a)]] - ps[plan.source_of[ut]];
      const double ang = rad_to_deg(std::atan2(length(cross(va, vb)), dot(va, vb)));
      sum[ut] += ang;
      worst[ut] = std::max(worst[ut], ang);
      const double tw = rad_to_deg(twist_about(out.rotation(f, t), normalize(su.aim_rest[ut], {0, 1, 0})));
      const double sw = rad_to_deg(twist_about(source_delta(t, ws), src_axis[ut]));
      twist[ut] = std::max(twist[ut], std::abs(tw));
      src_twist[ut] = std::max(src_twist[ut], std::abs(sw));
      if (one_to_one[ut]) twist_diff[ut] = std::max(twist_diff[ut], std::abs(rad_to_deg(wrap_pi(deg_to_rad(tw - sw)))));
    }
  }
  void finish(RetargetReport& rep, int nf) const {
    if (nf <= 0) return;
    double total = 0;
    int count = 0;
    for (int t = 0; t < skel.num_joints(); ++t) {
      const auto ut = static_cast<std::size_t>(t);
      if (plan.source_of[ut] < 0 || su.aim[ut] < 0) continue;
      rep.bones.push_back({skel.name(t), sum[ut] / nf, worst[ut], twist[ut], src_twist[ut], one_to_one[ut] ? twist_diff[ut] : -1.0});
      rep.max_deg = std::max(rep.max_deg, worst[ut]);
      rep.twist_max_deg = std::max(rep.twist_max_deg, twist_diff[ut]);
      total += sum[ut] / nf;
      ++count;
    }
    rep.mean_deg = count ? total / count : 0;
  }
};

}  // namespace

std::vector<Quat> neutral_pose(const Skeleton& s, const Clip& clip, int hips) {
  const int n = s.num_joints();
  std::vector<Quat> out(static_cast<std::size_t>(n), quat_identity());
  if (clip.num_frames() == 0 || clip.num_joints() != n) return out;
  std::vector<bool> fixed(static_cast<std::size_t>(n), false);
  for (int j = hips; j >= 0; j = s.parent(j)) fixed[j] = true;
  for (int j = 0; j < n; ++j) {
    // Only joints below the body's root: a joint not under `hips` (a second root) keeps identity.
    bool below = false;
    for (int a = s.parent(j); a >= 0 && !below; a = s.parent(a)) below = a == hips;
    if (fixed[j] || !below) continue;
    Quat sum{0, 0, 0, 0};
    const Quat ref = clip.rotation(0, j);
    for (int f = 0; f < clip.num_frames(); ++f) {
      const Quat q = clip.rotation(f, j);
      const double sg = quat_dot(q, ref) < 0 ? -1.0 : 1.0;
      sum = {sum.w + sg * q.w, sum.x + sg * q.x, sum.y + sg * q.y, sum.z + sg * q.z};
    }
    if (std::sqrt(quat_dot(sum, sum)) < 1e-6 * clip.num_frames()) continue;
    out[j] = nearest_axis_rotation(quat_normalize(sum));
  }
  return out;
}

std::vector<Quat> target_neutral_pose(const Skeleton& target, const Clip& target_clip, const RetargetPlan& plan) {
  int hips = -1;
  for (int t = 0; t < target.num_joints() && hips < 0; ++t)
    if (plan.source_of[t] >= 0) hips = t;
  return hips >= 0 ? neutral_pose(target, target_clip, hips) : std::vector<Quat>(static_cast<std::size_t>(target.num_joints()), quat_identity());
}

namespace {
Result<Retargeted> retarget_rebased(const Skeleton& src, const Clip& clip, const Skeleton& tgt, const RetargetPlan& plan, const RetargetOptions& options);

bool all_identity(std::span<const Quat> q) {
  return std::all_of(q.begin(), q.end(), [](const Quat& x) { return std::abs(std::abs(x.w) - 1) < 1e-15; });
}
}  // namespace

namespace {
// Both skeletons about their neutral poses (identity when there is none to apply).
struct Neutral {
  std::vector<Quat> src_world, tgt_world;
  bool identity = true;
};
Result<Neutral> neutral_of(const Skeleton& src, const Clip& clip, const Skeleton& tgt, const RetargetPlan& plan, const RetargetOptions& options) {
  if (static_cast<int>(plan.source_of.size()) != tgt.num_joints()) return Error("retarget plan does not fit the target skeleton");
  if (clip.num_joints() != src.num_joints()) return Error("clip does not fit the source skeleton");
  Neutral n;
  if (options.method == RetargetMethod::Lengths) return n;
  int hips = -1;
  for (int t = 0; t < tgt.num_joints() && hips < 0; ++t) hips = plan.source_of[t];
  if (hips >= src.num_joints()) return Error("retarget plan names a source joint the source lacks");
  std::vector<Quat> sn = options.source_neutral;
  if (sn.empty())
    sn = options.estimate_source_neutral && hips >= 0 ? neutral_pose(src, clip, hips)
                                                      : std::vector<Quat>(static_cast<std::size_t>(src.num_joints()), quat_identity());
  std::vector<Quat> tn = options.target_neutral;
  if (tn.empty()) tn.assign(tgt.num_joints(), quat_identity());
  if (static_cast<int>(sn.size()) != src.num_joints() || static_cast<int>(tn.size()) != tgt.num_joints())
    return Error("retarget: a neutral pose needs one rotation per joint");
  n.identity = all_identity(sn) && all_identity(tn);
  n.src_world = pose_world(src, sn);
  n.tgt_world = pose_world(tgt, tn);
  return n;
}
}  // namespace

Result<Retargeted> retarget(const Skeleton& src, const Clip& clip, const Skeleton& tgt, const RetargetPlan& plan, const RetargetOptions& options) {
  auto n = neutral_of(src, clip, tgt, plan, options);
  if (!n) return n.error();
  if (n->identity) return retarget_rebased(src, clip, tgt, plan, options);
  const Skeleton src2 = rebase_skeleton(src, n->src_world), tgt2 = rebase_skeleton(tgt, n->tgt_world);
  auto r = retarget_rebased(src2, rebase_clip(src, clip, n->src_world), tgt2, plan, options);
  if (!r) return r;
  r->clip = unbase_clip(tgt, r->clip, n->tgt_world);
  r->skeleton = tgt;
  return r;
}

Result<Clip> match_pose(const Skeleton& src, const Clip& clip, const Skeleton& tgt, const RetargetPlan& plan, const RetargetOptions& options) {
  auto n = neutral_of(src, clip, tgt, plan, options);
  if (!n) return n.error();
  if (options.match_frame >= clip.num_frames()) return Error("the match frame is past the clip's end");
  const bool id = n->identity;
  const Skeleton src2 = id ? src : rebase_skeleton(src, n->src_world), tgt2 = id ? tgt : rebase_skeleton(tgt, n->tgt_world);
  const Clip clip2 = id ? clip : rebase_clip(src, clip, n->src_world);
  const Setup su = make_setup(src2, tgt2, tgt2, plan, clip2, options.match_frame);
  Clip m(src.num_joints(), 1, clip.frame_time());
  for (int j = 0; j < src.num_joints(); ++j) {
    const int p = src.parent(j);
    m.rotation(0, j) = quat_normalize(p >= 0 ? quat_inv_mul(su.match[p], su.match[j]) : su.match[j]);
    m.translation(0, j) = src2.offset(j);
  }
  return id ? m : unbase_clip(src, m, n->src_world);
}

namespace {
Result<Retargeted> retarget_rebased(const Skeleton& src, const Clip& clip, const Skeleton& tgt, const RetargetPlan& plan, const RetargetOptions& options) {
  const int nt = tgt.num_joints(), ns = src.num_joints(), nf = clip.num_frames();
  if (static_cast<int>(plan.source_of.size()) != nt) return Error("retarget plan does not fit the target skeleton");
  if (clip.num_joints() != ns) return Error("clip does not fit the source skeleton");
  for (int t = 0; t < nt; ++t)
    if (plan.source_of[t] >= ns) return Error("retarget plan names a source joint the source lacks");
  if (std::all_of(plan.source_of.begin(), plan.source_of.end(), [](int s) { return s < 0; })) return Error("no target joint is mapped to the source");
  if (options.match_frame >= nf)
    return Error("the match frame " + std::to_string(options.match_frame) + " is past the clip's " + std::to_string(nf) + " frames");

  const bool lengths = options.method == RetargetMethod::Lengths;
  Retargeted out;
  RetargetReport& rep = out.report;
  rep.target_joints = nt;
  rep.source_joints = ns;
  for (int s : plan.source_of) rep.mapped += s >= 0;
  Skeleton skel = lengths ? lengths_skeleton(src, tgt, plan) : tgt;
  const Setup su = make_setup(src, tgt, skel, plan, clip, options.match_frame);
  rep.scale = (su.leg_target > 0 && su.leg_source > 0) ? su.leg_target / su.leg_source : 1.0;
  if (!lengths)
    for (int t = 0; t < nt; ++t)
      if (const int o = su.chain_owner[t]; o >= 0)
        rep.filled.push_back({tgt.name(t), "shares the rotation from " + tgt.name(o) + " to " + tgt.name(su.aim[o])});

  const double ground = options.keep_feet && !plan.contacts.empty() ? source_ground(src, clip, plan) : 0.0;
  Feet feet{src,
            skel,
            plan,
            options,
            rep.scale,
            su.leg_source,
            ground,
            clip.frame_time(),
            std::vector<Quat>(static_cast<std::size_t>(nt)),
            std::vector<Vec3>(static_cast<std::size_t>(nt)),
            std::vector<Vec3>(plan.contacts.size())};
  Measure measure(src, skel, plan, su, clip);
  out.clip = Clip(nt, nf, clip.frame_time());
  std::vector<Quat> ws(static_cast<std::size_t>(ns)), wt(static_cast<std::size_t>(nt));
  std::vector<Vec3> ps(static_cast<std::size_t>(ns));
  for (int f = 0; f < nf; ++f) {
    fk_frame(src, clip.rotations(f), clip.translations(f), ws, ps);
    Quat* lr = out.clip.rotations(f).data();
    Vec3* lp = out.clip.translations(f).data();
    if (lengths) {
      // Source local rotations along the folded path since the mapped parent, composed.
      for (int t = 0; t < nt; ++t) {
        const int s = plan.source_of[t], p = tgt.parent(t);
        const int sp = p >= 0 ? plan.source_of[p] : -1;
        Quat l = quat_identity();
        if (s >= 0 && sp >= 0) {
          for (int j = s; j != sp && j >= 0; j = src.parent(j)) l = clip.rotation(f, j) * l;
        } else if (s >= 0) {
          const Quat parent_w = p >= 0 ? wt[p] : quat_identity();
          l = quat_inv_mul(parent_w, ws[s]);
        }
        lr[t] = quat_normalize(l);
        wt[t] = (p >= 0 ? wt[p] : quat_identity()) * lr[t];
      }
    } else {
      align_frame(skel, plan, su, ws, ps, wt, lr);
    }
    for (int t = 0; t < nt; ++t) {
      const int s = plan.source_of[t];
      lp[t] = (tgt.parent(t) < 0 && s >= 0) ? ps[s] * rep.scale : skel.offset(t);
    }
    feet.place_root(out.clip, f, ps);
    feet.keep(out.clip, f, ps);
    feet.fix(out.clip, f, ps);
    if (options.measure) measure.frame(out.clip, f, ws, ps);
  }
  if (options.measure) measure.finish(rep, nf);
  out.skeleton = std::move(skel);
  return out;
}

}  // namespace

}  // namespace segue
