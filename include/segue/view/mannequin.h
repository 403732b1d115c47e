#pragma once
// A body for any skeleton (the mannequin), and a check of a body's shape that fails on a broken one.
//
// The mannequin is fitted to the skeleton it is given, not to one rig: the skeleton is mapped onto
// the humanoid definition (retarget/joint_map.h), and only the bones on the paths between mapped
// joints get body parts, sized from the skeleton's own proportions (its height, hip and shoulder
// widths): a torso capsule per spine bone, neck, collars, upper arms, forearms, thighs, shins, a
// hand from the wrist to the fingers' reach, a foot from the heel to the toe tip with its sole on
// the ground, a head from the skull base to the top of the head. Every other bone is folded into
// the part of its nearest body ancestor: twist, roll and share bones, fingers, toes and facial
// bones give no geometry of their own, and a link that only places the body (a root on the floor
// under the hips) gives none at all. A vertex is weighted only to its part's joint and, near the
// ends, to the joint of the part it joins, so no vertex follows a bone far from it.
//
// A skeleton that is not a humanoid (the map fails: animals, props) gets a part per bone instead,
// folding bones too short to see or lying along their parent's, with radii from the bone's
// length and the skeleton's size.
//
// Lengths are the skeleton's units; the body is shaped in the rest pose when it stands (taller
// than 1.2 times its width), else in the given pose (a rig whose bones all rest along one axis).
#include <span>
#include <string>
#include <vector>

#include "segue/clip/clip.h"
#include "segue/clip/skin.h"
#include "segue/math/quat.h"
#include "segue/skeleton/skeleton.h"

namespace segue {

struct MannequinInfo {
  bool humanoid = false;  // shaped by the humanoid map (else a part per bone)
  double height = 0;      // the body's height in the pose it was shaped in, length units
  int parts = 0;          // body parts made
  int folded = 0;         // joints folded into a parent's part (no geometry of their own)
};

// `handle` (or -1): a joint that is not part of the body (a motionless root under a travelling
// body): it and its link to the body get no part. `info`: what was made, when not null.
Body make_mannequin_body(const Skeleton& s, std::span<const Quat> pose_locals, int handle = -1, MannequinInfo* info = nullptr);

// The joint that carries the body across the ground: joint 0 if it moves (1 cm or more over the
// clip), else its child that moves most (Bandai's joint_Root stays at the origin under Hips).
int travelling_joint(const Skeleton& s, const Clip& clip);

// The mannequin for a motion: shaped in the rig's neutral pose (retarget.h neutral_pose) when its
// rest does not stand, with a motionless joint 0 under a travelling body as the handle. What the
// viewer, `segue render` and every .glb/.blend export draw for a skeleton without a mesh.
Body mannequin_for_motion(const Skeleton& s, const Clip& clip, MannequinInfo* info = nullptr);

// A body's shape on one pose (world rotations and positions of the skeleton's joints, as
// fk_frame gives them), measured against the bones it is skinned to:
//   bone_distance   the farthest any vertex lies from the bones of the joints it is weighted to
//                   (weights of at least 0.1; a joint's bones: to its children and end sites, and
//                   from its parent), over the body's height;
//   edge            the longest triangle edge over the body's height (a vertex pulled away by a
//                   wrong weight makes long thin triangles: spikes);
//   coverage        the share of the bones between two joints the body is weighted to (weight 0.5
//                   or more somewhere; bones 5% of the height or longer) with a vertex within 8%
//                   of the height of their middle: a limb left bare shows up here.
// Cost: O(vertices x bones of a joint + bones x vertices).
struct BodyShape {
  double height = 0;
  double bone_distance = 0, edge = 0, coverage = 1;
  int worst_vertex = -1, worst_joint = -1;  // of bone_distance: the vertex, and the joint whose bones it is far from
};
BodyShape measure_body_shape(const Skeleton& s, const Body& body, std::span<const Quat> world_rotations, std::span<const Vec3> world_positions);

}  // namespace segue
