#include "segue/clip/material.h"

#include <algorithm>
#include <atomic>

namespace segue {

std::uint64_t next_texture_id() {
  static std::atomic<std::uint64_t> n{0};
  return ++n;
}

const char* alpha_mode_name(AlphaMode m) {
  switch (m) {
    case AlphaMode::Mask:
      return "MASK";
    case AlphaMode::Blend:
      return "BLEND";
    case AlphaMode::Opaque:
      break;
  }
  return "OPAQUE";
}

std::string sniff_image_type(const std::vector<std::uint8_t>& b) {
  static const std::uint8_t png[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (b.size() >= 8 && std::equal(png, png + 8, b.begin())) return "image/png";
  if (b.size() >= 3 && b[0] == 0xff && b[1] == 0xd8 && b[2] == 0xff) return "image/jpeg";
  return "";
}

std::array<int, 2> texture_size(const Texture& t) {
  const auto& b = t.bytes;
  const auto be16 = [&](std::size_t i) { return (b[i] << 8) | b[i + 1]; };
  const auto be32 = [&](std::size_t i) { return static_cast<int>((static_cast<std::uint32_t>(be16(i)) << 16) | static_cast<std::uint32_t>(be16(i + 2))); };
  const std::string type = sniff_image_type(b);
  if (type == "image/png") return b.size() >= 24 ? std::array<int, 2>{be32(16), be32(20)} : std::array<int, 2>{0, 0};
  if (type != "image/jpeg") return {0, 0};
  // Segments after SOI: FF marker, 16-bit length; a start-of-frame (C0-CF but C4, C8, CC) holds
  // precision, height, width.
  std::size_t i = 2;
  while (i + 9 < b.size()) {
    if (b[i] != 0xff) return {0, 0};
    const std::uint8_t m = b[i + 1];
    if (m == 0xff) {
      ++i;
      continue;
    }
    if (m >= 0xc0 && m <= 0xcf && m != 0xc4 && m != 0xc8 && m != 0xcc) return {be16(i + 7), be16(i + 5)};
    if (m == 0xd8 || (m >= 0xd0 && m <= 0xd7) || m == 0x01) {
      i += 2;
      continue;
    }
    i += 2 + static_cast<std::size_t>(be16(i + 2));
  }
  return {0, 0};
}

}  // namespace segue
