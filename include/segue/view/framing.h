#pragma once
// Where characters stand and what the camera looks at when several are shown: the one framing
// rule of `segue render`, the viewer and the thumbnails. Lengths in metres (Character::make).
#include <span>
#include <vector>

#include "segue/view/camera.h"
#include "segue/view/scene.h"

namespace segue {

// The camera a fresh view starts with: from the front-right and a little above (or `yaw`,
// `pitch`); `mode` Fixed frames the characters' whole motion (their bodies over the clip: the path
// and the body, fitted to a picture of `aspect`), Glue and Track frame every character's body at
// `frame`.
Camera initial_camera(const std::vector<Character>& characters, CameraMode mode, int frame, double aspect = 16.0 / 9.0);
Camera initial_camera(const std::vector<Character>& characters, CameraMode mode, int frame, double aspect, double yaw, double pitch);

// Places characters side by side: each one's body at its first frame stands to the right (+X)
// of the previous one's, a metre and a body apart, level with the first in Z; so at the start
// they are in a row across the picture whatever their clips' paths. Overlaid: offsets zero.
void arrange_side_by_side(std::vector<Character>& characters);
// The same for characters held elsewhere (the viewer's opened files among its other characters):
// no copies of their clips.
void arrange_side_by_side(std::span<Character* const> characters);

// Track and Glue with several characters: the camera follows the middle of all their bodies at
// `frames` (one per character) and backs off when they no longer fit (it never moves closer by
// itself, so a zoom the user chose stays while it holds them all).
void follow_group(Camera& camera, const std::vector<Character>& characters, const std::vector<int>& frames);

}  // namespace segue
