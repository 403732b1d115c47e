#pragma once
// The one place where file conventions are resolved (style: "convert.h"): BVH documents and
// Acclaim ASF/AMC become the runtime Skeleton + Clip, and a Skeleton + Clip becomes a BVH
// document that every reader (Blender, Assimp, three.js) reads the same way.
#include <optional>
#include <string>
#include <vector>

#include "segue/base/error.h"
#include "segue/clip/clip.h"
#include "segue/io/asf_amc.h"
#include "segue/io/bvh_document.h"
#include "segue/skeleton/skeleton.h"

namespace segue {

struct Motion {
  Skeleton skeleton;
  Clip clip;
};

// How a joint's position channels combine with its OFFSET (docs/conventions.md):
//   Replace: the channels are the joint's translation (Blender, Assimp);
//   Add:     translation = OFFSET + channels (three.js);
//   Auto:    decided per file from the data (see BvhImportInfo::reason).
enum class OffsetMode : std::uint8_t { Auto, Replace, Add };
std::string_view offset_mode_name(OffsetMode m);
std::optional<OffsetMode> offset_mode_from_name(std::string_view s);

struct BvhImportInfo {
  OffsetMode offset_mode = OffsetMode::Replace;  // the mode used (never Auto)
  std::string reason;                            // the evidence, for `segue info`
  bool ignored_scale = false;                    // scale channels were present and ignored
};

// Every joint's translation on every frame comes out fully resolved; rotations are quaternions
// of the channels' Euler angles composed in listed order (intrinsic). Never fails on a document
// the reader produced; the Result is for documents built by hand.
Result<Motion> motion_from_bvh(const BvhDocument& doc, OffsetMode mode = OffsetMode::Auto, BvhImportInfo* info = nullptr);

struct BvhExportOptions {
  // Rotation order for every joint that has rotation channels; default: each joint's own order
  // from its layout (ZYX where the layout has no complete Tait-Bryan triple).
  std::optional<EulerOrder> rotation_order;
};

// A document that reads the same under add and replace: a joint with position channels gets
// OFFSET 0 and its full translation in the channels (roots always keep theirs); a non-root joint
// whose translation never changes gets it folded into OFFSET and no position channels. Euler
// angles follow each other frame to frame (no +-180 flips).
BvhDocument bvh_from_motion(const Skeleton& skeleton, const Clip& clip, const BvhExportOptions& options = {});

// ---- Acclaim ASF/AMC --------------------------------------------------------------------------------

// One joint per bone placed at the bone's start (plus the root), rest frames aligned with the
// global axes; a bone B's local rotation is C_B M_B C_B^-1 (C from its axis, M from its dofs,
// first listed dof applied first). Leaf bones end in an End Site. Root translation is the AMC's
// TX TY TZ. `frame_time` is not in the files: CMU captures at 120 fps.
Result<Motion> motion_from_asf_amc(const AsfSkeleton& asf, const AmcMotion* amc, double frame_time = 1.0 / 120.0);

}  // namespace segue
