#include "segue/view/scene.h"

#include <algorithm>
#include <cmath>

#include "segue/clip/edit.h"
#include "segue/clip/fk.h"
#include "segue/clip/contacts.h"
#include "segue/clip/units.h"
#include "segue/retarget/definition.h"
#include "segue/retarget/joint_map.h"
#include "segue/retarget/retarget.h"

#include <optional>

namespace segue {

Color character_color(int i) {
  static const Color palette[] = {{0.90f, 0.45f, 0.20f, 1}, {0.20f, 0.50f, 0.90f, 1}, {0.30f, 0.70f, 0.30f, 1}, {0.75f, 0.30f, 0.70f, 1}, {0.85f, 0.70f, 0.15f, 1}};
  return palette[static_cast<std::size_t>(((i % 5) + 5) % 5)];
}

Character Character::make(std::string name, Skeleton skeleton, Clip clip, Color color, std::vector<SkinnedMesh> meshes) {
  Character c;
  c.name = std::move(name);
  c.skeleton = std::move(skeleton);
  c.clip = std::move(clip);
  c.color = color;
  // Everything is drawn in metres: the file's unit is guessed from the rest height (a person of
  // 1.2-2.3 in metres, centimetres or inches; anything else is scaled to 1.7 m).
  const double h = rest_height(c.skeleton) > 0 ? rest_height(c.skeleton) : 1.0;
  const double unit = guess_metres_per_unit(c.skeleton);
  c.source_metres_per_unit = unit;
  if (unit != 1.0) {
    c.skeleton = skeleton_scaled(c.skeleton, unit);
    clip_scale(c.clip, unit);
  }
  c.height = h * unit;
  c.metres_per_unit = 1.0;
  c.own_meshes = !meshes.empty();
  c.rest = rest_positions(c.skeleton);
  int hips = 0;
  std::optional<JointMap> map;
  if (auto def = find_definition("humanoid")) {
    if (auto m = map_joints(c.skeleton, &c.clip, *def)) {
      map = std::move(m).value();
      const int lf = def->find("LeftFoot"), rf = def->find("RightFoot"), hp = def->find("Hips");
      if (lf >= 0) c.feet[0] = map->joints[static_cast<std::size_t>(lf)].source;
      if (rf >= 0) c.feet[1] = map->joints[static_cast<std::size_t>(rf)].source;
      if (hp >= 0 && map->joints[static_cast<std::size_t>(hp)].source >= 0) hips = map->joints[static_cast<std::size_t>(hp)].source;
    }
  }
  // The travelling joint: joint 0 if it moves (more than 1 cm over the clip), else its child that
  // moves most.
  const auto travel = [&](int j) {
    double most = 0;
    for (int f = 1; f < c.clip.num_frames(); ++f) most = std::max(most, length(c.clip.translation(f, j) - c.clip.translation(0, j)));
    return most;
  };
  if (c.skeleton.num_joints() > 1 && travel(0) < 0.01) {
    double best = 0.01;
    for (int j = 1; j < c.skeleton.num_joints(); ++j)
      if (c.skeleton.parent(j) == 0)
        if (const double t = travel(j); t > best) {
          best = t;
          c.body = j;
        }
  }
  const int handle = c.body != 0 ? 0 : -1;
  if (meshes.empty()) {
    // The mannequin, shaped in the rig's neutral pose when its rest does not stand like a body
    // (Bandai's bones all rest along +X).
    const std::vector<Quat> neutral = c.clip.num_frames() > 0 ? neutral_pose(c.skeleton, c.clip, hips) : std::vector<Quat>{};
    Body b = make_mannequin_body(c.skeleton, neutral, handle);
    meshes = std::move(b.meshes);
    c.bind = std::move(b.bind_rotations);
    c.rest = std::move(b.bind_positions);
  } else if (unit != 1.0) {
    for (SkinnedMesh& m : meshes) scale_mesh(m, unit);
  }
  c.meshes = std::make_shared<const std::vector<SkinnedMesh>>(std::move(meshes));
  if (c.feet[0] >= 0 && c.feet[1] >= 0 && c.clip.num_frames() > 0)
    c.contacts = foot_contacts(c.skeleton, c.clip, c.feet[0], c.feet[1]);
  return c;
}

Vec3 Character::body_position(int frame) const {
  if (clip.num_frames() == 0) return offset;
  const int f = std::clamp(frame, 0, clip.num_frames() - 1);
  Vec3 p = clip.translation(f, body);
  if (body != 0) p = clip.translation(f, 0) + quat_rotate(clip.rotation(f, 0), p);  // body is a child of joint 0
  return p + offset;
}

int Character::frame_at(double seconds) const {
  if (clip.num_frames() == 0) return 0;
  const double f = std::floor(seconds / clip.frame_time() + 1e-6);
  return static_cast<int>(std::clamp(f, 0.0, static_cast<double>(clip.num_frames() - 1)));
}

std::vector<Vec3> joint_positions(const Character& c, int frame) {
  const int J = c.skeleton.num_joints();
  std::vector<Vec3> p(static_cast<std::size_t>(J));
  if (c.clip.num_frames() == 0) {
    for (int j = 0; j < J; ++j) p[static_cast<std::size_t>(j)] = (c.skeleton.parent(j) >= 0 ? p[static_cast<std::size_t>(c.skeleton.parent(j))] : Vec3{}) + c.skeleton.offset(j);
  } else {
    std::vector<Quat> r(static_cast<std::size_t>(J));
    const int f = std::clamp(frame, 0, c.clip.num_frames() - 1);
    fk_frame(c.skeleton, c.clip.rotations(f), c.clip.translations(f), r, p);
  }
  for (auto& q : p) q = q + c.offset;
  return p;
}

DrawList build_draw_list(const std::vector<Character>& cs, const std::vector<int>& frames, const SceneOptions& o) {
  DrawList d;
  d.lit = o.mode == RenderMode::Solid;
  bool first = true;
  const auto grow = [&](const Vec3& p) {
    if (first) {
      d.lo = d.hi = p;
      first = false;
    }
    d.lo = {std::min(d.lo.x, p.x), std::min(d.lo.y, p.y), std::min(d.lo.z, p.z)};
    d.hi = {std::max(d.hi.x, p.x), std::max(d.hi.y, p.y), std::max(d.hi.z, p.z)};
  };
  if (!cs.empty()) d.grid_step = 1.0 / cs.front().metres_per_unit;
  for (std::size_t ci = 0; ci < cs.size(); ++ci) {
    const Character& c = cs[ci];
    const int f = ci < frames.size() ? std::clamp(frames[ci], 0, std::max(0, c.clip.num_frames() - 1)) : 0;
    const auto p = joint_positions(c, f);
    const Skeleton& s = c.skeleton;
    const double H = c.height;
    const bool solid = o.mode == RenderMode::Solid;
    const auto radius_of = [&](double len) { return solid ? std::clamp(0.16 * len, 0.012 * H, 0.035 * H) : 0.006 * H; };
    const auto color_of = [&](int joint) { return static_cast<int>(ci) == o.highlight_character && joint == o.highlight_joint ? o.highlight : c.color; };
    std::vector<double> joint_r(static_cast<std::size_t>(s.num_joints()), solid ? 0.012 * H : 0.012 * H);
    const auto add_bone = [&](const Vec3& a, const Vec3& b, int joint, int radius_joint) {
      const double len = length(b - a);
      if (len < 0.005 * H) return;
      const double r = radius_of(len);
      d.bones.push_back({a, b, static_cast<float>(r), color_of(joint)});
      if (solid) joint_r[static_cast<std::size_t>(radius_joint)] = std::max(joint_r[static_cast<std::size_t>(radius_joint)], r);
    };
    // A joint's bone runs from its parent to it (what selecting the joint highlights).
    // A motionless joint 0 under a travelling body (Bandai's joint_Root at the origin) is a handle,
    // not a bone: neither it nor its link to the body is drawn.
    const bool handle = c.body != 0;
    if (solid && o.body && c.meshes && !c.meshes->empty() && c.clip.num_frames() > 0) {
      // The skinned body, and the skeleton as lines over it when asked.
      std::vector<Quat> wr(static_cast<std::size_t>(s.num_joints()));
      std::vector<Vec3> wp(static_cast<std::size_t>(s.num_joints()));
      fk_frame(s, c.clip.rotations(f), c.clip.translations(f), wr, wp);
      for (Vec3& q : wp) q = q + c.offset;
      DrawList::Skin sk{c.meshes, {}, color_of(-2)};
      skin_palette(wr, wp, c.rest, sk.palette, c.bind);
      d.skins.push_back(std::move(sk));
      for (int j = 0; j < s.num_joints(); ++j) grow(p[static_cast<std::size_t>(j)]);
      for (int j = 1; j < s.num_joints(); ++j)
        if (const int pj = s.parent(j); pj >= 0 && !(handle && pj == 0)) {
          const Vec3 a = p[static_cast<std::size_t>(pj)], b = p[static_cast<std::size_t>(j)];
          const double len = length(b - a);
          if (len >= 0.005 * H) d.shadow_bones.push_back({a, b, static_cast<float>(std::clamp(0.25 * len, 0.02 * H, 0.06 * H)), c.color});
        }
      if (o.skeleton)
        for (int j = 1; j < s.num_joints(); ++j)
          if (s.parent(j) >= 0 && !(handle && s.parent(j) == 0))
            d.overlay.push_back({p[static_cast<std::size_t>(s.parent(j))], p[static_cast<std::size_t>(j)], j == o.highlight_joint && static_cast<int>(ci) == o.highlight_character ? o.highlight : Color{0.1f, 0.1f, 0.12f, 1}});
      if (static_cast<int>(ci) == o.highlight_character && o.highlight_joint >= 0 && o.highlight_joint < s.num_joints())
        d.balls.push_back({p[static_cast<std::size_t>(o.highlight_joint)], static_cast<float>(0.02 * H), o.highlight});
    } else {
    for (int j = 1; j < s.num_joints(); ++j)
      if (s.parent(j) >= 0 && !(handle && s.parent(j) == 0)) add_bone(p[static_cast<std::size_t>(s.parent(j))], p[static_cast<std::size_t>(j)], j, s.parent(j));
    if (!s.end_sites().empty() && c.clip.num_frames() > 0) {
      std::vector<Quat> wr(static_cast<std::size_t>(s.num_joints()));
      std::vector<Vec3> wp(static_cast<std::size_t>(s.num_joints()));
      std::vector<Vec3> ends(s.end_sites().size());
      fk_frame(s, c.clip.rotations(f), c.clip.translations(f), wr, wp);
      fk_end_sites(s, wr, wp, ends);
      for (std::size_t e = 0; e < ends.size(); ++e) {
        const int par = s.end_sites()[e].parent;
        if (handle && par == 0) continue;
        add_bone(p[static_cast<std::size_t>(par)], ends[e] + c.offset, par, par);
        grow(ends[e] + c.offset);
      }
    }
    for (int j = handle ? 1 : 0; j < s.num_joints(); ++j) {
      const Color col = color_of(j);
      const Color lighter{std::min(1.0f, col.r * 0.6f + 0.4f), std::min(1.0f, col.g * 0.6f + 0.4f), std::min(1.0f, col.b * 0.6f + 0.4f), col.a};
      d.balls.push_back({p[static_cast<std::size_t>(j)], static_cast<float>(solid ? joint_r[static_cast<std::size_t>(j)] : 0.012 * H), solid ? col : lighter});
      grow(p[static_cast<std::size_t>(j)]);
    }
    }
    if (o.contacts && !c.contacts.empty())
      for (int side = 0; side < 2; ++side)
        if (c.feet[side] >= 0 && (c.contacts[static_cast<std::size_t>(f)] >> side) & 1) {
          const Vec3 q = p[static_cast<std::size_t>(c.feet[side])];
          d.balls.push_back({Vec3{q.x, 0.004 * H, q.z}, static_cast<float>(0.03 * H), Color{0.15f, 0.85f, 0.35f, 1}});
        }
    if (o.trajectory && c.clip.num_frames() > 1) {
      const Color tc{c.color.r * 0.7f, c.color.g * 0.7f, c.color.b * 0.7f, 1};
      const int step = std::max(1, c.clip.num_frames() / 2000);
      for (int k = step; k < c.clip.num_frames(); k += step) {
        const Vec3 a = c.body_position(k - step), b = c.body_position(k);
        d.lines.push_back({Vec3{a.x, 0.002 * H, a.z}, Vec3{b.x, 0.002 * H, b.z}, tc});
        grow(Vec3{b.x, 0, b.z});  // the grid covers the whole path
      }
    }
  }
  return d;
}

}  // namespace segue
