// Internal to ugvmav_render (included only by its .cpp files): the EGL side of the offscreen
// renderer, device enumeration, the choice of a display and an OpenGL 3.3 core context with no
// surface. EGL types stay here; world/renderer.hpp, the public header, has none.
#pragma once

#define EGL_EGLEXT_PROTOTYPES 0
#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <string>

#include "world/renderer.hpp"

namespace ugvmav::world::detail {

/// The name of an EGL error code ("EGL_BAD_ALLOC", or "EGL error 0x...." for others).
std::string eglErrorName(EGLint error);

/// An EGL display and an OpenGL 3.3 core context without a surface, made current on the thread
/// that opens it.
struct EglContext {
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLContext context = EGL_NO_CONTEXT;

  /// Chooses the display (options.egl_device, or automatically: the first hardware device, Mesa
  /// surfaceless, a software device), creates the context, makes it current and describes it in
  /// `device`. Throws std::invalid_argument for an EGL device index this machine does not have,
  /// RenderError naming every attempt when none works.
  void open(const RendererOptions& options, RenderDevice& device);
  /// Makes the context current on the calling thread (binding OpenGL first); throws RenderError.
  void makeCurrent();
  /// Binds OpenGL and makes the context current so that its objects can be deleted; false when
  /// there is no context or it cannot be made current.
  bool beginRelease();
  /// Destroys the context and releases the thread's EGL state; the display stays initialised.
  void release();

 private:
  /// Tries one display: initialise, bind OpenGL, make a 3.3 core context current with no surface.
  bool tryDisplay(EGLDisplay candidate, RenderDevice& device, std::string& why);
};

}  // namespace ugvmav::world::detail
