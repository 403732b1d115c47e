#include "segue/view/offscreen.h"

#include <algorithm>

#include "segue/clip/fk.h"

namespace segue {

Camera initial_camera(const std::vector<Character>& cs, CameraMode mode, int frame) {
  Camera cam;
  cam.mode = mode;
  if (cs.empty()) return cam;
  if (mode == CameraMode::Fixed) {
    Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
    for (const Character& c : cs) {
      const Bounds b = motion_bounds(c.skeleton, c.clip);
      lo = {std::min(lo.x, b.min.x + c.offset.x), std::min(lo.y, b.min.y + c.offset.y), std::min(lo.z, b.min.z + c.offset.z)};
      hi = {std::max(hi.x, b.max.x + c.offset.x), std::max(hi.y, b.max.y + c.offset.y), std::max(hi.z, b.max.z + c.offset.z)};
    }
    cam.frame_box(lo, hi);
  } else {
    const Character& c = cs.front();
    const Vec3 root = c.body_position(frame);
    const double h = c.height;
    // A body-sized box around the root: the character fills most of the picture's height.
    cam.frame_box(Vec3{root.x - 0.3 * h, 0, root.z - 0.3 * h}, Vec3{root.x + 0.3 * h, h, root.z + 0.3 * h});
    cam.follow(root);
  }
  return cam;
}

void arrange_side_by_side(std::vector<Character>& cs) {
  double x = 0;
  for (std::size_t i = 0; i < cs.size(); ++i) {
    Character& c = cs[i];
    const Bounds b = motion_bounds(c.skeleton, c.clip);
    c.offset = Vec3{i == 0 ? 0.0 : x - b.min.x, 0, 0};
    x = b.max.x + c.offset.x + 1.0 / c.metres_per_unit;
  }
}

Result<std::unique_ptr<OffscreenRenderer>> OffscreenRenderer::create(int w, int h) {
  std::unique_ptr<OffscreenRenderer> r(new OffscreenRenderer());
  auto gl = HeadlessGl::create(w, h);
  if (!gl) return gl.error();
  r->gl_ = std::move(gl).value();
  r->gl_->bind();
  auto rr = Renderer::create();
  if (!rr) return rr.error();
  r->renderer_ = std::move(rr).value();
  return r;
}

OffscreenRenderer::~OffscreenRenderer() {
  if (gl_) gl_->bind();
  renderer_.reset();
  gl_.reset();
}

void OffscreenRenderer::render(const DrawList& list, const Camera& camera, Image& image, const RenderStyle& style) {
  gl_->bind();
  renderer_->draw(list, camera, 0, 0, gl_->width(), gl_->height(), style);
  image.width = gl_->width();
  image.height = gl_->height();
  gl_->read_rgba(image.rgba);
}

}  // namespace segue
