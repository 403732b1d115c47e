// Internal to segue_io and the scene fuzzer (not installed): the one way segue asks Assimp to
// import, so the fuzzer's crash pre-check (fuzz/fuzz_scene.cpp) imports exactly as the reader does.
#pragma once

#include <assimp/Importer.hpp>
#include <assimp/config.h>
#include <assimp/postprocess.h>

namespace segue::detail {

inline void configure_assimp(Assimp::Importer& imp) {
  // Fold FBX pivots and pre/post rotations into the nodes instead of $AssimpFbx$ helper nodes.
  imp.SetPropertyBool(AI_CONFIG_IMPORT_FBX_PRESERVE_PIVOTS, false);
  imp.SetPropertyBool(AI_CONFIG_IMPORT_FBX_READ_CAMERAS, false);
  imp.SetPropertyBool(AI_CONFIG_IMPORT_FBX_READ_LIGHTS, false);
}

inline constexpr unsigned kAssimpFlags =
    aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_LimitBoneWeights | aiProcess_GenSmoothNormals | aiProcess_ValidateDataStructure;

}  // namespace segue::detail
