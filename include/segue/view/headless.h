#pragma once
// Offscreen OpenGL without any X server: EGL on Mesa's surfaceless platform (called explicitly
// through eglGetPlatformDisplayEXT; a plain eglGetDisplay fails without DISPLAY), a 3.3 core
// context and a framebuffer object (RGBA8 + depth 24 / stencil 8) of the requested size.
// On this machine Mesa's llvmpipe renders it on the CPU.
#include <cstdint>
#include <memory>
#include <vector>

#include "segue/base/error.h"

namespace segue {

class HeadlessGl {
 public:
  static Result<std::unique_ptr<HeadlessGl>> create(int width, int height);
  ~HeadlessGl();
  HeadlessGl(const HeadlessGl&) = delete;
  HeadlessGl& operator=(const HeadlessGl&) = delete;

  int width() const { return w_; }
  int height() const { return h_; }
  void bind();  // makes the context current and binds the framebuffer
  // The framebuffer as RGBA rows, top row first (w * h * 4 bytes). Waits for the GPU (glFinish).
  void read_rgba(std::vector<std::uint8_t>& out);

 private:
  HeadlessGl() = default;
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int w_ = 0, h_ = 0;
};

}  // namespace segue
