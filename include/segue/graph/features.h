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
  // Lengths (the root's height and velocity) enter in metres: length_unit is metres per length
  // unit of the clips (0.01 for centimetres). The motion database sets it from the skeleton's
  // height (1.7 m / rest height), so any file's units and any body size compare alike.
  double length_unit = 1.0;
  double height = 1.0;  // weight of (height difference in m)^2
  // Velocity term weight (Lee's nu), per (m/s)^2 and (rad/s)^2. 0.003: a joint's angular velocity
  // differing by 1 rad/s counts like its pose differing by 6.3 degrees (2 sqrt(nu) rad), about what
  // that difference turns in 3 frames at 30 fps. (0.1 let velocities swamp poses: walks and runs
  // never met.)
  double nu = 0.003;
};

// Features of many clips concatenated: frame f of clip c is row clip_start[c] + f.
struct FrameFeatures {
  int num_frames = 0, num_joints = 0;
  std::vector<int> clip_start;         // first row of each clip; clip_start.back() == num_frames
  std::vector<double> height;          // num_frames
  std::vector<Quat> rotation;          // num_frames x num_joints (joint 0: root tilt), hemisphere w >= 0
  std::vector<Vec3> root_velocity;     // num_frames, in the heading frame
  std::vector<Vec3> angular_velocity;  // num_frames x num_joints
  FeatureWeights weights;              // with weights.joint sized num_joints
  // Per clip, its natural variation: the median distance between frames 1/30 s apart, scaled to
  // exactly 1/30 s ((1/30 / gap)^2; every term of the distance grows with the square of the time
  // between two frames of smooth motion), floored at kMinVariation. What a transition's distance
  // is judged against (SigmaRule::Variation): a run varies more from frame to frame than a walk.
  std::vector<double> variation;
  std::vector<double> frame_time;  // per clip, seconds (compute_features fills it)

  int clip_of(int row) const;
};

// The variation of a clip that barely moves (a held pose): a transition into or out of it is judged
// as if it moved about 0.3 degrees per 1/30 s in every weighted joint.
inline constexpr double kMinVariation = 1e-5;
inline constexpr double kVariationSeconds = 1.0 / 30.0;

// All clips must use `skeleton` (same joint count). Allocates once; O(frames x joints).
FrameFeatures compute_features(const Skeleton& skeleton, const std::vector<const Clip*>& clips, FeatureWeights weights = {});

}  // namespace segue
