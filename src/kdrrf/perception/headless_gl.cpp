#include "kdrrf/perception/headless_gl.h"

#include <cstring>
#include <mutex>
#include <vector>

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <fmt/format.h>

namespace kdrrf {
namespace {

std::string eglError(const char* what) { return fmt::format("{} failed (EGL error 0x{:04x})", what, eglGetError()); }

template <typename F>
F extension(const char* name) {
  return reinterpret_cast<F>(eglGetProcAddress(name));
}

bool hasWord(const char* list, const char* word) {
  if (!list) return false;
  const size_t n = std::strlen(word);
  for (const char* p = std::strstr(list, word); p; p = std::strstr(p + 1, word))
    if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return true;
  return false;
}

// The process's EGL display on Mesa's software device, initialised on first use.
struct Display {
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLConfig config = nullptr;
  std::string error;  // why there is none
};

Display openDisplay() {
  Display d;
  const auto query_devices = extension<PFNEGLQUERYDEVICESEXTPROC>("eglQueryDevicesEXT");
  const auto device_string = extension<PFNEGLQUERYDEVICESTRINGEXTPROC>("eglQueryDeviceStringEXT");
  const auto platform_display = extension<PFNEGLGETPLATFORMDISPLAYEXTPROC>("eglGetPlatformDisplayEXT");
  if (!query_devices || !device_string || !platform_display) {
    d.error = "EGL has no device enumeration (EGL_EXT_device_enumeration, EGL_EXT_platform_device); install libegl1 "
              "and libegl-mesa0";
    return d;
  }
  EGLint count = 0;
  if (!query_devices(0, nullptr, &count) || count <= 0) {
    d.error = eglError("eglQueryDevicesEXT");
    return d;
  }
  std::vector<EGLDeviceEXT> devices(static_cast<size_t>(count));
  query_devices(count, devices.data(), &count);
  EGLDeviceEXT software = nullptr;
  for (EGLDeviceEXT dev : devices)
    if (hasWord(device_string(dev, EGL_EXTENSIONS), "EGL_MESA_device_software")) software = dev;
  if (!software) {
    d.error = fmt::format("none of EGL's {} devices is Mesa's software renderer (EGL_MESA_device_software); install "
                          "libegl-mesa0 and libgl1-mesa-dri",
                          count);
    return d;
  }
  EGLDisplay display = platform_display(EGL_PLATFORM_DEVICE_EXT, software, nullptr);
  if (display == EGL_NO_DISPLAY || !eglInitialize(display, nullptr, nullptr)) {
    d.error = eglError("eglInitialize on the software device");
    return d;
  }
  if (!hasWord(eglQueryString(display, EGL_EXTENSIONS), "EGL_KHR_surfaceless_context")) {
    d.error = "the EGL display has no EGL_KHR_surfaceless_context";
    return d;
  }
  const EGLint attributes[] = {EGL_RED_SIZE,   8, EGL_GREEN_SIZE,      8,  EGL_BLUE_SIZE,       8,
                               EGL_ALPHA_SIZE, 8, EGL_DEPTH_SIZE,      24, EGL_STENCIL_SIZE,    8,
                               EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_NONE};
  EGLint configs = 0;
  if (!eglChooseConfig(display, attributes, &d.config, 1, &configs) || configs < 1) {
    d.error = eglError("eglChooseConfig (8-bit RGBA, 24-bit depth, OpenGL)");
    return d;
  }
  d.display = display;
  return d;
}

const Display& display() {
  static std::once_flag once;
  static Display d;
  std::call_once(once, [] { d = openDisplay(); });
  return d;
}

}  // namespace

HeadlessGl::HeadlessGl() {
  const Display& d = display();
  if (d.display == EGL_NO_DISPLAY) throw PerceptionError("headless OpenGL: " + d.error);
  // eglBindAPI is per thread: bind OpenGL (not OpenGL ES) wherever a context is made.
  if (!eglBindAPI(EGL_OPENGL_API)) throw PerceptionError("headless OpenGL: " + eglError("eglBindAPI(OpenGL)"));
  context_ = eglCreateContext(d.display, d.config, EGL_NO_CONTEXT, nullptr);
  if (context_ == EGL_NO_CONTEXT) throw PerceptionError("headless OpenGL: " + eglError("eglCreateContext"));
}

HeadlessGl::~HeadlessGl() { eglDestroyContext(display().display, context_); }

HeadlessGl::Current::Current(const HeadlessGl& gl) {
  if (!eglMakeCurrent(display().display, EGL_NO_SURFACE, EGL_NO_SURFACE, gl.context_))
    throw PerceptionError("headless OpenGL: " + eglError("eglMakeCurrent"));
}

HeadlessGl::Current::~Current() { eglMakeCurrent(display().display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT); }

std::string HeadlessGl::renderer() const {
  const Current current(*this);
  // glGetString through EGL's loader keeps libGL's headers out of the build.
  using GetString = const unsigned char* (*)(unsigned int);
  const auto get_string = extension<GetString>("glGetString");
  constexpr unsigned int kGlRenderer = 0x1F01;
  const unsigned char* name = get_string ? get_string(kGlRenderer) : nullptr;
  return name ? reinterpret_cast<const char*>(name) : "unknown";
}

}  // namespace kdrrf
