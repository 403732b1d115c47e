#pragma once
// Blender scenes (.blend): Blender itself, run headless, imports the motion as BVH and saves the
// scene; segue does not write the .blend format. Debian's Blender 3.4 needs its BVH importer's
// `open(..., 'rU')` patched for Python 3.11 (docs/conventions.md, "Blender"); the script does
// that for the one module only. The armature is in Blender's Z-up frame (the importer's axis
// conversion), keyed at the clip's own rate (the scene's fps is set from it), frames 1..N.
// Costs one Blender start (about 1 s) plus the import.
#include <string>

#include "segue/base/error.h"
#include "segue/clip/clip.h"
#include "segue/skeleton/skeleton.h"

namespace segue {

struct BlenderOptions {
  std::string executable = "blender";  // found on PATH unless a path is given
  double timeout_seconds = 300;
};

// Writes `path` atomically (a temporary beside it, renamed over): the old file stays if Blender
// fails, and the error carries the tail of Blender's output.
Status save_blend(const Skeleton& skeleton, const Clip& clip, const std::string& path, const BlenderOptions& options = {});

// The same from a glTF binary (segue's save_glb with a body): Blender's glTF importer brings the
// armature, the skinned mesh bound to it (an Armature modifier) and the action; `fps` is the
// clip's rate, set as the scene's before the import so keys land on frames.
Status save_blend_from_gltf(const std::string& glb_path, double fps, const std::string& path, const BlenderOptions& options = {});

// Starts Blender with its window on `blend_path` and returns without waiting.
// The same glTF binary exported by Blender as binary FBX (7.4: what Unity, Unreal, Blender and
// Assimp read): the armature, the skinned meshes with their materials and embedded textures, and
// the animation keyed on every frame. Written atomically.
Status save_fbx_from_gltf(const std::string& glb_path, double fps, const std::string& path, const BlenderOptions& options = {});

Status open_in_blender(const std::string& blend_path, const BlenderOptions& options = {});

}  // namespace segue
