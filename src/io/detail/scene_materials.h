// Internal to segue_io: materials, textures, UVs and vertex colours of Assimp meshes, for the
// scene reader (scene.cpp).
#pragma once

#include <assimp/scene.h>

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "segue/clip/skin.h"

namespace segue::detail {

// Reads each material once (meshes share them) and each image once (materials share them).
// Images: embedded ones ("*N" or a name the scene embeds), else files beside the character
// (the path as written, relative to the character's folder, then its file name alone there).
class MaterialReader {
 public:
  // `file`: the character's path ("" when read from memory: only embedded images are found).
  MaterialReader(const aiScene* scene, std::string file) : sc_(scene), file_(std::move(file)) {}
  Material material(unsigned index);
  // The first UV set (origin flipped to the top-left) and the first colour set, or nothing.
  static void read_vertex_attributes(const aiMesh* m, SkinnedMesh& out);
  std::vector<std::string> warnings;

 private:
  std::shared_ptr<const Texture> texture(const std::string& path);
  const aiScene* sc_;
  std::string file_;
  std::map<unsigned, Material> materials_;
  std::map<std::string, std::shared_ptr<const Texture>> textures_;
};

}  // namespace segue::detail
