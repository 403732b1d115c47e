#include "detail/scene_materials.h"

#include <assimp/material.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "segue/base/file.h"

namespace segue::detail {

namespace {
namespace fs = std::filesystem;

// Images larger than this are not read (a character's textures are a few MiB; 8k RGBA PNGs ~100).
constexpr std::size_t kMaxTextureBytes = 256u << 20;

std::string file_name_of(const std::string& p) {
  // FBX files written on Windows name their images with backslashes.
  std::string s = p;
  std::replace(s.begin(), s.end(), '\\', '/');
  return fs::path(s).filename().string();
}
}  // namespace

Material MaterialReader::material(unsigned index) {
  if (auto it = materials_.find(index); it != materials_.end()) return it->second;
  Material out;
  out.authored = true;
  if (index >= sc_->mNumMaterials) return materials_[index] = out;
  const aiMaterial* m = sc_->mMaterials[index];
  aiString name;
  if (m->Get(AI_MATKEY_NAME, name) == aiReturn_SUCCESS) out.name = name.C_Str();
  // glTF's factor is the base colour; FBX's is the diffuse colour (Assimp names both).
  aiColor4D c(1, 1, 1, 1);
  if (m->Get(AI_MATKEY_BASE_COLOR, c) == aiReturn_SUCCESS || m->Get(AI_MATKEY_COLOR_DIFFUSE, c) == aiReturn_SUCCESS) out.base_color = {c.r, c.g, c.b, c.a};
  float opacity = 1;
  if (m->Get(AI_MATKEY_OPACITY, opacity) == aiReturn_SUCCESS && opacity < 1) out.base_color[3] = std::clamp(opacity, 0.0f, 1.0f) * out.base_color[3];
  int two = 1;
  if (m->Get(AI_MATKEY_TWOSIDED, two) == aiReturn_SUCCESS) out.double_sided = two != 0;
  aiString mode;
  if (m->Get("$mat.gltf.alphaMode", 0, 0, mode) == aiReturn_SUCCESS) {
    const std::string s = mode.C_Str();
    out.alpha_mode = s == "MASK" ? AlphaMode::Mask : s == "BLEND" ? AlphaMode::Blend : AlphaMode::Opaque;
  } else if (out.base_color[3] < 1) {
    out.alpha_mode = AlphaMode::Blend;
  }
  float cutoff = 0.5f;
  if (m->Get("$mat.gltf.alphaCutoff", 0, 0, cutoff) == aiReturn_SUCCESS) out.alpha_cutoff = cutoff;
  for (aiTextureType type : {aiTextureType_BASE_COLOR, aiTextureType_DIFFUSE}) {
    aiString path;
    if (m->GetTextureCount(type) == 0 || m->GetTexture(type, 0, &path) != aiReturn_SUCCESS || path.length == 0) continue;
    out.texture = texture(path.C_Str());
    break;
  }
  return materials_[index] = out;
}

std::shared_ptr<const Texture> MaterialReader::texture(const std::string& path) {
  if (auto it = textures_.find(path); it != textures_.end()) return it->second;
  auto& slot = textures_[path];
  Texture t;
  t.id = next_texture_id();
  if (const aiTexture* e = sc_->GetEmbeddedTexture(path.c_str())) {
    if (e->mHeight != 0) {
      warnings.push_back("texture '" + path + "' is embedded as raw texels, not an image file: drawn without it");
      return slot;
    }
    const auto* p = reinterpret_cast<const std::uint8_t*>(e->pcData);
    t.bytes.assign(p, p + e->mWidth);
    t.name = e->mFilename.length ? file_name_of(e->mFilename.C_Str()) : path;
  } else {
    std::vector<fs::path> tries;
    if (!file_.empty()) {
      const fs::path dir = fs::path(file_).parent_path();
      std::string rel = path;
      std::replace(rel.begin(), rel.end(), '\\', '/');
      if (fs::path(rel).is_absolute()) tries.push_back(rel);
      tries.push_back(dir / rel);
      tries.push_back(dir / file_name_of(path));
    }
    for (const fs::path& p : tries) {
      std::error_code ec;
      if (!fs::is_regular_file(p, ec)) continue;
      auto bytes = read_text_file(p.string(), kMaxTextureBytes);
      if (!bytes) continue;
      t.bytes.assign(bytes->begin(), bytes->end());
      t.name = p.filename().string();
      break;
    }
    if (t.bytes.empty()) {
      warnings.push_back("texture '" + path + "' was not found " +
                         (file_.empty() ? "(read from memory: only embedded images are found)" : "beside the character") + ": drawn without it");
      return slot;
    }
  }
  t.mime_type = sniff_image_type(t.bytes);
  if (t.mime_type.empty()) {
    warnings.push_back("texture '" + t.name + "' is neither PNG nor JPEG: drawn without it");
    return slot;
  }
  return slot = std::make_shared<const Texture>(std::move(t));
}

void MaterialReader::read_vertex_attributes(const aiMesh* m, SkinnedMesh& out) {
  if (m->mTextureCoords[0] && m->mNumUVComponents[0] >= 2) {
    out.uvs.resize(m->mNumVertices);
    for (unsigned v = 0; v < m->mNumVertices; ++v) out.uvs[v] = {m->mTextureCoords[0][v].x, 1.0f - m->mTextureCoords[0][v].y};
  }
  if (m->mColors[0]) {
    out.colors.resize(m->mNumVertices);
    for (unsigned v = 0; v < m->mNumVertices; ++v) {
      const aiColor4D& c = m->mColors[0][v];
      out.colors[v] = {c.r, c.g, c.b, c.a};
    }
  }
}

}  // namespace segue::detail
