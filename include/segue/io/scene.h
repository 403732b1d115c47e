#pragma once
// Characters and animations from FBX and glTF 2.0 (.fbx, .gltf, .glb) through Assimp: the skeleton
// in its bind pose, skinned meshes, and the first animation sampled at its own rate.
//
// Conventions (docs/conventions.md, docs/formats/characters.md): the bind pose becomes the
// skeleton's rest (rest frames aligned with the world, offsets = bind position differences), so a
// joint's world rotation in a frame is its rotation away from the bind pose, W_j = R_j(t) B_j^-1,
// and skinning is v(t) = sum_j w_j (W_j (v - b_j) + p_j(t)) with b_j the joint's bind position.
// Coordinates: Y up, in the file's length unit after its own node transforms (glTF: metres; FBX:
// the scene's unit after Assimp applies the file's unit scale and axes).
#include <array>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "segue/base/error.h"
#include "segue/clip/clip.h"
#include "segue/skeleton/skeleton.h"
#include "segue/clip/skin.h"

namespace segue {

struct SceneMotion {
  Skeleton skeleton;
  Clip clip;  // the first animation; the bind pose (one frame) when there is none
  std::vector<SkinnedMesh> meshes;
  std::vector<Vec3> bind_positions;  // per joint, world (= rest positions of `skeleton`)
  std::string animation;             // its name; empty when the file has none
  int animations = 0;                // how many the file holds
  double ticks_per_second = 0;       // as the file states (0: not stated)
  std::vector<std::string> warnings;
};

// Fails with the file and Assimp's reason on malformed files, and with what the file holds when it
// has no skeleton (meshes without bones, no animated nodes). Assimp runs in another process, so
// a file that crashes it is an error about the file: a forked child in a single-threaded process,
// the segue-scene-reader program in one with other threads (SEGUE_ASSIMP_IN_PROCESS=1: here).
Result<SceneMotion> read_scene(const std::string& path);

// The same from bytes in memory; `format` is the extension without the dot ("fbx", "glb",
// "gltf"), `name` names the source in errors.
Result<SceneMotion> read_scene_memory(std::span<const std::uint8_t> bytes, const std::string& format, const std::string& name);

// Many files, each as read_scene would, up to `jobs` at once (0: one per core) in isolated reader
// processes; results in the order of `paths`. Call it before starting threads: in a process that
// already runs other threads it reads one file after another, in process (see read_scene).
// `progress(done, total)` is called after each file.
std::vector<Result<SceneMotion>> read_scenes(const std::vector<std::string>& paths, int jobs = 0,
                                             const std::function<void(long long, long long)>& progress = {});

// The body of the segue-scene-reader program: `FILE`, or `BYTES_FILE FORMAT NAME` (what
// read_scene_memory reads), read by Assimp here and the result written to stdout in the form the
// isolated readers send back. read_scene runs it in a process that has other threads (Python with
// threads, the viewer), where forking is unsafe; single-threaded processes fork instead.
int scene_reader_main(int argc, char** argv);

// True for the extensions read_scene reads.
bool is_scene_file(const std::string& path);

}  // namespace segue
