#pragma once
// Headless rendering of characters to images: a HeadlessGl framebuffer and a Renderer, reused
// frame after frame (`segue render`, the archive's thumbnails, tests, the demo's preview).
#include <memory>
#include <vector>

#include "segue/view/camera.h"
#include "segue/view/framing.h"
#include "segue/view/headless.h"
#include "segue/view/image.h"
#include "segue/view/renderer.h"
#include "segue/view/scene.h"

namespace segue {

class OffscreenRenderer {
 public:
  static Result<std::unique_ptr<OffscreenRenderer>> create(int width, int height);
  // Releases its GL objects in its own context (names are per context: deleting them in another
  // one would delete someone else's).
  ~OffscreenRenderer();
  OffscreenRenderer(const OffscreenRenderer&) = delete;
  OffscreenRenderer& operator=(const OffscreenRenderer&) = delete;
  int width() const { return gl_->width(); }
  int height() const { return gl_->height(); }
  // Draws `list` from `camera` and reads the pixels back into `image`.
  void render(const DrawList& list, const Camera& camera, Image& image, const RenderStyle& style = {});

 private:
  OffscreenRenderer() = default;
  std::unique_ptr<HeadlessGl> gl_;
  std::unique_ptr<Renderer> renderer_;
};

}  // namespace segue
