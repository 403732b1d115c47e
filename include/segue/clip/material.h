#pragma once
// How a mesh looks, as its author made it: a material (base colour factor, a base colour texture,
// alpha mode, two-sidedness), the subset of glTF 2.0's metallic-roughness material that FBX and
// glTF characters share and every reader (Blender, three.js, Assimp) draws the same.
//
// Conventions (docs/formats/characters.md):
// - base colour factors and vertex colours are linear RGBA (glTF's convention); textures are sRGB
//   images; a drawn colour is factor x vertex colour x texture;
// - UVs have their origin at the image's top-left corner, v down (glTF's convention; Assimp's
//   readers give the bottom-left origin, which io/scene.cpp flips once);
// - a texture is the image file's bytes (PNG or JPEG) exactly as the character held them, so
//   exporters write them back unchanged and only the renderer decodes them.
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace segue {

struct Texture {
  std::string name;                 // the file's name for the image (its file name, or the image's name)
  std::string mime_type;            // "image/png" or "image/jpeg"
  std::vector<std::uint8_t> bytes;  // the encoded image
  std::uint64_t id = 0;             // identifies the contents for caches (next_texture_id)
};

std::uint64_t next_texture_id();

enum class AlphaMode : std::uint8_t { Opaque, Mask, Blend };

struct Material {
  std::string name;
  std::array<float, 4> base_color{1, 1, 1, 1};  // linear RGBA
  std::shared_ptr<const Texture> texture;       // the base colour texture, or none
  AlphaMode alpha_mode = AlphaMode::Opaque;
  float alpha_cutoff = 0.5f;  // Mask: fragments below it are not drawn
  // False only where the file said single-sided (glTF's doubleSided false): back faces may then be
  // culled. FBX states no side, so its materials stay two-sided (drawn from both sides).
  bool double_sided = true;
  // The look came from a character file. A mesh without one (the mannequin) is drawn in its
  // character's colour.
  bool authored = false;
};

// "OPAQUE", "MASK", "BLEND" (glTF's names).
const char* alpha_mode_name(AlphaMode m);

// The image's width and height from its PNG or JPEG header, without decoding it; {0, 0} when the
// bytes are neither. O(header): PNG reads 24 bytes, JPEG walks its segment markers.
std::array<int, 2> texture_size(const Texture& t);

// "image/png" or "image/jpeg" from the bytes' signature; "" for anything else.
std::string sniff_image_type(const std::vector<std::uint8_t>& bytes);

}  // namespace segue
