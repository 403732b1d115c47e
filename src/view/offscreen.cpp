#include "segue/view/offscreen.h"

#include <algorithm>

#include "segue/clip/fk.h"

namespace segue {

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
