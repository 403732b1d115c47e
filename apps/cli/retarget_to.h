#pragma once
// A motion onto a target named on the command line: a skeleton definition (name or .json; the
// target is its canonical skeleton) or a motion file (.bvh, .asf, .amc; its skeleton), both sides
// mapped through the same definition (humanoid for files). Used by `retarget` and `synth --skeleton`.
#include <string>
#include <vector>

#include "segue/io/load.h"
#include "segue/io/scene.h"
#include "segue/retarget/retarget.h"

namespace segue::cli {

// A character: a .fbx/.gltf/.glb (skeleton in its bind pose, skinned meshes, its own animation or
// the bind pose) or a motion file (its skeleton; no meshes: drawn as the mannequin).
struct CharacterFile {
  Skeleton skeleton;
  Clip clip;
  std::vector<SkinnedMesh> meshes;
};
Result<CharacterFile> load_character(const std::string& path, const LoadOptions& load = {});

// True for a --skeleton/--character that names a file (not a definition).
bool names_a_file(const std::string& to);

Result<Retargeted> retarget_onto(const Skeleton& source, const Clip& clip, const std::string& source_name, const std::string& to, const MapOverrides& overrides,
                                 const LoadOptions& load, const RetargetOptions& options, std::vector<std::string>& warnings);

}  // namespace segue::cli
