#include "segue/view/image.h"

#include "segue/base/suggest.h"

#include <unistd.h>

#include <csignal>
#include <random>
#include <fcntl.h>
#include <sys/stat.h>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <stb/stb_image.h>
#include <stb/stb_image_write.h>

#include "segue/base/file.h"

namespace segue {

namespace {
std::string tail_of(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string s = ss.str();
  return s.size() > 400 ? "..." + s.substr(s.size() - 400) : s;
}
}  // namespace

Status write_png(const std::string& path, const Image& im) {
  if (im.width < 1 || im.height < 1 || im.rgba.size() != static_cast<std::size_t>(im.width) * static_cast<std::size_t>(im.height) * 4)
    return Error(path + ": no image to write");
  std::string bytes;
  const auto sink = [](void* ctx, void* data, int size) {
    static_cast<std::string*>(ctx)->append(static_cast<const char*>(data), static_cast<std::size_t>(size));
  };
  if (!stbi_write_png_to_func(sink, &bytes, im.width, im.height, 4, im.rgba.data(), im.width * 4)) return Error(path + ": PNG encoding failed");
  return write_file_atomic(path, bytes);
}

Result<Image> read_png(const std::string& path) {
  int w = 0, h = 0, n = 0;
  unsigned char* data = stbi_load(path.c_str(), &w, &h, &n, 4);
  if (!data) return Error(path + ": cannot read as an image (" + (stbi_failure_reason() ? stbi_failure_reason() : "unknown") + ")");
  Image im{w, h, std::vector<std::uint8_t>(data, data + static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 4)};
  stbi_image_free(data);
  return im;
}

Result<Image> decode_image(std::span<const std::uint8_t> bytes, const std::string& name) {
  constexpr int kMaxSide = 16384;
  int w = 0, h = 0, n = 0;
  if (bytes.empty() || bytes.size() > static_cast<std::size_t>(INT32_MAX)) return Error(name + ": not an image (empty or over 2 GB)");
  const int len = static_cast<int>(bytes.size());
  if (!stbi_info_from_memory(bytes.data(), len, &w, &h, &n))
    return Error(name + ": not an image stb reads (" + (stbi_failure_reason() ? stbi_failure_reason() : "unknown") + ")");
  if (w < 1 || h < 1 || w > kMaxSide || h > kMaxSide)
    return Error(name + ": image of " + std::to_string(w) + "x" + std::to_string(h) + " pixels (at most " + std::to_string(kMaxSide) + " a side)");
  unsigned char* data = stbi_load_from_memory(bytes.data(), len, &w, &h, &n, 4);
  if (!data) return Error(name + ": cannot decode the image (" + (stbi_failure_reason() ? stbi_failure_reason() : "unknown") + ")");
  Image im{w, h, std::vector<std::uint8_t>(data, data + static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 4)};
  stbi_image_free(data);
  return im;
}

ImageDiff compare_images(const Image& a, const Image& b, int tolerance) {
  ImageDiff d;
  d.pixels = static_cast<long long>(a.width) * a.height;
  if (a.width != b.width || a.height != b.height || a.rgba.size() != b.rgba.size()) {
    d.mismatched = d.pixels;
    d.max_channel_diff = 255;
    return d;
  }
  for (std::size_t p = 0; p < a.rgba.size(); p += 4) {
    int worst = 0;
    for (int c = 0; c < 4; ++c)
      worst = std::max(worst, std::abs(static_cast<int>(a.rgba[p + static_cast<std::size_t>(c)]) - static_cast<int>(b.rgba[p + static_cast<std::size_t>(c)])));
    d.max_channel_diff = std::max(d.max_channel_diff, worst);
    if (worst > tolerance) ++d.mismatched;
  }
  return d;
}

Result<VideoWriter> VideoWriter::open(const std::string& path, int w, int h, double fps, const std::string& ffmpeg) {
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext != ".mp4" && ext != ".gif") return Error(path + ": video output must end in .mp4 or .gif");
  if (ext == ".mp4" && (w % 2 || h % 2)) return Error(path + ": H.264 needs an even width and height, not " + std::to_string(w) + "x" + std::to_string(h));
  if (!(fps > 0 && fps <= 1000)) return Error(path + ": frame rate out of range");
  auto target = resolve_output(path);  // refuses unsafe links before any work
  if (!target) return target.error();
  VideoWriter v;
  v.path_ = path;
  // The temporary beside the file replaced, and ffmpeg's log (in the temporary folder: beside the
  // output it would be lost with it when that folder cannot be written) are made here, new and
  // ours (O_EXCL, no link followed), before ffmpeg writes into them: a name someone placed in a
  // shared folder cannot redirect its output.
  std::error_code ec;
  std::random_device rd;
  const std::string tag = std::to_string(::getpid()) + "-" + std::to_string(rd() % 1000000);
  v.tmp_ = std::filesystem::absolute(*target).string() + ".tmp" + tag + "~";
  v.log_ = (std::filesystem::temp_directory_path(ec) / ("segue-ffmpeg-" + tag + ".log")).string();
  for (const std::string* f : {&v.tmp_, &v.log_}) {
    const int fd = ::open(f->c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, f == &v.tmp_ ? 0644 : 0600);
    if (fd < 0) {
      const int e = errno;
      if (f == &v.log_) std::filesystem::remove(v.tmp_, ec);  // ours
      return Error(path + ": cannot create " + *f + ": " + std::strerror(e));
    }
    ::close(fd);
  }
  v.frame_bytes_ = static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 4;
  char rate[32];
  std::snprintf(rate, sizeof rate, "%.6g", fps);
  std::string cmd = shell_quote(ffmpeg) + " -nostdin -y -loglevel error -f rawvideo -pix_fmt rgba -s " + std::to_string(w) + "x" + std::to_string(h) + " -r " +
      rate + " -i - ";
  if (ext == ".mp4")
    cmd += "-c:v libx264 -preset veryfast -crf 20 -pix_fmt yuv420p -movflags +faststart -f mp4 ";
  else
    cmd += "-vf 'split[a][b];[a]palettegen=stats_mode=diff[p];[b][p]paletteuse=dither=bayer' -f gif ";
  cmd += shell_quote(v.tmp_) + " 2>" + shell_quote(v.log_);
  std::signal(SIGPIPE, SIG_IGN);  // a dying ffmpeg must give an error, not kill us
  v.pipe_ = popen(cmd.c_str(), "w");
  if (!v.pipe_) return Error(path + ": cannot start " + ffmpeg);
  return v;
}

VideoWriter::VideoWriter(VideoWriter&& o) noexcept
    : pipe_(std::exchange(o.pipe_, nullptr)),
      path_(std::move(o.path_)),
      tmp_(std::move(o.tmp_)),
      log_(std::move(o.log_)),
      frame_bytes_(o.frame_bytes_),
      frames_(o.frames_) {}

VideoWriter& VideoWriter::operator=(VideoWriter&& o) noexcept {
  std::swap(pipe_, o.pipe_);
  std::swap(path_, o.path_);
  std::swap(tmp_, o.tmp_);
  std::swap(log_, o.log_);
  std::swap(frame_bytes_, o.frame_bytes_);
  std::swap(frames_, o.frames_);
  return *this;
}

VideoWriter::~VideoWriter() {
  if (pipe_) {
    pclose(pipe_);
    std::error_code ec;
    std::filesystem::remove(tmp_, ec);
    std::filesystem::remove(log_, ec);
  }
}

Status VideoWriter::add(const std::vector<std::uint8_t>& rgba) {
  if (!pipe_) return Error(path_ + ": the video is closed");
  if (rgba.size() != frame_bytes_) return Error(path_ + ": frame of the wrong size");
  if (std::fwrite(rgba.data(), 1, rgba.size(), pipe_) != rgba.size()) return Error(path_ + ": ffmpeg stopped taking frames: " + tail_of(log_));
  ++frames_;
  return Ok{};
}

Status VideoWriter::finish() {
  if (!pipe_) return Error(path_ + ": the video is closed");
  const int rc = pclose(std::exchange(pipe_, nullptr));
  std::error_code ec;
  if (rc != 0) {
    const std::string log = tail_of(log_);
    std::filesystem::remove(tmp_, ec);
    std::filesystem::remove(log_, ec);
    return Error(path_ + ": ffmpeg failed: " + log);
  }
  std::filesystem::remove(log_, ec);
  auto target = resolve_output(path_);  // through the user's own links, as every output
  if (!target) {
    std::filesystem::remove(tmp_, ec);
    return target.error();
  }
  if (auto s = replace_file(tmp_, *target, path_); !s) {
    std::filesystem::remove(tmp_, ec);
    return s;
  }
  return Ok{};
}

}  // namespace segue
