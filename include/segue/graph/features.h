#pragma once
// Per-frame features for frame distances (Lee et al. 2002), on clips that share one skeleton.
//
// Pose of frame i: the root's height y_i (its horizontal position and heading are factored out,
// so similar motion anywhere in the capture area matches), the root's tilt T_i (its world
// rotation with the heading removed: R = yaw(heading) * T), and every other joint's local
// rotation q_ik. Velocity of frame i: the root's linear velocity in its own heading frame v_i,
// and the angular velocity w_ik (rad/s, in the joint's frame) of every joint, the root's taken
// from its full world rotation so that turning rates count. Velocities are central differences
// (one-sided at a clip's first and last frame).
//
// The frame distance (docs in graph/distance.h) weighs these with per-joint weights w_k (joint 0 is
// the root's tilt), a height weight and nu for the velocity term.
#include <vector>

#include "segue/clip/clip.h"
#include "segue/math/quat.h"
#include "segue/skeleton/skeleton.h"

namespace segue {

struct FeatureWeights {
  std::vector<double> joint;  // w_k per joint (joint 0: root tilt); empty = 1 for every joint
  double height = 1e-4;       // per (length unit)^2: 1e-4 makes centimetres count like metres
  double nu = 0.1;            // velocity term weight (Lee's nu), per (unit/s)^2 and (rad/s)^2
};

// Features of many clips concatenated: frame f of clip c is row clip_start[c] + f.
struct FrameFeatures {
  int num_frames = 0, num_joints = 0;
  std::vector<int> clip_start;   // first row of each clip; clip_start.back() == num_frames
  std::vector<double> height;    // num_frames
  std::vector<Quat> rotation;    // num_frames x num_joints (joint 0: root tilt), hemisphere w >= 0
  std::vector<Vec3> root_velocity;      // num_frames, in the heading frame
  std::vector<Vec3> angular_velocity;   // num_frames x num_joints
  FeatureWeights weights;        // with weights.joint sized num_joints

  int clip_of(int row) const;
};

// All clips must use `skeleton` (same joint count). Allocates once; O(frames x joints).
FrameFeatures compute_features(const Skeleton& skeleton, const std::vector<const Clip*>& clips, FeatureWeights weights = {});

// The heading (radians about +Y) of a world rotation: the yaw of its +Z axis on the ground.
double heading_of(const Quat& world_rotation);

}  // namespace segue
