// Any bytes as FBX, glTF binary or glTF JSON (the first byte picks): read_scene_memory returns a
// character or an error naming the source, never crashes or hangs; an accepted character is whole
// (parents before children, one pose per joint and frame, mesh weights on existing joints).
// Crashes inside Assimp's own parsers are Assimp's: see docs/formats/characters.md.
#include <cmath>
#include <cstdint>
#include <cstdlib>

#include "segue/io/scene.h"

// Assimp leaks on some malformed files (inside its own parsers); not ours to report.
extern "C" const char* __lsan_default_suppressions() { return "leak:libassimp\n"; }

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static const char* formats[] = {"glb", "gltf", "fbx"};
  const char* format = formats[data[0] % 3];
  auto r = segue::read_scene_memory({data + 1, size - 1}, format, "fuzz");
  if (!r) {
    if (r.error().file != "fuzz") std::abort();  // every refusal names its source
    return 0;
  }
  const int nj = r->skeleton.num_joints();
  if (nj < 1 || r->clip.num_joints() != nj || r->clip.num_frames() < 1) std::abort();
  for (int j = 0; j < nj; ++j)
    if (r->skeleton.parent(j) >= j) std::abort();
  for (const auto& m : r->meshes) {
    if (m.joints.size() != m.positions.size() || m.weights.size() != m.positions.size()) std::abort();
    for (const auto& t : m.triangles)
      for (auto v : t)
        if (v >= m.positions.size()) std::abort();
    for (const auto& jv : m.joints)
      for (int j : jv)
        if (j >= nj) std::abort();
  }
  return 0;
}
