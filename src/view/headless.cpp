#include "segue/view/headless.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>

#include <cstring>
#include <string>

namespace segue {

struct HeadlessGl::Impl {
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLContext context = EGL_NO_CONTEXT;
  GLuint fbo = 0, color = 0, depth = 0;
};

Result<std::unique_ptr<HeadlessGl>> HeadlessGl::create(int w, int h) {
  if (w < 1 || h < 1 || w > 16384 || h > 16384) return Error("headless GL: size " + std::to_string(w) + "x" + std::to_string(h) + " out of range 1..16384");
  std::unique_ptr<HeadlessGl> g(new HeadlessGl());
  g->impl_ = std::make_unique<Impl>();
  g->w_ = w;
  g->h_ = h;
  Impl& m = *g->impl_;
  const auto get_platform_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
  if (!get_platform_display) return Error("headless GL: EGL lacks eglGetPlatformDisplayEXT (install libegl-mesa0)");
  m.display = get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  EGLint major = 0, minor = 0;
  if (m.display == EGL_NO_DISPLAY || !eglInitialize(m.display, &major, &minor))
    return Error("headless GL: cannot open Mesa's surfaceless EGL display (error 0x" + std::to_string(eglGetError()) +
                 "; install libegl-mesa0 libgl1-mesa-dri)");
  const EGLint config_attrs[] = {EGL_SURFACE_TYPE,
                                 EGL_PBUFFER_BIT,
                                 EGL_RENDERABLE_TYPE,
                                 EGL_OPENGL_BIT,
                                 EGL_RED_SIZE,
                                 8,
                                 EGL_GREEN_SIZE,
                                 8,
                                 EGL_BLUE_SIZE,
                                 8,
                                 EGL_ALPHA_SIZE,
                                 8,
                                 EGL_DEPTH_SIZE,
                                 24,
                                 EGL_STENCIL_SIZE,
                                 8,
                                 EGL_NONE};
  EGLConfig config;
  EGLint count = 0;
  if (!eglChooseConfig(m.display, config_attrs, &config, 1, &count) || count < 1) return Error("headless GL: no RGBA8 + depth/stencil EGL config");
  if (!eglBindAPI(EGL_OPENGL_API)) return Error("headless GL: EGL cannot bind desktop OpenGL");
  const EGLint ctx_attrs[] = {EGL_CONTEXT_MAJOR_VERSION,           3,       EGL_CONTEXT_MINOR_VERSION, 3, EGL_CONTEXT_OPENGL_PROFILE_MASK,
                              EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
  m.context = eglCreateContext(m.display, config, EGL_NO_CONTEXT, ctx_attrs);
  if (m.context == EGL_NO_CONTEXT) return Error("headless GL: cannot create an OpenGL 3.3 core context");
  if (!eglMakeCurrent(m.display, EGL_NO_SURFACE, EGL_NO_SURFACE, m.context)) return Error("headless GL: cannot make the context current (surfaceless)");
  glGenFramebuffers(1, &m.fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, m.fbo);
  glGenRenderbuffers(1, &m.color);
  glBindRenderbuffer(GL_RENDERBUFFER, m.color);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, w, h);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, m.color);
  glGenRenderbuffers(1, &m.depth);
  glBindRenderbuffer(GL_RENDERBUFFER, m.depth);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH24_STENCIL8, w, h);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_STENCIL_ATTACHMENT, GL_RENDERBUFFER, m.depth);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) return Error("headless GL: the framebuffer is incomplete");
  return g;
}

HeadlessGl::~HeadlessGl() {
  if (!impl_) return;
  Impl& m = *impl_;
  if (m.context != EGL_NO_CONTEXT) {
    eglMakeCurrent(m.display, EGL_NO_SURFACE, EGL_NO_SURFACE, m.context);
    glDeleteRenderbuffers(1, &m.color);
    glDeleteRenderbuffers(1, &m.depth);
    glDeleteFramebuffers(1, &m.fbo);
    eglMakeCurrent(m.display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(m.display, m.context);
  }
  // No eglTerminate: the surfaceless display is one per process, shared by every context on it;
  // terminating it would destroy contexts created since.
}

void HeadlessGl::bind() {
  eglMakeCurrent(impl_->display, EGL_NO_SURFACE, EGL_NO_SURFACE, impl_->context);
  glBindFramebuffer(GL_FRAMEBUFFER, impl_->fbo);
}

void HeadlessGl::read_rgba(std::vector<std::uint8_t>& out) {
  const std::size_t row = static_cast<std::size_t>(w_) * 4;
  out.resize(row * static_cast<std::size_t>(h_));
  glBindFramebuffer(GL_FRAMEBUFFER, impl_->fbo);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glFinish();
  glReadPixels(0, 0, w_, h_, GL_RGBA, GL_UNSIGNED_BYTE, out.data());
  // GL's rows run bottom-up.
  std::vector<std::uint8_t> tmp(row);
  for (int y = 0; y < h_ / 2; ++y) {
    std::uint8_t* a = out.data() + static_cast<std::size_t>(y) * row;
    std::uint8_t* b = out.data() + static_cast<std::size_t>(h_ - 1 - y) * row;
    std::memcpy(tmp.data(), a, row);
    std::memcpy(a, b, row);
    std::memcpy(b, tmp.data(), row);
  }
}

}  // namespace segue
