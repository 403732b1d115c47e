#pragma once
// Mirroring a motion across the body's sagittal plane (left and right exchanged): what Unreal's
// Pose Search and Holden's Motion-Matching do to double their data. Not a name swap: every pose
// is reflected.
//
// Conventions: a skeleton's rest frames are world-aligned (a joint's local rotation is identity at
// rest and its rest offset is in the parent's axes, as in BVH and every segue definition), so the
// reflection M (one world axis negated) acts on each joint alone:
//   rotation    q' of the joint's partner = M q M, as a quaternion (w, x, y, z) with the two
//               components of the axes other than the mirror axis negated (mirror axis x:
//               (w, x, -y, -z));
//   translation t' of the partner = M t (the mirror axis's component negated; the root's path
//               is reflected too, so a left turn becomes a right turn of the same angle).
// Partners: joints whose names differ only by side (normalize_joint_name: LeftUpLeg/RightUpLeg,
// L_Thigh/R_Thigh, lfemur/rfemur); centre joints are their own partners.
#include <vector>

#include "segue/base/error.h"
#include "segue/clip/clip.h"
#include "segue/skeleton/skeleton.h"

namespace segue {

struct MirrorMap {
  std::vector<int> partner;  // per joint: the joint it becomes (itself for centre joints)
  int axis = 0;              // the world axis the reflection negates: 0 x, 1 y, 2 z
  int pairs = 0;             // left/right pairs found
};

// Errors: no left/right pairs, a sided joint without its partner, or a rest pose whose left-right
// direction is not along a world axis (a reflection would then tilt the body).
Result<MirrorMap> mirror_map(const Skeleton& skeleton);

// The clip reflected through `map` (same skeleton, frames and frame time). Mirroring twice gives the
// clip back exactly (up to the sign of each quaternion, which is kept).
Clip mirror_clip(const Clip& clip, const MirrorMap& map);

// Foot contact bits per frame (bit 0 left, bit 1 right) with the feet exchanged.
inline std::uint8_t mirror_contacts(std::uint8_t bits) { return static_cast<std::uint8_t>(((bits & 1) << 1) | ((bits >> 1) & 1) | (bits & ~3u)); }

}  // namespace segue
