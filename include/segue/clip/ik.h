#pragma once
// Two-bone inverse kinematics (hip, knee, ankle): bends the knee in the leg's own plane so the
// ankle reaches a goal (clamped to the reachable range), then swings the whole leg onto it; the
// ankle keeps its world orientation. Used for planted feet (retargeting, synthesis).
#include <span>

#include "segue/clip/clip.h"
#include "segue/skeleton/skeleton.h"

namespace segue {

// `world_rot`, `world_pos`: the frame's world transforms (fk_frame) before the change. Writes the
// local rotations of a, b and c at `frame`. False (nothing written) if a bone has zero length.
bool two_bone_ik(const Skeleton& skeleton, Clip& clip, int frame, int a, int b, int c, const Vec3& goal, std::span<const Quat> world_rot,
                 std::span<const Vec3> world_pos);

}  // namespace segue
