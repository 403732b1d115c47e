#pragma once
// Re-expressing a skeleton and its clips about another rest pose. Skeletons keep every joint's
// rest frame aligned with the world (docs/conventions.md); a pose given as world rotations T
// (per joint, T_j = T_parent * N_j for local rotations N) becomes the new rest:
//   offset'_j = T_parent(j) offset_j,   L'_j(t) = T_parent(j) L_j(t) T_j^-1,   t'_j = T_parent(j) t_j
// World positions are unchanged on every frame; world rotations become W'_j = W_j T_j^-1, so the
// pose T itself reads as all-identity. The same change folds a bind pose's joint orientations
// (FBX, glTF) into segue's identity rest frames.
#include <span>
#include <vector>

#include "segue/clip/clip.h"
#include "segue/skeleton/skeleton.h"

namespace segue {

// World rotations of the pose whose local rotations are `locals` (one per joint).
std::vector<Quat> pose_world(const Skeleton& s, std::span<const Quat> locals);

// The skeleton with pose `world` as its rest (offsets rotated; names, channels, end sites kept).
Skeleton rebase_skeleton(const Skeleton& s, std::span<const Quat> world);
// A clip of `s` expressed on rebase_skeleton(s, world), and back.
Clip rebase_clip(const Skeleton& s, const Clip& clip, std::span<const Quat> world);
Clip unbase_clip(const Skeleton& s, const Clip& rebased, std::span<const Quat> world);

// The rotation among the 24 that map coordinate axes onto coordinate axes nearest to `q`
// (rig conventions differ by these: an exporter's axis choice, a bone rolled a half turn).
Quat nearest_axis_rotation(const Quat& q);

}  // namespace segue
