// A headless OpenGL context for offscreen rendering, with no display and no GPU: EGL on Mesa's
// software device (llvmpipe), chosen explicitly (EGL_EXT_device_enumeration, the device with
// EGL_MESA_device_software), so that a machine with a GPU renders the same pixels as one without.
// The context has no surface (EGL_KHR_surfaceless_context): MuJoCo renders into its own offscreen
// framebuffer object.
//
// One context per renderer (so per executor and per thread). EGL's display is one per process and
// is initialised once and never terminated: eglTerminate would pull it from under the contexts of
// other threads. A context is current only inside a Current scope, so that a renderer built on one
// thread can render on another.
#pragma once

#include <stdexcept>
#include <string>

namespace kdrrf {

class PerceptionError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class HeadlessGl {
 public:
  // Throws PerceptionError with EGL's error when there is no software device or no context.
  HeadlessGl();
  ~HeadlessGl();
  HeadlessGl(const HeadlessGl&) = delete;
  HeadlessGl& operator=(const HeadlessGl&) = delete;

  // Makes the context current on this thread for the scope's life.
  class Current {
   public:
    explicit Current(const HeadlessGl& gl);
    ~Current();
    Current(const Current&) = delete;
    Current& operator=(const Current&) = delete;
  };

  // GL_RENDERER of the context, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)".
  std::string renderer() const;

 private:
  void* context_ = nullptr;  // EGLContext
};

}  // namespace kdrrf
