#pragma once
// The viewer's camera: an orbit around a target point (yaw about +Y, pitch above the ground,
// distance), perspective. Y is up, right-handed, lengths in the motion's own units. The 2003 thesis's
// three modes decide what the target does as the motion plays:
//   Fixed  (the 2003 thesis's "reset") the target stays where it was put (reset: the origin);
//   Glue   the camera stays where it is and turns to keep looking at the root;
//   Track  the camera moves with the root, keeping its angle and distance.
// Matrices are column-major float[16] (OpenGL's layout): m[col * 4 + row].
#include <array>

#include "segue/math/vec3.h"

namespace segue {

using Mat4 = std::array<float, 16>;
Mat4 mat4_mul(const Mat4& a, const Mat4& b);
Mat4 mat4_look_at(const Vec3& eye, const Vec3& target, const Vec3& up);
Mat4 mat4_perspective(double fov_y_radians, double aspect, double near, double far);

enum class CameraMode { Fixed, Glue, Track };

struct Camera {
  CameraMode mode = CameraMode::Track;
  Vec3 target{0, 0, 0};
  double yaw = 0.6, pitch = 0.35, distance = 400;  // radians, radians, length units
  double fov_y = 0.8;                              // radians
  Vec3 eye_glued{};                                // Glue: where the camera stays
  bool glue_set = false;

  Vec3 eye() const;
  Mat4 view() const;
  Mat4 projection(double aspect) const;
  // Pixel (x right, y down) of a world point in a w x h image; false behind the camera.
  bool project(const Vec3& p, int w, int h, double& x, double& y) const;

  // The ray through pixel (x, y): origin at the eye, unit direction. Where it meets the ground
  // (y = 0): false if it points up or along it.
  void ray(double x, double y, int w, int h, Vec3& origin, Vec3& direction) const;
  bool ground_point(double x, double y, int w, int h, Vec3& out) const;

  // Follows the root per the mode (call every frame with the character's root position).
  void follow(const Vec3& root);
  // Looks at the box from the current angles, far enough to fit it.
  void frame_box(const Vec3& lo, const Vec3& hi);
  // Looks at the box's centre from the current yaw and pitch, as close as keeps all 8 corners in
  // a picture of that aspect (with a 5% margin): a long flat path fills the width instead of
  // leaving the body small in a sphere around it.
  void fit_box(const Vec3& lo, const Vec3& hi, double aspect);
  // Mouse: orbit by pixels, pan by pixels (in the view plane), zoom by wheel steps.
  void orbit(double dx, double dy);
  void pan(double dx, double dy, int viewport_height);
  void zoom(double steps);
  void reset();  // the 2003 thesis's reset: look at the origin
};

}  // namespace segue
