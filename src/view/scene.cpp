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
#include "segue/view/mannequin.h"

#include <optional>

namespace segue {

Color character_color(int i) {
  static const Color palette[] = {
      {0.90f, 0.45f, 0.20f, 1}, {0.20f, 0.50f, 0.90f, 1}, {0.30f, 0.70f, 0.30f, 1}, {0.75f, 0.30f, 0.70f, 1}, {0.85f, 0.70f, 0.15f, 1}};
  return palette[((i % 5) + 5) % 5];
}

Character Character::make(std::string name, Skeleton skeleton, Clip clip, Color color, std::vector<SkinnedMesh> meshes) {
  Character c;
  c.name = std::move(name);
  c.skeleton = std::move(skeleton);
  c.clip = std::move(clip);
  c.color = color;
  // Everything is drawn in metres: the file's unit is guessed from the height the body stands at
  // (a person of 1.0-2.4 in metres, centimetres or inches; anything else is scaled to 1.7 m).
  const double stand = standing_height(c.skeleton, c.clip);
  const double h = stand > 0 ? stand : 1.0;
  const double unit = metres_per_unit_of_height(stand);
  c.source_metres_per_unit = unit;
  if (unit != 1.0) {
    c.skeleton = skeleton_scaled(c.skeleton, unit);
    clip_scale(c.clip, unit);
  }
  c.height = h * unit;
  c.metres_per_unit = 1.0;
  c.own_meshes = !meshes.empty();
  c.rest = rest_positions(c.skeleton);
  if (auto def = find_definition("humanoid")) {
    const BodyJoints b = find_body_joints(c.skeleton, &c.clip, *def);
    c.feet[0] = b.left_foot;
    c.feet[1] = b.right_foot;
  }
  c.body = travelling_joint(c.skeleton, c.clip);
  if (meshes.empty()) {
    // The mannequin (view/mannequin.h), shaped in the rig's neutral pose when its rest does not
    // stand like a body (Bandai's bones all rest along +X).
    Body b = mannequin_for_motion(c.skeleton, c.clip);
    meshes = std::move(b.meshes);
    c.bind = std::move(b.bind_rotations);
    c.rest = std::move(b.bind_positions);
  } else if (unit != 1.0) {
    for (SkinnedMesh& m : meshes) scale_mesh(m, unit);
  }
  // The body reaches past its joints (the top of the head, the soles): its height is the taller
  // of the joints' and the mesh's as bound, so cameras and sizes fit what is drawn.
  double lo = 1e300, hi = -1e300;
  for (const SkinnedMesh& m : meshes)
    for (const Vec3& p : m.positions) lo = std::min(lo, p.y), hi = std::max(hi, p.y);
  if (hi > lo) c.height = std::max(c.height, hi - lo);
  c.meshes = std::make_shared<const std::vector<SkinnedMesh>>(std::move(meshes));
  if (c.feet[0] >= 0 && c.feet[1] >= 0 && c.clip.num_frames() > 0) c.contacts = foot_contacts(c.skeleton, c.clip, c.feet[0], c.feet[1]);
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
    for (int j = 0; j < J; ++j) p[j] = (c.skeleton.parent(j) >= 0 ? p[c.skeleton.parent(j)] : Vec3{}) + c.skeleton.offset(j);
  } else {
    std::vector<Quat> r(static_cast<std::size_t>(J));
    const int f = std::clamp(frame, 0, c.clip.num_frames() - 1);
    fk_frame(c.skeleton, c.clip.rotations(f), c.clip.translations(f), r, p);
  }
  for (auto& q : p) q = q + c.offset;
  return p;
}

namespace {

// One character's frame in a draw list: its pose (forward kinematics once, world rotations and
// positions with the character's offset) and the shapes made from it.
class CharacterShapes {
 public:
  // `first`: no point has grown the list's bounds yet (shared by every character of the list).
  CharacterShapes(DrawList& d, bool& first, const Character& c, int index, int frame, const SceneOptions& o)
      : d_(d), first_(first), c_(c), s_(c.skeleton), o_(o), index_(index), f_(frame), H_(c.height), solid_(o.mode == RenderMode::Solid), handle_(c.body != 0) {
    const int J = s_.num_joints();
    wr_.resize(J);
    p_.resize(J);
    if (c.clip.num_frames() == 0) {
      for (int j = 0; j < J; ++j) p_[j] = (s_.parent(j) >= 0 ? p_[s_.parent(j)] : Vec3{}) + s_.offset(j);
    } else {
      fk_frame(s_, c.clip.rotations(f_), c.clip.translations(f_), wr_, p_);
    }
    for (Vec3& q : p_) q = q + c.offset;
  }
  // A joint's bone runs from its parent to it (what selecting the joint highlights). A motionless
  // joint 0 under a travelling body (Bandai's joint_Root at the origin) is a handle, not a bone:
  // neither it nor its link to the body is drawn.
  bool drawn_link(int j) const { return s_.parent(j) >= 0 && !(handle_ && s_.parent(j) == 0); }

  // The skinned body, its shadow as capsules, and the skeleton as lines over it when asked.
  void skinned() {
    DrawList::Skin sk{c_.meshes, {}, color_of(-2), highlighted(-2) ? 0.5f : 0.0f};
    skin_palette(wr_, p_, c_.rest, sk.palette, c_.bind);
    d_.skins.push_back(std::move(sk));
    for (int j = 0; j < s_.num_joints(); ++j) grow(p_[j]);
    for (int j = 1; j < s_.num_joints(); ++j)
      if (drawn_link(j)) {
        const Vec3 a = p_[s_.parent(j)], b = p_[j];
        const double len = length(b - a);
        if (len >= 0.005 * H_) d_.shadow_bones.push_back({a, b, static_cast<float>(std::clamp(0.25 * len, 0.02 * H_, 0.06 * H_)), c_.color});
      }
    if (o_.skeleton)
      for (int j = 1; j < s_.num_joints(); ++j)
        if (drawn_link(j)) d_.overlay.push_back({p_[s_.parent(j)], p_[j], highlighted(j) ? o_.highlight : Color{0.1f, 0.1f, 0.12f, 1}});
    if (index_ == o_.highlight_character && o_.highlight_joint >= 0 && o_.highlight_joint < s_.num_joints())
      d_.balls.push_back({p_[o_.highlight_joint], static_cast<float>(0.02 * H_), o_.highlight});
  }

  // Capsules and joint balls (solid), or thin lines and small balls (wire).
  void capsules() {
    std::vector<double> joint_r(s_.num_joints(), 0.012 * H_);
    const auto add_bone = [&](const Vec3& a, const Vec3& b, int joint, int radius_joint) {
      const double len = length(b - a);
      if (len < 0.005 * H_) return;
      const double r = solid_ ? std::clamp(0.16 * len, 0.012 * H_, 0.035 * H_) : 0.006 * H_;
      d_.bones.push_back({a, b, static_cast<float>(r), color_of(joint)});
      if (solid_) joint_r[radius_joint] = std::max(joint_r[radius_joint], r);
    };
    for (int j = 1; j < s_.num_joints(); ++j)
      if (drawn_link(j)) add_bone(p_[s_.parent(j)], p_[j], j, s_.parent(j));
    if (!s_.end_sites().empty() && c_.clip.num_frames() > 0) {
      std::vector<Vec3> ends(s_.end_sites().size());
      fk_end_sites(s_, wr_, p_, ends);  // p_ carries the offset, so the ends do too
      for (std::size_t e = 0; e < ends.size(); ++e) {
        const int par = s_.end_sites()[e].parent;
        if (handle_ && par == 0) continue;
        add_bone(p_[par], ends[e], par, par);
        grow(ends[e]);
      }
    }
    for (int j = handle_ ? 1 : 0; j < s_.num_joints(); ++j) {
      const Color col = color_of(j);
      const Color lighter{std::min(1.0f, col.r * 0.6f + 0.4f), std::min(1.0f, col.g * 0.6f + 0.4f), std::min(1.0f, col.b * 0.6f + 0.4f), col.a};
      d_.balls.push_back({p_[j], static_cast<float>(solid_ ? joint_r[j] : 0.012 * H_), solid_ ? col : lighter});
      grow(p_[j]);
    }
  }

  // A disc under each foot in contact on this frame.
  void contacts() {
    for (int side = 0; side < 2; ++side)
      if (c_.feet[side] >= 0 && (c_.contacts[f_] >> side) & 1) {
        const Vec3 q = p_[c_.feet[side]];
        d_.balls.push_back({Vec3{q.x, 0.004 * H_, q.z}, static_cast<float>(0.03 * H_), Color{0.15f, 0.85f, 0.35f, 1}});
      }
  }

  // The body's path over the whole clip, on the ground (at most 2,000 segments).
  void trajectory() {
    const Color tc{c_.color.r * 0.7f, c_.color.g * 0.7f, c_.color.b * 0.7f, 1};
    const int step = std::max(1, c_.clip.num_frames() / 2000);
    for (int k = step; k < c_.clip.num_frames(); k += step) {
      const Vec3 a = c_.body_position(k - step), b = c_.body_position(k);
      d_.lines.push_back({Vec3{a.x, 0.002 * H_, a.z}, Vec3{b.x, 0.002 * H_, b.z}, tc});
      grow(Vec3{b.x, 0, b.z});  // the grid covers the whole path
    }
  }

 private:
  bool highlighted(int joint) const { return index_ == o_.highlight_character && joint == o_.highlight_joint; }
  Color color_of(int joint) const { return highlighted(joint) ? o_.highlight : c_.color; }
  void grow(const Vec3& p) {
    if (first_) {
      d_.lo = d_.hi = p;
      first_ = false;
    }
    d_.lo = {std::min(d_.lo.x, p.x), std::min(d_.lo.y, p.y), std::min(d_.lo.z, p.z)};
    d_.hi = {std::max(d_.hi.x, p.x), std::max(d_.hi.y, p.y), std::max(d_.hi.z, p.z)};
  }

  DrawList& d_;
  bool& first_;
  const Character& c_;
  const Skeleton& s_;
  const SceneOptions& o_;
  const int index_, f_;
  const double H_;
  const bool solid_, handle_;
  std::vector<Quat> wr_;
  std::vector<Vec3> p_;
};

}  // namespace

DrawList build_draw_list(const std::vector<Character>& cs, const std::vector<int>& frames, const SceneOptions& o) {
  DrawList d;
  d.lit = o.mode == RenderMode::Solid;
  if (!cs.empty()) d.grid_step = 1.0 / cs.front().metres_per_unit;
  bool first = true;
  for (std::size_t ci = 0; ci < cs.size(); ++ci) {
    const Character& c = cs[ci];
    const int f = ci < frames.size() ? std::clamp(frames[ci], 0, std::max(0, c.clip.num_frames() - 1)) : 0;
    CharacterShapes shapes(d, first, c, static_cast<int>(ci), f, o);
    if (o.mode == RenderMode::Solid && o.body && c.meshes && !c.meshes->empty() && c.clip.num_frames() > 0) {
      shapes.skinned();
    } else {
      shapes.capsules();
    }
    if (o.contacts && !c.contacts.empty()) shapes.contacts();
    if (o.trajectory && c.clip.num_frames() > 1) shapes.trajectory();
  }
  return d;
}

}  // namespace segue
