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
// What a user is told about a character that will not look as they may expect: a scene file
// (.fbx, .glb, .gltf) without a skinned mesh, drawn and exported as the mannequin; "" otherwise.
std::string character_notice(const CharacterFile& character, const std::string& path);

// retarget_onto a character file, with its soles put on the ground: the character's feet land
// where the source's feet land, and its mesh's soles (which lie below its foot joints by its own
// amount) would float or sink by the difference; the root is moved by planted_sole_height
// (clip/skin.h) while the feet are in contact, when that is under a tenth of the body's height.
Result<Retargeted> retarget_onto_character(const Skeleton& source, const Clip& clip, const std::string& source_name, const std::string& character_path,
                                           const CharacterFile& character, const RetargetOptions& options, std::vector<std::string>& warnings);

// Retargets a stream frame by frame onto a character (the viewer's steered and crowd characters):
// the joint maps, the plan, both neutral poses and the soles' offset are found once, from a
// sample clip of the source (a database's clip), so a frame costs one retarget of one frame.
// Feet are not re-grounded per frame (one frame has no ground of its own): the root is scaled
// by the legs' ratio and lowered by the character's own sole height, as retarget_onto_character.
class FrameRetargeter {
 public:
  static Result<FrameRetargeter> make(const Skeleton& source, const Clip& sample, const std::string& character_path, const CharacterFile& character);
  // `frames` of the source skeleton (any number) onto the character's skeleton.
  Result<Clip> operator()(const Clip& frames) const;
  const Skeleton& target() const { return target_; }

 private:
  Skeleton source_, target_;
  RetargetPlan plan_;
  RetargetOptions options_;
  double sole_ = 0;
};

// True for a --skeleton/--character that names a file (not a definition).
bool names_a_file(const std::string& to);

// After an error about mapping joints (the library's messages end by pointing to a mapping
// override file): how this command takes one. Commands without --map send the user to those with it.
inline std::string with_mapping_hint(const std::string& message, bool has_map_flag) {
  if (message.find("mapping override file") == std::string::npos) return message;
  return message +
      (has_map_flag ? " Give it with --map FILE."
                    : " segue map and segue retarget take one with --map FILE; retarget the clip first, or use --no-retarget where a command has it.");
}

Result<Retargeted> retarget_onto(const Skeleton& source, const Clip& clip, const std::string& source_name, const std::string& to, const MapOverrides& overrides,
                                 const LoadOptions& load, const RetargetOptions& options, std::vector<std::string>& warnings);
// Onto a motion in memory (a database's rig, MotionDatabase::info.rig), mapped through humanoid.
Result<Retargeted> retarget_onto(const Skeleton& source, const Clip& clip, const std::string& source_name, const Motion& target, const std::string& target_name,
                                 const RetargetOptions& options, std::vector<std::string>& warnings);

}  // namespace segue::cli
