#pragma once
// Retargeting a clip onto another skeleton, both ways of the 2003 thesis (docs/references.md):
//   Align   the target keeps its own rest pose (e.g. the canonical T-pose); every mapped bone is
//           turned, each frame, to point where the source bone points (per-joint rotation offsets
//           with quaternions; twist follows the source); root translation scaled by leg length.
//   Lengths the source's joint angles and rest directions are kept and only the bone lengths
//           become the target's.
// Unmapped target joints keep their rest orientation (identity local rotation); unmapped source
// joints are folded into their mapped ancestors.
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
  std::vector<int> second;     // per target joint: a second mapped descendant (orients joints with several limbs), or -1
  std::vector<int> leg;        // target joints along one leg, for the root scale (may be empty: scale 1)
  // Target joints whose mean position is placed at `scale` times their sources' mean position
  // (the hip joints: so feet land where the source's feet land whatever the pelvis shapes);
  // empty: the root joint itself.
  std::vector<int> anchor;
  std::vector<int> contacts;   // target joints that touch the ground (feet), for keep_feet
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
  std::string joint;           // target joint whose bone (toward its aim) is measured
  double mean_deg = 0, max_deg = 0;
};
struct RetargetReport {
  double scale = 1;            // root translation scale (target leg length / source leg length)
  int mapped = 0, target_joints = 0, source_joints = 0;
  std::vector<BoneFidelity> bones;  // world bone direction vs the source's, every frame
  double max_deg = 0, mean_deg = 0;
};

struct Retargeted {
  Skeleton skeleton;
  Clip clip;
  RetargetReport report;
};

Result<Retargeted> retarget(const Skeleton& source, const Clip& clip, const Skeleton& target, const RetargetPlan& plan,
                            const RetargetOptions& options = {});

}  // namespace segue
