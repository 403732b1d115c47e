#pragma once
// The picture loop of `segue render`, shared with the Python module: characters drawn frame by
// frame with the camera framing them (view/framing.h), each picture handed to `each`.
#include <functional>
#include <vector>

#include "segue/base/error.h"
#include "segue/view/offscreen.h"

namespace segue::cli {

struct RenderSettings {
  CameraMode camera = CameraMode::Track;
  SceneOptions scene;
  RenderStyle style;
  double yaw = 0.6, pitch = 0.3;  // radians: about the vertical (0: looking along -Z) and above the ground
  double fps = 0;                 // pictures per second of motion (0: the first character's frame rate)
  int first = 0, last = 0;        // frames of the first character drawn, inclusive
};

// Pictures at times first * dt + k / fps up to the last frame; `each(picture, k)` gets each one
// (and may stop the loop with an error). Returns the number drawn.
Result<int> render_frames(OffscreenRenderer& renderer, const std::vector<Character>& characters, const RenderSettings& settings,
                          const std::function<Status(const Image&, int)>& each);

// How many pictures render_frames draws.
int render_frame_count(const std::vector<Character>& characters, const RenderSettings& settings);

}  // namespace segue::cli
