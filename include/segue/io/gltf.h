#pragma once
// glTF 2.0 binary (.glb) export of a skeleton and its animation (tinygltf): one node per joint
// (rest offsets as translations, identity rest rotations), a skin over them (inverse bind
// matrices from the rest pose), and one animation with a rotation channel per joint and
// translation channels for the root (and any joint whose translation varies), linearly
// interpolated at the clip's frame times. No mesh: viewers and Blender show the armature.
//
// glTF is in metres, Y up, right handed (segue's axes too): lengths are multiplied by
// `metres_per_unit` (0: 0.01 when the rest pose is taller than 10 units, else 1).
#include <string>

#include "segue/base/error.h"
#include "segue/clip/clip.h"
#include "segue/skeleton/skeleton.h"

namespace segue {

struct GltfExportOptions {
  double metres_per_unit = 0;
  std::string animation_name = "segue";
};

// Written atomically.
Status save_glb(const Skeleton& skeleton, const Clip& clip, const std::string& path, const GltfExportOptions& options = {});

}  // namespace segue
