#include "world/egl_context.hpp"

#include <GL/gl.h>
#include <fmt/format.h>

#include <cstdlib>
#include <cstring>
#include <mutex>
#include <set>
#include <stdexcept>
#include <vector>

#ifndef EGL_PLATFORM_SURFACELESS_MESA
#define EGL_PLATFORM_SURFACELESS_MESA 0x31DD
#endif
#ifndef EGL_PLATFORM_DEVICE_EXT
#define EGL_PLATFORM_DEVICE_EXT 0x313F
#endif
#ifndef EGL_DRM_DEVICE_FILE_EXT
#define EGL_DRM_DEVICE_FILE_EXT 0x3233
#endif
#ifndef EGL_NO_CONFIG_KHR
#define EGL_NO_CONFIG_KHR ((EGLConfig)0)
#endif

namespace ugvmav::world {
namespace detail {

std::string eglErrorName(EGLint error) {
  switch (error) {
    case EGL_SUCCESS:
      return "EGL_SUCCESS";
    case EGL_NOT_INITIALIZED:
      return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ACCESS:
      return "EGL_BAD_ACCESS";
    case EGL_BAD_ALLOC:
      return "EGL_BAD_ALLOC";
    case EGL_BAD_ATTRIBUTE:
      return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONFIG:
      return "EGL_BAD_CONFIG";
    case EGL_BAD_CONTEXT:
      return "EGL_BAD_CONTEXT";
    case EGL_BAD_DISPLAY:
      return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH:
      return "EGL_BAD_MATCH";
    case EGL_BAD_PARAMETER:
      return "EGL_BAD_PARAMETER";
    default:
      return fmt::format("EGL error 0x{:04x}", error);
  }
}

namespace {

bool hasExtension(const char* list, const char* name) {
  if (list == nullptr) return false;
  const std::size_t length = std::strlen(name);
  for (const char* at = std::strstr(list, name); at != nullptr; at = std::strstr(at + 1, name)) {
    if ((at == list || at[-1] == ' ') && (at[length] == ' ' || at[length] == '\0')) return true;
  }
  return false;
}

struct EglFunctions {
  PFNEGLQUERYDEVICESEXTPROC queryDevices = nullptr;
  PFNEGLQUERYDEVICESTRINGEXTPROC queryDeviceString = nullptr;
  PFNEGLGETPLATFORMDISPLAYEXTPROC getPlatformDisplay = nullptr;
  const char* client_extensions = nullptr;
};

const EglFunctions& eglFunctions() {
  static const EglFunctions functions = [] {
    EglFunctions f;
    f.client_extensions = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    if (f.client_extensions == nullptr) eglGetError();  // EGL 1.4 without client extensions
    f.queryDevices =
        reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
    f.queryDeviceString = reinterpret_cast<PFNEGLQUERYDEVICESTRINGEXTPROC>(
        eglGetProcAddress("eglQueryDeviceStringEXT"));
    f.getPlatformDisplay = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
        eglGetProcAddress("eglGetPlatformDisplayEXT"));
    return f;
  }();
  return functions;
}

struct DeviceEntry {
  EGLDeviceEXT handle = nullptr;
  bool hardware = false;
  std::string description;
};

std::vector<DeviceEntry> enumerateDevices() {
  const EglFunctions& f = eglFunctions();
  std::vector<DeviceEntry> entries;
  if (!hasExtension(f.client_extensions, "EGL_EXT_device_enumeration") &&
      !hasExtension(f.client_extensions, "EGL_EXT_device_base"))
    return entries;
  if (f.queryDevices == nullptr || f.queryDeviceString == nullptr) return entries;
  EGLint count = 0;
  if (!f.queryDevices(0, nullptr, &count) || count <= 0) return entries;
  std::vector<EGLDeviceEXT> devices(static_cast<std::size_t>(count));
  if (!f.queryDevices(count, devices.data(), &count)) return entries;
  devices.resize(static_cast<std::size_t>(count));
  for (EGLDeviceEXT device : devices) {
    DeviceEntry entry;
    entry.handle = device;
    const char* extensions = f.queryDeviceString(device, EGL_EXTENSIONS);
    // Mesa marks its CPU device (llvmpipe / softpipe) with EGL_MESA_device_software.
    entry.hardware = !hasExtension(extensions, "EGL_MESA_device_software");
    std::string file;
    if (hasExtension(extensions, "EGL_EXT_device_drm")) {
      if (const char* name = f.queryDeviceString(device, EGL_DRM_DEVICE_FILE_EXT)) file = name;
    }
    if (file.empty() && hasExtension(extensions, "EGL_EXT_device_drm_render_node")) {
      // EGL_DRM_RENDER_NODE_FILE_EXT
      if (const char* name = f.queryDeviceString(device, 0x3377)) file = name;
    }
    entry.description =
        fmt::format("{}, {}", entry.hardware ? "hardware" : "software",
                    file.empty() ? std::string(extensions ? extensions : "") : file);
    eglGetError();  // a string a device does not have leaves an error behind
    entries.push_back(entry);
  }
  return entries;
}

// Displays are shared by everything in the process that opens them (EGL gives the same handle for
// the same platform and device). Each is initialised once and stays so until the process ends:
// eglTerminate unloads Mesa's driver, which leaves a few allocations behind on every unload
// (LeakSanitizer reports them, from a module that is gone), and initialising again costs a
// driver load per renderer.
bool initializeDisplay(EGLDisplay display, std::string& why) {
  static std::mutex mutex;
  static std::set<EGLDisplay> initialized;
  std::lock_guard<std::mutex> lock(mutex);
  if (initialized.count(display) != 0) return true;
  EGLint major = 0, minor = 0;
  if (!eglInitialize(display, &major, &minor)) {
    why = "eglInitialize failed: " + eglErrorName(eglGetError());
    return false;
  }
  initialized.insert(display);
  return true;
}

std::string glString(GLenum name) {
  const GLubyte* value = glGetString(name);
  return value != nullptr ? reinterpret_cast<const char*>(value) : "?";
}

}  // namespace

bool EglContext::tryDisplay(EGLDisplay candidate, RenderDevice& device, std::string& why) {
  if (candidate == EGL_NO_DISPLAY) {
    why = "no display: " + eglErrorName(eglGetError());
    return false;
  }
  if (!initializeDisplay(candidate, why)) return false;
  const char* extensions = eglQueryString(candidate, EGL_EXTENSIONS);
  if (!hasExtension(extensions, "EGL_KHR_surfaceless_context")) {
    why = "no EGL_KHR_surfaceless_context";
    return false;
  }
  if (!eglBindAPI(EGL_OPENGL_API)) {
    why = "eglBindAPI(EGL_OPENGL_API) failed: " + eglErrorName(eglGetError());
    return false;
  }
  const EGLint config_attributes[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE,
                                      EGL_OPENGL_BIT, EGL_NONE};
  EGLConfig config = nullptr;
  EGLint configs = 0;
  if (!eglChooseConfig(candidate, config_attributes, &config, 1, &configs) || configs < 1) {
    eglGetError();
    if (!hasExtension(extensions, "EGL_KHR_no_config_context")) {
      why = "no OpenGL config and no EGL_KHR_no_config_context";
      return false;
    }
    config = EGL_NO_CONFIG_KHR;
  }
  const EGLint context_attributes[] = {EGL_CONTEXT_MAJOR_VERSION,
                                       3,
                                       EGL_CONTEXT_MINOR_VERSION,
                                       3,
                                       EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                       EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                       EGL_NONE};
  const EGLContext created =
      eglCreateContext(candidate, config, EGL_NO_CONTEXT, context_attributes);
  if (created == EGL_NO_CONTEXT) {
    why = "no OpenGL 3.3 core context: " + eglErrorName(eglGetError());
    return false;
  }
  if (!eglMakeCurrent(candidate, EGL_NO_SURFACE, EGL_NO_SURFACE, created)) {
    why = "eglMakeCurrent failed: " + eglErrorName(eglGetError());
    eglDestroyContext(candidate, created);
    return false;
  }
  display = candidate;
  context = created;
  if (const char* vendor = eglQueryString(candidate, EGL_VENDOR)) device.egl_vendor = vendor;
  device.vendor = glString(GL_VENDOR);
  device.renderer = glString(GL_RENDERER);
  device.gl_version = glString(GL_VERSION);
  return true;
}

void EglContext::open(const RendererOptions& options, RenderDevice& device) {
  const EglFunctions& f = eglFunctions();
  const std::vector<DeviceEntry> devices = enumerateDevices();
  std::vector<std::string> tried;
  auto try_device = [&](int index) {
    std::string why;
    const DeviceEntry& entry = devices[static_cast<std::size_t>(index)];
    const EGLDisplay candidate =
        f.getPlatformDisplay != nullptr
            ? f.getPlatformDisplay(EGL_PLATFORM_DEVICE_EXT, entry.handle, nullptr)
            : EGL_NO_DISPLAY;
    if (tryDisplay(candidate, device, why)) {
      device.platform = "device";
      device.index = index;
      device.hardware = entry.hardware;
      return true;
    }
    tried.push_back(fmt::format("EGL device {} ({}): {}", index, entry.description, why));
    return false;
  };
  if (options.egl_device >= 0) {
    if (options.egl_device >= static_cast<int>(devices.size())) {
      std::string known;
      for (std::size_t i = 0; i < devices.size(); ++i)
        known += fmt::format("{}{}: {}", i ? "; " : "", i, devices[i].description);
      throw std::invalid_argument(fmt::format(
          "EGL device {} does not exist on this machine ({} device{}{}{})", options.egl_device,
          devices.size(), devices.size() == 1 ? "" : "s", devices.empty() ? "" : ": ", known));
    }
    if (try_device(options.egl_device)) return;
  } else {
    for (std::size_t i = 0; i < devices.size(); ++i)
      if (devices[i].hardware && try_device(static_cast<int>(i))) return;
    if (hasExtension(f.client_extensions, "EGL_MESA_platform_surfaceless") &&
        f.getPlatformDisplay != nullptr) {
      std::string why;
      const EGLDisplay candidate =
          f.getPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
      if (tryDisplay(candidate, device, why)) {
        device.platform = "surfaceless";
        device.index = -1;
        device.hardware = device.renderer.find("llvmpipe") == std::string::npos &&
                          device.renderer.find("softpipe") == std::string::npos;
        return;
      }
      tried.push_back("Mesa surfaceless platform: " + why);
    } else {
      tried.push_back("Mesa surfaceless platform: not offered by this EGL library");
    }
    for (std::size_t i = 0; i < devices.size(); ++i)
      if (!devices[i].hardware && try_device(static_cast<int>(i))) return;
  }
  if (devices.empty()) tried.push_back("EGL device enumeration: no devices");
  std::string message = "renderer: no EGL display with an OpenGL 3.3 core context could be made";
  for (const std::string& attempt : tried) message += "\n  tried " + attempt;
  message +=
      "\n  (on a machine without a GPU install Mesa's EGL and DRI drivers: libegl-mesa0 "
      "libgl1-mesa-dri)";
  throw RenderError(message);
}

void EglContext::makeCurrent() {
  // The bound API is per thread (OpenGL ES by default): bind OpenGL first, or another thread
  // would neither see nor release this context.
  eglBindAPI(EGL_OPENGL_API);
  if (eglGetCurrentContext() != context &&
      !eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context)) {
    throw RenderError("renderer: eglMakeCurrent failed: " + eglErrorName(eglGetError()));
  }
}

bool EglContext::beginRelease() {
  eglBindAPI(EGL_OPENGL_API);
  return context != EGL_NO_CONTEXT &&
         (eglGetCurrentContext() == context ||
          eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context));
}

void EglContext::release() {
  if (context != EGL_NO_CONTEXT) {
    eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(display, context);
    context = EGL_NO_CONTEXT;
  }
  display = EGL_NO_DISPLAY;  // stays initialised (initializeDisplay)
  eglReleaseThread();
}

}  // namespace detail

int eglDeviceFromEnvironment() {
  const char* value = std::getenv("UGVMAV_EGL_DEVICE");
  if (value == nullptr || *value == '\0') return -1;
  const std::string text(value);
  if (text.size() > 6 || text.find_first_not_of("0123456789") != std::string::npos) {
    throw std::invalid_argument("UGVMAV_EGL_DEVICE: must be a device index 0, 1, ... (" + text +
                                ")");
  }
  return std::stoi(text);
}

}  // namespace ugvmav::world
