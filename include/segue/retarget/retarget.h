#pragma once
// Retargeting a clip onto another skeleton (docs/retargeting.md):
//   Align   the target keeps its own rest (bind) pose. Source and target meet in one match pose:
//           the source posed so every mapped bone points along the target's rest bone (built
//           from the rest poses, or a source frame the user names). Per mapped joint the constant
//           world offset O_b = M_b^-1 (M_b: the source joint's world rotation in the match pose;
//           the target's is its bind, the identity) gives, every frame, G_tgt,b = G_src,b(t) O_b
//           (the method of IKinema, Unreal's IK Retargeter, Rokoko's add-on). So the match pose
//           maps to the bind pose exactly, roll conventions cancel and twist about each bone
//           is the source's. A minimal swing then makes each mapped bone point exactly where
//           the source bone points (it is the identity where the source bone is rigid).
//           Unmapped target joints on a mapped joint's aim chain (Spine2 between Spine1 and
//           Spine3; Neck1) take equal shares of the rotation across the chain; other unmapped
//           joints keep their rest orientation. Root translation is scaled by leg length.
//   Lengths the source's joint angles and rest directions are kept and only the bone lengths
//           become the target's.
// Unmapped source joints are folded into their mapped ancestors.
#include <string>
#include <vector>

#include "segue/base/error.h"
#include "segue/clip/clip.h"
#include "segue/retarget/definition.h"
#include "segue/retarget/joint_map.h"
#include "segue/skeleton/skeleton.h"

namespace segue {

enum class RetargetMethod : std::uint8_t { Align, Lengths };

// Which source joint drives each target joint, and how each target bone is aimed.
struct RetargetPlan {
  std::vector<int> source_of;  // per target joint: source joint, or -1
  std::vector<int> aim;        // per target joint: the mapped descendant its bone points at (through unmapped joints), or -1
  std::vector<int> second;     // per target joint: a second mapped descendant (orients joints with several limbs in the match pose), or -1
  std::vector<int> leg;        // target joints along one leg, for the root scale (may be empty: scale 1)
  // Target joints whose mean position is placed at `scale` times their sources' mean position
  // (the hip joints: so feet land where the source's feet land whatever the pelvis shapes);
  // empty: the root joint itself.
  std::vector<int> anchor;
  std::vector<int> contacts;  // target joints that touch the ground (feet), for keep_feet
};

struct RetargetOptions {
  RetargetMethod method = RetargetMethod::Align;
  // Shift the root vertically each frame so the contact joints keep their (scaled) heights; the
  // lower a source foot, the more it counts (weights exp(-height / (3% of the leg))), so the
  // support foot stays on the ground whatever the legs' proportions.
  bool keep_feet = true;
  bool measure = true;  // compute the report's bone fidelity (an FK pass over the output)
  // Two-bone IK on each contact joint's leg (the contact joint's parent and grandparent) while the
  // source foot is planted (within 3% of the leg of the ground and slower than 15% of the leg per
  // second, fading out by twice those): the foot reaches its scaled source height; its world
  // orientation is kept. It bends the thigh and shin away from the source's directions on those
  // frames, so it is off by default.
  bool fix_feet = false;
  // The source frame that is the match pose (the source posed as the target's bind pose, e.g. a
  // T-pose frame 0 of a capture); -1: built from both rest poses by aligning each mapped bone.
  int match_frame = -1;
  // Each skeleton's neutral pose, as local rotations per joint: the pose its own rest frames
  // mean (a BVH exported from a rig carries the rig's joint orientations as constant rotations in
  // every frame: Bandai's bones rest along +X, Character Creator's legs are rolled a half turn).
  // Both skeletons are re-expressed about their neutral poses (rebase.h) before matching, so
  // twist is measured and kept from there. Empty source_neutral: neutral_pose() of the clip when
  // estimate_source_neutral, else the rest. Empty target_neutral: the target's rest (its bind).
  std::vector<Quat> source_neutral, target_neutral;
  bool estimate_source_neutral = true;
};

// `source_of[t]` for every target joint; `preferred_aim[t]` (may be empty) names the descendant a
// joint should aim at when it has several (the definition's "aim": Hips -> Spine). `key[t]`
// (may be empty: the target's own order) orders candidates for the second direction, so that
// retargeting A -> B and B -> A pick the same limbs (both use definition indices).
RetargetPlan plan_retarget(const Skeleton& target, std::vector<int> source_of, const std::vector<int>& preferred_aim, std::vector<int> leg,
                           const std::vector<int>& key = {}, std::vector<int> anchor = {}, std::vector<int> contacts = {});

// The plan for a definition target, from map_joints(source, ..., def).
RetargetPlan plan_onto_definition(const SkeletonDefinition& def, const JointMap& source_map);
// The plan for an arbitrary target skeleton, both mapped onto the same definition.
RetargetPlan plan_between(const SkeletonDefinition& def, const JointMap& source_map, const Skeleton& target, const JointMap& target_map);

struct BoneFidelity {
  std::string joint;                 // target joint whose bone (toward its aim) is measured
  double mean_deg = 0, max_deg = 0;  // world bone direction against the source bone's
  // Twist about the bone (the swing-twist split of the joint's local rotation about its rest bone
  // direction): the target's relative to its bind pose; the source joint's relative to its match
  // pose (the source pose that stands for the target's bind; its local rotation composed over
  // folded joints). Where they differ the target twists where the source did not: a rig that maps
  // badly, or a bone bent between mapped joints. Largest absolute value over the clip, degrees.
  double twist_max_deg = 0, source_twist_max_deg = 0;
  // For a joint mapped one to one (its parent and its aim's parent mapped to the source's): the
  // largest |target twist - source twist| on any frame; -1 for other joints.
  double twist_diff_max_deg = -1;
};
// A target joint the source has no joint for, and what was done with it.
struct FilledJoint {
  std::string joint;
  std::string how;  // "shares the rotation from Spine1 to Spine3", "keeps its rest pose"
};
struct RetargetReport {
  double scale = 1;  // root translation scale (target leg length / source leg length)
  int mapped = 0, target_joints = 0, source_joints = 0;
  std::vector<BoneFidelity> bones;  // every mapped joint with a bone, in target order
  std::vector<FilledJoint> filled;  // unmapped target joints that move with a chain (leaves and fingers not listed)
  double max_deg = 0, mean_deg = 0;
  double twist_max_deg = 0;  // largest |target twist - source twist| over joints mapped one to one
};

// The source in the match pose, as one frame of local rotations in the source's own frames (root
// at its rest offset): retargeting it with the same options (and the same source_neutral) gives
// the target's bind pose. The match uses `clip` only for the neutral pose and match_frame.
Result<Clip> match_pose(const Skeleton& source, const Clip& clip, const Skeleton& target, const RetargetPlan& plan, const RetargetOptions& options = {});

// A skeleton's neutral pose from a clip of it: per joint below `hips` (the body's root joint),
// the clip's mean local rotation snapped to the nearest axis rotation (nearest_axis_rotation);
// the identity at and above `hips` (their rotation holds the heading) and where the mean is
// ambiguous. Snapping makes every clip of a rig give the same pose, as long as no joint's
// mean strays more than about 45 degrees from its rig's convention.
std::vector<Quat> neutral_pose(const Skeleton& s, const Clip& clip, int hips);
// The same for the target of `plan` (its hips: the first target joint the plan drives), from a
// clip of the target skeleton (its own file's frames): the options' target_neutral.
std::vector<Quat> target_neutral_pose(const Skeleton& target, const Clip& target_clip, const RetargetPlan& plan);

// Twist angle of `q` about unit `axis`, radians in (-pi, pi]: q = swing * twist, twist about axis.
double twist_about(const Quat& q, Vec3 axis);

struct Retargeted {
  Skeleton skeleton;
  Clip clip;
  RetargetReport report;
};

Result<Retargeted> retarget(const Skeleton& source, const Clip& clip, const Skeleton& target, const RetargetPlan& plan, const RetargetOptions& options = {});

}  // namespace segue
