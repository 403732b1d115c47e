#pragma once
// Forward kinematics: world rotations and positions of every joint (and end site) of one frame,
// as one forward loop over the parent-before-child order. Allocates nothing; outputs are sized by
// the caller (num_joints, or num_end_sites for end sites).
#include <span>

#include "segue/clip/clip.h"
#include "segue/skeleton/skeleton.h"

namespace segue {

void fk_frame(const Skeleton& skeleton, std::span<const Quat> local_rotations, std::span<const Vec3> local_translations, std::span<Quat> out_world_rotations,
              std::span<Vec3> out_world_positions);

// World positions of the end sites from the joints' world transforms.
void fk_end_sites(const Skeleton& skeleton, std::span<const Quat> world_rotations, std::span<const Vec3> world_positions,
                  std::span<Vec3> out_end_site_positions);

// Convenience: world positions of frame `frame` of `clip` (joints only).
std::vector<Vec3> fk_positions(const Skeleton& skeleton, const Clip& clip, int frame);

struct Bounds {
  Vec3 min, max;
};
// Axis-aligned bounds of all joint and end-site world positions over all frames (rest pose when
// the clip has no frames).
Bounds motion_bounds(const Skeleton& skeleton, const Clip& clip);

}  // namespace segue
