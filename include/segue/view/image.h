#pragma once
// Images and video out of rendered frames: PNG through stb (Debian's libstb), video by piping raw
// RGBA frames into ffmpeg (H.264 .mp4 in yuv420p, or .gif through a generated palette).
#include <cstdint>
#include <cstdio>
#include <span>
#include <string>
#include <vector>

#include "segue/base/error.h"

namespace segue {

struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgba;  // rows top first
};

// Atomic (temporary beside `path`, renamed over).
Status write_png(const std::string& path, const Image& image);
Result<Image> read_png(const std::string& path);
// A PNG or JPEG in memory (a character's texture) to RGBA; `name` names it in errors. Images
// over 16384 pixels a side are refused before decoding (a hostile header cannot allocate 1 TB).
Result<Image> decode_image(std::span<const std::uint8_t> bytes, const std::string& name);

// Per-pixel comparison: the largest channel difference, and how many pixels differ by more than
// `tolerance` in some channel. Sizes must match (else mismatched = every pixel).
struct ImageDiff {
  int max_channel_diff = 0;
  long long mismatched = 0, pixels = 0;
};
ImageDiff compare_images(const Image& a, const Image& b, int tolerance);

class VideoWriter {
 public:
  // .mp4 (libx264, yuv420p, even sizes required) or .gif. Starts ffmpeg; writes to a temporary
  // beside `path` and renames it over on finish().
  static Result<VideoWriter> open(const std::string& path, int width, int height, double fps, const std::string& ffmpeg = "ffmpeg");
  VideoWriter(VideoWriter&& o) noexcept;
  VideoWriter& operator=(VideoWriter&& o) noexcept;
  VideoWriter(const VideoWriter&) = delete;
  ~VideoWriter();
  Status add(const std::vector<std::uint8_t>& rgba);  // w * h * 4, rows top first
  Status finish();

 private:
  VideoWriter() = default;
  std::FILE* pipe_ = nullptr;
  std::string path_, tmp_, log_;
  std::size_t frame_bytes_ = 0;
  int frames_ = 0;
};

}  // namespace segue
