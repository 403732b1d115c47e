#include "render_frames.h"

#include <cmath>

namespace segue::cli {
namespace {
double frame_time_of(const std::vector<Character>& cs) {
  const double dt = cs.empty() ? 0 : cs.front().clip.frame_time();
  return dt > 0 ? dt : 1.0 / 30;
}
}  // namespace

int render_frame_count(const std::vector<Character>& cs, const RenderSettings& s) {
  const double dt = frame_time_of(cs), fps = s.fps > 0 ? s.fps : 1.0 / dt;
  return static_cast<int>(std::floor((s.last - s.first) * dt * fps + 1e-9)) + 1;
}

Result<int> render_frames(OffscreenRenderer& off, const std::vector<Character>& cs, const RenderSettings& s,
                          const std::function<Status(const Image&, int)>& each) {
  SEGUE_ASSERT(!cs.empty(), "render_frames: no characters");
  const double dt = frame_time_of(cs), fps = s.fps > 0 ? s.fps : 1.0 / dt;
  const int w = off.width(), h = off.height();
  Camera cam = initial_camera(cs, s.camera, s.first, static_cast<double>(w) / h, s.yaw, s.pitch);
  const auto frames_at = [&](double t) {
    std::vector<int> frames;
    for (const Character& c : cs) frames.push_back(c.frame_at(t));
    return frames;
  };
  if (s.camera != CameraMode::Fixed) {
    cam.glue_set = false;
    follow_group(cam, cs, frames_at(s.first * dt));
  }
  Image im;
  const int count = render_frame_count(cs, s);
  for (int k = 0; k < count; ++k) {
    const std::vector<int> frames = frames_at(s.first * dt + k / fps);
    if (s.camera != CameraMode::Fixed) follow_group(cam, cs, frames);  // every motion stays in the picture
    off.render(build_draw_list(cs, frames, s.scene), cam, im, s.style);
    if (auto st = each(im, k); !st) return st.error();
  }
  return count;
}

}  // namespace segue::cli
