#pragma once
// OpenGL 3.3 core drawing of a DrawList (scene.h): a ground plane with a one-metre grid, planar
// shadows (stencilled so overlaps do not darken twice), instanced capsules (cylinder + sphere
// joints) shaded with a key light and a sky/ground hemisphere, or flat thin bones in line mode,
// root trajectories and contact markers. The same code draws into the viewer's window (GLFW) and
// into an offscreen framebuffer (headless.h). Needs a current GL 3.3 core context with a
// depth+stencil buffer; the caller owns the context.
#include <memory>
#include <string>

#include "segue/base/error.h"
#include "segue/view/camera.h"
#include "segue/view/scene.h"

namespace segue {

struct RenderStyle {
  Color background{0.80f, 0.84f, 0.88f, 1};
  Color ground{0.93f, 0.93f, 0.91f, 1};
  Color grid{0.70f, 0.71f, 0.72f, 1};
  float shadow_alpha = 0.30f;
  bool grid_on = true, shadow_on = true;
  // Skinned bodies cast their meshes' shadows (exact, a second pass over every triangle), or,
  // off, the shadows of capsules along their bones (nearly free; the viewer turns this off when
  // bodies hold many vertices, to keep 60 frames/s on a software renderer).
  bool mesh_shadows = true;
};

class Renderer {
 public:
  // Compiles shaders and uploads the meshes; errors carry the GL info log.
  static Result<std::unique_ptr<Renderer>> create();
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Clears and draws into the bound framebuffer's viewport (x, y, w, h in pixels).
  void draw(const DrawList& list, const Camera& camera, int x, int y, int w, int h, const RenderStyle& style = {});
  // Extra lines in world space (a sketched path), drawn over the ground.
  void draw_lines(const std::vector<DrawList::Line>& lines, const Camera& camera, int w, int h);

 private:
  Renderer() = default;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace segue
