#include "segue/view/framing.h"

#include <algorithm>
#include <cmath>

#include "segue/clip/fk.h"

namespace segue {
namespace {
// A body-sized box around each character's body at its frame: the character fills most of the
// picture's height when it is alone.
void body_box(const std::vector<Character>& cs, const std::vector<int>& frames, Vec3& lo, Vec3& hi) {
  lo = {1e300, 0, 1e300};
  hi = {-1e300, 0, -1e300};
  for (std::size_t i = 0; i < cs.size(); ++i) {
    const Character& c = cs[i];
    const Vec3 root = c.body_position(i < frames.size() ? frames[i] : 0);
    const double h = c.height;
    lo = {std::min(lo.x, root.x - 0.3 * h), 0, std::min(lo.z, root.z - 0.3 * h)};
    hi = {std::max(hi.x, root.x + 0.3 * h), std::max(hi.y, h), std::max(hi.z, root.z + 0.3 * h)};
  }
}
}  // namespace

Camera initial_camera(const std::vector<Character>& cs, CameraMode mode, int frame, double aspect) {
  const Camera defaults;
  return initial_camera(cs, mode, frame, aspect, defaults.yaw, defaults.pitch);
}

Camera initial_camera(const std::vector<Character>& cs, CameraMode mode, int frame, double aspect, double yaw, double pitch) {
  Camera cam;
  cam.mode = mode;
  cam.yaw = yaw;
  cam.pitch = pitch;
  if (cs.empty()) return cam;
  if (mode == CameraMode::Fixed) {
    Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
    for (const Character& c : cs) {
      const Bounds b = motion_bounds(c.skeleton, c.clip);
      lo = {std::min(lo.x, b.min.x + c.offset.x), std::min(lo.y, b.min.y + c.offset.y), std::min(lo.z, b.min.z + c.offset.z)};
      hi = {std::max(hi.x, b.max.x + c.offset.x), std::max(hi.y, b.max.y + c.offset.y), std::max(hi.z, b.max.z + c.offset.z)};
    }
    cam.fit_box(lo, hi, aspect);
  } else {
    std::vector<int> frames;
    for (const Character& c : cs) frames.push_back(std::min(frame, std::max(0, c.clip.num_frames() - 1)));
    Vec3 lo, hi;
    body_box(cs, frames, lo, hi);
    cam.frame_box(lo, hi);
    // Far enough for the bodies as they stand at that frame too (a crab's tail above its height,
    // legs spread wider than a person's), a twentieth of the height past the farthest joint for
    // the mesh; a handle joint (Bandai's joint_Root on the floor) is not the body.
    const Vec3 mid = (lo + hi) * 0.5;
    double r = 0;
    for (std::size_t i = 0; i < cs.size(); ++i) {
      const auto p = joint_positions(cs[i], frames[i]);
      for (std::size_t j = cs[i].body != 0 ? 1 : 0; j < p.size(); ++j) r = std::max(r, length(p[j] - mid) + 0.05 * cs[i].height);
    }
    cam.distance = std::max(cam.distance, r / std::sin(cam.fov_y / 2) * 1.05);
    follow_group(cam, cs, frames);
  }
  return cam;
}

void arrange_side_by_side(std::vector<Character>& cs) {
  std::vector<Character*> all;
  for (Character& c : cs) all.push_back(&c);
  arrange_side_by_side(std::span<Character* const>(all));
}

void arrange_side_by_side(std::span<Character* const> cs) {
  if (cs.empty()) return;
  const Vec3 first = cs.front()->body_position(0) - cs.front()->offset;
  double x = first.x;
  for (std::size_t i = 0; i < cs.size(); ++i) {
    Character& c = *cs[i];
    c.offset = {};
    const Vec3 start = c.body_position(0);
    // Half-widths of the first frame's pose about the body (arms out count).
    double left = 0.25 * c.height, right = 0.25 * c.height;
    if (c.clip.num_frames() > 0)
      for (const Vec3& p : fk_positions(c.skeleton, c.clip, 0)) {
        left = std::max(left, start.x - p.x);
        right = std::max(right, p.x - start.x);
      }
    if (i > 0) x += left + 1.0 / c.metres_per_unit;
    c.offset = Vec3{x - start.x, 0, first.z - start.z};
    x += right;
  }
}

void follow_group(Camera& cam, const std::vector<Character>& cs, const std::vector<int>& frames) {
  if (cs.empty()) return;
  Vec3 lo, hi;
  body_box(cs, frames, lo, hi);
  // At the body's height, or higher when the travelling joint runs low (a root on the floor under
  // the hips): the middle of the body stays in the middle of the picture, feet and head inside it.
  const double root_y = cs.front().body_position(frames.empty() ? 0 : frames.front()).y;
  const Vec3 centre{(lo.x + hi.x) / 2, std::max(root_y, 0.5 * hi.y), (lo.z + hi.z) / 2};
  cam.follow(centre);
  if (cs.size() > 1) {
    const double needed = std::max(1e-6, length(hi - lo) * 0.5) / std::sin(cam.fov_y / 2) * 1.05;
    cam.distance = std::max(cam.distance, needed);
  }
}

}  // namespace segue
