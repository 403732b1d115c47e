#pragma once
// glTF 2.0 binary (.glb) export of a skeleton and its animation (tinygltf): one node per joint
// (rest offsets as translations, identity rest rotations), a skin over them (inverse bind
// matrices from the rest pose), and one animation with a rotation channel per joint and
// translation channels for the root (and any joint whose translation varies), linearly
// interpolated at the clip's frame times; the body's skinned meshes (a character's, or the
// mannequin) bound to the skin, with inverse bind matrices from the pose they are bound to.
//
// glTF is in metres, Y up, right handed (segue's axes too): lengths are multiplied by
// `metres_per_unit` (0: 0.01 when the rest pose is taller than 10 units, else 1).
#include <string>

#include "segue/base/error.h"
#include "segue/clip/clip.h"
#include "segue/skeleton/skeleton.h"
#include "segue/clip/skin.h"

namespace segue {

struct GltfExportOptions {
  double metres_per_unit = 0;
  std::string animation_name = "segue";
  // Meshes bound to the skeleton (in its unit; see skin.h Body); null: the armature alone.
  const Body* body = nullptr;
};

// Written atomically.
Status save_glb(const Skeleton& skeleton, const Clip& clip, const std::string& path, const GltfExportOptions& options = {});

}  // namespace segue
