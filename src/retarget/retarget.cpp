#include "segue/retarget/retarget.h"

#include "segue/clip/ik.h"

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

}  // namespace

RetargetPlan plan_retarget(const Skeleton& target, std::vector<int> source_of, const std::vector<int>& preferred_aim, std::vector<int> leg,
                           const std::vector<int>& key, std::vector<int> anchor, std::vector<int> contacts) {
  const int n = target.num_joints();
  RetargetPlan p;
  p.source_of = std::move(source_of);
  p.leg = std::move(leg);
  for (int a : anchor)
    if (a >= 0 && p.source_of[static_cast<std::size_t>(a)] >= 0) p.anchor.push_back(a);
  for (int c : contacts)
    if (c >= 0 && p.source_of[static_cast<std::size_t>(c)] >= 0) p.contacts.push_back(c);
  p.aim.assign(static_cast<std::size_t>(n), -1);
  p.second.assign(static_cast<std::size_t>(n), -1);
  // The mapped frontier below each joint: mapped descendants reached through unmapped joints only.
  std::vector<std::vector<int>> frontier(static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j) {
    if (p.source_of[static_cast<std::size_t>(j)] < 0) continue;
    for (int a = target.parent(j); a >= 0; a = target.parent(a)) {
      frontier[static_cast<std::size_t>(a)].push_back(j);
      if (p.source_of[static_cast<std::size_t>(a)] >= 0) break;
    }
  }
  for (int j = 0; j < n; ++j) {
    auto& f = frontier[static_cast<std::size_t>(j)];
    if (p.source_of[static_cast<std::size_t>(j)] < 0 || f.empty()) continue;
    int aim = f.front();
    const int pref = preferred_aim.empty() ? -1 : preferred_aim[static_cast<std::size_t>(j)];
    for (int c : f) {
      // The frontier joint through which the preferred aim is reached (or the aim itself).
      for (int x = pref; x >= 0 && x != j; x = target.parent(x))
        if (x == c) aim = c;
    }
    p.aim[static_cast<std::size_t>(j)] = aim;
    const Vec3 av = rest_path(target, j, aim);
    if (!key.empty())
      std::stable_sort(f.begin(), f.end(), [&key](int a, int b) { return key[static_cast<std::size_t>(a)] < key[static_cast<std::size_t>(b)]; });
    for (int c : f)
      if (c != aim && independent(av, rest_path(target, j, c))) {
        p.second[static_cast<std::size_t>(j)] = c;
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
    key[static_cast<std::size_t>(t)] = static_cast<int>(d);
    src[static_cast<std::size_t>(t)] = source_map.joints[d].source;
    if (const int a = def.joints[d].aim; a >= 0) aim[static_cast<std::size_t>(t)] = target_map.joints[static_cast<std::size_t>(a)].source;
  }
  for (int d : def.leg)
    if (const int t = target_map.joints[static_cast<std::size_t>(d)].source; t >= 0) leg.push_back(t);
  std::vector<int> anchor, contacts;
  for (int d : def.root_anchor)
    if (const int t = target_map.joints[static_cast<std::size_t>(d)].source; t >= 0) anchor.push_back(t);
  for (int d : def.contacts)
    if (const int t = target_map.joints[static_cast<std::size_t>(d)].source; t >= 0) contacts.push_back(t);
  return plan_retarget(target, std::move(src), aim, std::move(leg), key, std::move(anchor), std::move(contacts));
}

// Why one long function (238 lines): issue 12 replaces this algorithm (rest maps to rest through a
// shared match pose, twist kept); it is cut at its stages then, not before.
Result<Retargeted> retarget(const Skeleton& src, const Clip& clip, const Skeleton& tgt, const RetargetPlan& plan, const RetargetOptions& options) {
  const RetargetMethod method = options.method;
  const bool measure = options.measure;
  const int nt = tgt.num_joints(), ns = src.num_joints(), nf = clip.num_frames();
  if (static_cast<int>(plan.source_of.size()) != nt) return Error("retarget plan does not fit the target skeleton");
  if (clip.num_joints() != ns) return Error("clip does not fit the source skeleton");
  int root_t = -1;
  for (int t = 0; t < nt; ++t)
    if (plan.source_of[static_cast<std::size_t>(t)] >= ns) return Error("retarget plan names a source joint the source lacks");
  for (int t = 0; t < nt && root_t < 0; ++t)
    if (plan.source_of[static_cast<std::size_t>(t)] >= 0) root_t = t;
  if (root_t < 0) return Error("no target joint is mapped to the source");

  Retargeted out;
  RetargetReport& rep = out.report;
  rep.target_joints = nt;
  rep.source_joints = ns;
  for (int s : plan.source_of) rep.mapped += s >= 0;

  // Root scale from the leg: target path length over the mapped source path length.
  double lt = 0, ls = 0;
  for (std::size_t i = 1; i < plan.leg.size(); ++i) {
    const int a = plan.leg[i - 1], b = plan.leg[i];
    const int sa = plan.source_of[static_cast<std::size_t>(a)], sb = plan.source_of[static_cast<std::size_t>(b)];
    if (sa < 0 || sb < 0) continue;
    lt += path_length(tgt, a, b);
    ls += path_length(src, sa, sb);
  }
  rep.scale = (lt > 0 && ls > 0) ? lt / ls : 1.0;

  // Lengths keeps the source's rest directions with the target's bone lengths.
  Skeleton skel = tgt;
  if (method == RetargetMethod::Lengths) {
    SkeletonBuilder b;
    for (int t = 0; t < nt; ++t) {
      Vec3 off = tgt.offset(t);
      const int s = plan.source_of[static_cast<std::size_t>(t)], p = tgt.parent(t);
      const int sp = p >= 0 ? plan.source_of[static_cast<std::size_t>(p)] : -1;
      if (s >= 0 && sp >= 0) off = normalize(rest_path(src, sp, s), normalize(off)) * length(tgt.offset(t));
      b.add_joint(tgt.name(t), p, off, tgt.layout(t));
    }
    for (const EndSite& e : tgt.end_sites()) b.add_end_site(e.parent, e.offset, e.slot);
    skel = std::move(b.build()).value();
  }

  // Per-joint constants at the source's rest pose (all source rotations identity).
  std::vector<Vec3> src_rest(static_cast<std::size_t>(ns));
  {
    std::vector<Quat> r(static_cast<std::size_t>(ns), quat_identity()), wr(r.size());
    std::vector<Vec3> t(src.offsets().begin(), src.offsets().end());
    fk_frame(src, r, t, wr, src_rest);
  }
  std::vector<Quat> C(static_cast<std::size_t>(nt), quat_identity());
  std::vector<Vec3> aim_rest(static_cast<std::size_t>(nt)), second_rest(static_cast<std::size_t>(nt));
  // A source bone of zero length (the CMU BVH puts Neck on Spine1) has no direction to follow:
  // such joints are driven like leaves (source rotation times the rest offset).
  std::vector<int> aim = plan.aim, second = plan.second;
  double src_size = 0;
  for (int j = 0; j < ns; ++j) src_size = std::max(src_size, length(src_rest[static_cast<std::size_t>(j)] - src_rest[0]));
  for (int t = 0; t < nt; ++t) {
    const auto ut = static_cast<std::size_t>(t);
    const int s = plan.source_of[ut];
    if (s < 0) continue;
    auto degenerate = [&](int d) {
      return d >= 0 && length(src_rest[static_cast<std::size_t>(plan.source_of[static_cast<std::size_t>(d)])] - src_rest[static_cast<std::size_t>(s)]) <= 1e-9 * src_size;
    };
    if (degenerate(second[ut])) second[ut] = -1;
    if (degenerate(aim[ut])) {
      aim[ut] = second[ut];
      second[ut] = -1;
    }
  }
  for (int t = 0; t < nt; ++t) {
    const auto ut = static_cast<std::size_t>(t);
    const int s = plan.source_of[ut];
    if (s < 0) continue;
    if (aim[ut] >= 0) {
      aim_rest[ut] = rest_path(skel, t, aim[ut]);
      const Vec3 a_src = src_rest[static_cast<std::size_t>(plan.source_of[static_cast<std::size_t>(aim[ut])])] - src_rest[static_cast<std::size_t>(s)];
      C[ut] = quat_between(normalize(aim_rest[ut], {0, 1, 0}), normalize(a_src, {0, 1, 0}));
    } else {
      for (int a = tgt.parent(t); a >= 0; a = tgt.parent(a))
        if (plan.source_of[static_cast<std::size_t>(a)] >= 0) {
          C[ut] = C[static_cast<std::size_t>(a)];
          break;
        }
    }
    if (second[ut] >= 0) second_rest[ut] = rest_path(skel, t, second[ut]);
  }

  // The source's ground: the lowest any contact joint gets in the clip.
  double ground = 0;
  if (options.keep_feet && !plan.contacts.empty()) {
    ground = 1e300;
    std::vector<Quat> r(static_cast<std::size_t>(ns));
    std::vector<Vec3> q(static_cast<std::size_t>(ns));
    for (int f = 0; f < nf; ++f) {
      fk_frame(src, clip.rotations(f), clip.translations(f), r, q);
      for (int c : plan.contacts) ground = std::min(ground, q[static_cast<std::size_t>(plan.source_of[static_cast<std::size_t>(c)])].y);
    }
  }
  out.clip = Clip(nt, nf, clip.frame_time());
  std::vector<Quat> ws(static_cast<std::size_t>(ns)), wt(static_cast<std::size_t>(nt));
  std::vector<Vec3> ps(static_cast<std::size_t>(ns)), pt(static_cast<std::size_t>(nt));
  std::vector<Vec3> prev_foot(plan.contacts.size());
  auto smooth = [](double lo, double hi, double x) {  // 1 at or below lo, 0 at or above hi
    const double t = std::clamp((hi - x) / (hi - lo), 0.0, 1.0);
    return t * t * (3 - 2 * t);
  };
  // Two-bone IK toward the scaled source height of each planted contact joint (see RetargetOptions).
  auto fix_feet_ik = [&](int f, const std::vector<Vec3>& src_pos) {
    std::vector<double> weight(plan.contacts.size(), 0.0);
    for (std::size_t k = 0; k < plan.contacts.size(); ++k) {
      const Vec3 sp = src_pos[static_cast<std::size_t>(plan.source_of[static_cast<std::size_t>(plan.contacts[k])])];
      const double speed = f > 0 ? length(Vec3{sp.x - prev_foot[k].x, 0, sp.z - prev_foot[k].z}) / clip.frame_time() : 0.0;
      prev_foot[k] = sp;
      weight[k] = smooth(0.03 * ls, 0.06 * ls, sp.y - ground) * smooth(0.15 * ls, 0.3 * ls, speed);
    }
    // A planted foot the straight leg cannot reach lowers the root first (the other leg then bends).
    fk_frame(skel, out.clip.rotations(f), out.clip.translations(f), wt, pt);
    double drop = 0;
    for (std::size_t k = 0; k < plan.contacts.size(); ++k) {
      const int c = plan.contacts[k], b = tgt.parent(c), a = b >= 0 ? tgt.parent(b) : -1;
      if (a < 0 || weight[k] <= 0) continue;
      const Vec3 sp = src_pos[static_cast<std::size_t>(plan.source_of[static_cast<std::size_t>(c)])];
      const Vec3 hip = pt[static_cast<std::size_t>(a)];
      Vec3 goal = pt[static_cast<std::size_t>(c)];
      goal.y += weight[k] * (sp.y * rep.scale - goal.y);
      const double reach = 0.995 * (length(skel.offset(b)) + length(skel.offset(c)));
      const double horiz2 = (hip.x - goal.x) * (hip.x - goal.x) + (hip.z - goal.z) * (hip.z - goal.z);
      if (length(goal - hip) > reach && reach * reach > horiz2) drop = std::max(drop, weight[k] * ((hip.y - goal.y) - std::sqrt(reach * reach - horiz2)));
    }
    if (drop > 0) {
      for (int t = 0; t < nt; ++t)
        if (tgt.parent(t) < 0) out.clip.translation(f, t).y -= drop;
    }
    for (std::size_t k = 0; k < plan.contacts.size(); ++k) {
      const int c = plan.contacts[k], b = tgt.parent(c), a = b >= 0 ? tgt.parent(b) : -1;
      if (a < 0) continue;
      const Vec3 sp = src_pos[static_cast<std::size_t>(plan.source_of[static_cast<std::size_t>(c)])];
      const double w = weight[k];
      if (w <= 0) continue;
      fk_frame(skel, out.clip.rotations(f), out.clip.translations(f), wt, pt);
      Vec3 goal = pt[static_cast<std::size_t>(c)];
      goal.y += w * (sp.y * rep.scale - goal.y);
      two_bone_ik(skel, out.clip, f, a, b, c, goal, wt, pt);
    }
  };
  std::vector<double> sum(static_cast<std::size_t>(nt), 0.0), worst(static_cast<std::size_t>(nt), 0.0);
  for (int f = 0; f < nf; ++f) {
    fk_frame(src, clip.rotations(f), clip.translations(f), ws, ps);
    Quat* lr = out.clip.rotations(f).data();
    Vec3* lp = out.clip.translations(f).data();
    for (int t = 0; t < nt; ++t) {
      const auto ut = static_cast<std::size_t>(t);
      const int s = plan.source_of[ut], p = tgt.parent(t);
      const Quat parent_w = p >= 0 ? wt[static_cast<std::size_t>(p)] : quat_identity();
      Quat w = parent_w;
      if (s >= 0) {
        const auto us = static_cast<std::size_t>(s);
        if (method == RetargetMethod::Lengths) {
          // Source local rotations along the folded path since the mapped parent, composed.
          const int sp = p >= 0 ? plan.source_of[static_cast<std::size_t>(p)] : -1;
          Quat l = quat_identity();
          for (int j = s; j != sp && j >= 0; j = src.parent(j)) l = clip.rotation(f, j) * l;
          w = sp >= 0 ? parent_w * l : ws[us];
        } else if (aim[ut] >= 0) {
          const Vec3 a_src = ps[static_cast<std::size_t>(plan.source_of[static_cast<std::size_t>(aim[ut])])] - ps[us];
          if (second[ut] >= 0) {
            const Vec3 b_src = ps[static_cast<std::size_t>(plan.source_of[static_cast<std::size_t>(second[ut])])] - ps[us];
            w = independent(a_src, b_src) ? frame_of(a_src, b_src) * quat_conj(frame_of(aim_rest[ut], second_rest[ut])) : ws[us] * C[ut];
          } else {
            w = ws[us] * C[ut];
          }
          const Vec3 cur = quat_rotate(w, aim_rest[ut]);
          w = quat_normalize(quat_between(normalize(cur, {0, 1, 0}), normalize(a_src, {0, 1, 0})) * w);
        } else {
          w = ws[us] * C[ut];
        }
      }
      wt[ut] = w;
      lr[t] = quat_normalize(quat_inv_mul(parent_w, w));
      lp[t] = (p < 0 && s >= 0) ? ps[static_cast<std::size_t>(s)] * rep.scale : skel.offset(t);
    }
    if (!plan.anchor.empty()) {
      // Place the root so the anchors' mean lands on the scaled mean of their sources.
      fk_frame(skel, out.clip.rotations(f), out.clip.translations(f), wt, pt);
      Vec3 want{}, have{};
      for (int a : plan.anchor) {
        want += ps[static_cast<std::size_t>(plan.source_of[static_cast<std::size_t>(a)])] * rep.scale;
        have += pt[static_cast<std::size_t>(a)];
      }
      const double k = 1.0 / static_cast<double>(plan.anchor.size());
      for (int t = 0; t < nt; ++t)
        if (tgt.parent(t) < 0) lp[t] += (want - have) * k;
    }
    if (options.keep_feet && !plan.contacts.empty() && ls > 0) {
      fk_frame(skel, out.clip.rotations(f), out.clip.translations(f), wt, pt);
      const double sigma = 0.03 * ls;
      double num = 0, den = 0;
      for (int c : plan.contacts) {
        const double ys = ps[static_cast<std::size_t>(plan.source_of[static_cast<std::size_t>(c)])].y;
        const double w = std::exp(-std::max(0.0, ys - ground) / sigma) + 1e-12;
        num += w * (ys * rep.scale - pt[static_cast<std::size_t>(c)].y);
        den += w;
      }
      for (int t = 0; t < nt; ++t)
        if (tgt.parent(t) < 0) lp[t].y += num / den;
    }
    if (options.fix_feet && !plan.contacts.empty() && ls > 0) fix_feet_ik(f, ps);
    if (!measure) continue;
    fk_frame(skel, out.clip.rotations(f), out.clip.translations(f), wt, pt);
    for (int t = 0; t < nt; ++t) {
      const auto ut = static_cast<std::size_t>(t);
      if (plan.source_of[ut] < 0 || aim[ut] < 0) continue;
      const Vec3 a = pt[static_cast<std::size_t>(aim[ut])] - pt[ut];
      const Vec3 b = ps[static_cast<std::size_t>(plan.source_of[static_cast<std::size_t>(aim[ut])])] - ps[static_cast<std::size_t>(plan.source_of[ut])];
      const double ang = rad_to_deg(std::atan2(length(cross(a, b)), dot(a, b)));
      sum[ut] += ang;
      worst[ut] = std::max(worst[ut], ang);
    }
  }
  if (measure && nf > 0) {
    double total = 0;
    int count = 0;
    for (int t = 0; t < nt; ++t) {
      const auto ut = static_cast<std::size_t>(t);
      if (plan.source_of[ut] < 0 || aim[ut] < 0) continue;
      rep.bones.push_back({tgt.name(t), sum[ut] / nf, worst[ut]});
      rep.max_deg = std::max(rep.max_deg, worst[ut]);
      total += sum[ut] / nf;
      ++count;
    }
    rep.mean_deg = count ? total / count : 0;
  }
  out.skeleton = std::move(skel);
  return out;
}

}  // namespace segue
