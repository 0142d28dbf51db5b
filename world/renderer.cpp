#include "world/renderer.hpp"

#define EGL_EGLEXT_PROTOTYPES 0
#define GL_GLEXT_PROTOTYPES 1
#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/gl.h>
#include <GL/glext.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <set>

#include "world/geometry.hpp"
#include "world/ray_caster_backends.hpp"
#include "world/textures.hpp"
#include "world/triangle_mesh.hpp"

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

// ---------------------------------------------------------------------------------------------
// Intrinsics, frames, device descriptions.

CameraIntrinsics CameraIntrinsics::fromHorizontalFov(int width, int height, double fov_horizontal) {
  CameraIntrinsics intrinsics;
  intrinsics.width = width;
  intrinsics.height = height;
  intrinsics.fx = 0.5 * width / std::tan(0.5 * fov_horizontal);
  intrinsics.fy = intrinsics.fx;
  intrinsics.cx = 0.5 * (width - 1);
  intrinsics.cy = 0.5 * (height - 1);
  return intrinsics;
}

double CameraIntrinsics::fovHorizontal() const { return 2.0 * std::atan(0.5 * width / fx); }
double CameraIntrinsics::fovVertical() const { return 2.0 * std::atan(0.5 * height / fy); }

void CameraIntrinsics::validate(const std::string& where) const {
  auto fail = [&](const char* key, double value) {
    throw std::invalid_argument(where + "." + key + ": out of range (" +
                                fmt::format("{:g}", value) + ")");
  };
  if (!(width >= 1 && width <= 8192)) fail("width", width);
  if (!(height >= 1 && height <= 8192)) fail("height", height);
  if (!(fx > 0.0 && std::isfinite(fx))) fail("fx", fx);
  if (!(fy > 0.0 && std::isfinite(fy))) fail("fy", fy);
  if (!std::isfinite(cx)) fail("cx", cx);
  if (!std::isfinite(cy)) fail("cy", cy);
  if (!(near_plane > 0.0)) fail("near_plane", near_plane);
  if (!(far_plane > near_plane && std::isfinite(far_plane))) fail("far_plane", far_plane);
}

std::vector<std::uint16_t> RenderedFrame::depthMillimetres() const {
  std::vector<std::uint16_t> out(depth.size());
  for (std::size_t i = 0; i < depth.size(); ++i) {
    const double millimetres = std::round(static_cast<double>(depth[i]) * 1000.0);
    out[i] =
        depth[i] <= 0.0f ? 0 : static_cast<std::uint16_t>(std::clamp(millimetres, 1.0, 65535.0));
  }
  return out;
}

std::string RenderDevice::describe() const {
  std::string where = platform == "device" ? fmt::format("EGL device {}", index)
                                           : std::string("Mesa surfaceless platform");
  return fmt::format("{} ({}), {}, {}, {}", renderer, vendor, gl_version, where,
                     hardware ? "hardware" : "software");
}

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

namespace {

// ---------------------------------------------------------------------------------------------
// EGL.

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

// ---------------------------------------------------------------------------------------------
// GL helpers.

const char* kVertexShader = R"(#version 330 core
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(location = 2) in vec3 texcoord_layer;
uniform mat4 view;
uniform mat4 projection;
out vec3 world_normal;
out vec3 texcoord;
out float eye_depth;
void main() {
  vec4 eye = view * vec4(position, 1.0);
  eye_depth = -eye.z;
  world_normal = normal;
  texcoord = texcoord_layer;
  gl_Position = projection * eye;
}
)";

const char* kFragmentShader = R"(#version 330 core
in vec3 world_normal;
in vec3 texcoord;
in float eye_depth;
uniform sampler2DArray textures;
uniform int marker_layer;
uniform vec3 marker_surround;
uniform vec3 light_direction;
layout(location = 0) out vec4 colour;
layout(location = 1) out float depth;
void main() {
  // Sampled outside any branch: implicit derivatives (the mip level) are defined only in uniform
  // control flow.
  vec3 sampled = texture(textures, texcoord).rgb;
  bool off_marker = any(lessThan(texcoord.xy, vec2(0.0))) || any(greaterThan(texcoord.xy, vec2(1.0)));
  vec3 albedo = int(texcoord.z + 0.5) == marker_layer && off_marker ? marker_surround : sampled;
  float diffuse = abs(dot(normalize(world_normal), light_direction));
  colour = vec4(albedo * (0.45 + 0.55 * diffuse), 1.0);
  depth = eye_depth;
}
)";

// Vertex layout: position, normal, (u, v, texture layer).
struct Vertex {
  float position[3];
  float normal[3];
  float texcoord[3];
};

GLuint compileShader(GLenum kind, const char* source) {
  const GLuint shader = glCreateShader(kind);
  glShaderSource(shader, 1, &source, nullptr);
  glCompileShader(shader);
  GLint ok = 0;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048] = {};
    glGetShaderInfoLog(shader, sizeof(log) - 1, nullptr, log);
    glDeleteShader(shader);
    throw RenderError(std::string("renderer: shader does not compile: ") + log);
  }
  return shader;
}

std::string glString(GLenum name) {
  const GLubyte* value = glGetString(name);
  return value != nullptr ? reinterpret_cast<const char*>(value) : "?";
}

void checkGl(const char* what) {
  const GLenum error = glGetError();
  if (error != GL_NO_ERROR)
    throw RenderError(fmt::format("renderer: OpenGL error 0x{:04x} in {}", error, what));
}

// Texture coordinates and layer of a static triangle from what it belongs to.
Material wallMaterial(int solid_index) {
  const std::uint32_t h = static_cast<std::uint32_t>(solid_index) * 2654435761u;
  switch ((h >> 8) % 3) {
    case 0:
      return Material::WallPosters;
    case 1:
      return Material::WallBoard;
    default:
      return Material::WallPlain;
  }
}

void appendTriangle(std::vector<Vertex>& out, const Eigen::Vector3d corners[3],
                    const Eigen::Vector2d uv[3], Material material) {
  Eigen::Vector3d normal = (corners[1] - corners[0]).cross(corners[2] - corners[0]);
  const double length = normal.norm();
  normal = length > 0 ? Eigen::Vector3d(normal / length) : Eigen::Vector3d::UnitZ();
  for (int k = 0; k < 3; ++k) {
    Vertex vertex;
    for (int c = 0; c < 3; ++c) {
      vertex.position[c] = static_cast<float>(corners[k][c]);
      vertex.normal[c] = static_cast<float>(normal[c]);
    }
    vertex.texcoord[0] = static_cast<float>(uv[k].x());
    vertex.texcoord[1] = static_cast<float>(uv[k].y());
    vertex.texcoord[2] = static_cast<float>(static_cast<int>(material));
    out.push_back(vertex);
  }
}

// The static world as vertices, three per triangle (faces are flat-shaded and textured on their
// own), in the triangle order of staticWorldMesh.
std::vector<Vertex> staticVertices(const Scene& scene) {
  const std::vector<Solid> solids = sceneSolids(scene);
  const TriangleMesh mesh = staticWorldMesh(scene, solids);
  std::vector<Vertex> out, floor;
  out.reserve(mesh.triangles.size() * 3);
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    Eigen::Vector3d corners[3];
    for (int k = 0; k < 3; ++k) corners[k] = mesh.vertices[mesh.triangles[t][k]].cast<double>();
    const Eigen::Vector3d normal =
        (corners[1] - corners[0]).cross(corners[2] - corners[0]).normalized();
    const bool horizontal = std::abs(normal.z()) > 0.7;
    const int source = mesh.source[t];
    Material material = Material::Carpet;
    const Solid* solid = source >= 0 ? &solids[static_cast<std::size_t>(source)] : nullptr;
    double tile = 1.0;       // m of surface per texture
    bool whole_top = false;  // the texture once over the solid's top (desks, boxes)
    if (solid != nullptr) {
      switch (solid->source) {
        case SolidSource::OuterWall:
        case SolidSource::Wall:
          material = horizontal ? Material::WallPlain : wallMaterial(source);
          tile = 2.5;
          break;
        case SolidSource::MapCells:
          material = Material::MapWall;
          break;
        case SolidSource::Object: {
          const SceneObject& object = scene.objects[static_cast<std::size_t>(solid->source_index)];
          if (object.type == ObjectType::Desk) {
            const bool top = horizontal && normal.z() > 0 && solid->z_max >= object.height - 1e-9;
            material = top ? Material::DeskTop : Material::DeskSide;
            whole_top = top && solid->shape == SolidShape::Box;
          } else if (object.type == ObjectType::Box) {
            material = Material::Cardboard;
            whole_top = horizontal && solid->shape == SolidShape::Box;
          } else {
            material = Material::Bin;
          }
          break;
        }
      }
    }
    Eigen::Vector2d uv[3];
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d& p = corners[k];
      if (whole_top) {
        const Eigen::Vector2d local =
            Eigen::Rotation2Dd(-solid->yaw) * (p.head<2>() - solid->center);
        uv[k] = Eigen::Vector2d(0.5 + 0.5 * local.x() / std::max(solid->half_size.x(), 1e-6),
                                0.5 - 0.5 * local.y() / std::max(solid->half_size.y(), 1e-6));
      } else if (horizontal) {
        uv[k] = Eigen::Vector2d(p.x() / tile, -p.y() / tile);
      } else {
        // Along the face's horizontal direction, u in tiles; v down from the top (row 0). A
        // painted wall's texture spans a 2.5 m high wall (skirting at the floor; a lower wall
        // shows its lower part), anything else repeats every `tile` m down from its top.
        const Eigen::Vector2d along(-normal.y(), normal.x());
        const double u = along.normalized().dot(p.head<2>()) / tile;
        const bool painted = material == Material::WallPosters || material == Material::WallBoard ||
                             material == Material::WallPlain;
        const double top = solid != nullptr ? solid->z_max : 0.0;
        uv[k] = Eigen::Vector2d(u, painted ? 1.0 - p.z() / 2.5 : (top - p.z()) / tile);
      }
    }
    appendTriangle(solid != nullptr ? out : floor, corners, uv, material);
  }
  // The floor last: most of it lies behind walls and desks, and fragments that fail the depth
  // test early cost nothing to shade.
  out.insert(out.end(), floor.begin(), floor.end());
  return out;
}

// The robots' prisms in the world frame; `ranges` gets (first vertex, count) per robot.
std::vector<Vertex> robotVertices(const std::vector<RenderRobot>& robots,
                                  std::vector<std::pair<int, int>>& ranges) {
  std::vector<Vertex> out;
  ranges.clear();
  for (const RenderRobot& robot : robots) {
    const int first = static_cast<int>(out.size());
    const TriangleMesh mesh = detail::robotBodyMesh(robot.body);
    const double height = std::max(robot.body.z_max - robot.body.z_min, 1e-6);
    const Eigen::Rotation2Dd rotation(robot.body.yaw);
    const bool mav = robot.type == RobotType::Mav;
    for (const auto& triangle : mesh.triangles) {
      Eigen::Vector3d corners[3], local[3];
      for (int k = 0; k < 3; ++k) {
        local[k] = mesh.vertices[triangle[k]].cast<double>();
        const Eigen::Vector2d xy = robot.body.position + rotation * local[k].head<2>();
        corners[k] = Eigen::Vector3d(xy.x(), xy.y(), robot.body.z_min + local[k].z());
      }
      const bool bottom = local[0].z() < 1e-9 && local[1].z() < 1e-9 && local[2].z() < 1e-9;
      const bool top = local[0].z() > height - 1e-9 && local[1].z() > height - 1e-9 &&
                       local[2].z() > height - 1e-9;
      Material material = mav ? Material::MavBody : Material::UgvBody;
      Eigen::Vector2d uv[3];
      if (bottom && mav && robot.marker_size > 0.0) {
        material = Material::Marker;
        for (int k = 0; k < 3; ++k) {
          // Marker frame (MarkerTracker): x forward, z down (its normal, towards a viewer
          // below), y = z x x = the body's right. Seen from below, x right and y up (ArUco's
          // convention): the texture's columns run along +x, its top row lies at +y.
          uv[k] = Eigen::Vector2d(0.5 + local[k].x() / robot.marker_size,
                                  0.5 + local[k].y() / robot.marker_size);
        }
      } else if (top || bottom) {
        for (int k = 0; k < 3; ++k)
          uv[k] = Eigen::Vector2d(0.5 + 0.5 * local[k].x() / robot.body.radius,
                                  0.5 - 0.5 * local[k].y() / robot.body.radius);
      } else {
        // Around the side: the angle of the face's first corner, so a face does not wrap.
        const double angle0 = std::atan2(local[0].y(), local[0].x());
        for (int k = 0; k < 3; ++k) {
          double angle = std::atan2(local[k].y(), local[k].x());
          if (angle - angle0 > M_PI) angle -= 2 * M_PI;
          if (angle0 - angle > M_PI) angle += 2 * M_PI;
          uv[k] = Eigen::Vector2d(2.0 * angle / (2 * M_PI), 1.0 - local[k].z() / height);
        }
      }
      appendTriangle(out, corners, uv, material);
    }
    ranges.emplace_back(first, static_cast<int>(out.size()) - first);
  }
  return out;
}

void setAttributes() {
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(Vertex),
                        reinterpret_cast<void*>(offsetof(Vertex, position)));
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, sizeof(Vertex),
                        reinterpret_cast<void*>(offsetof(Vertex, normal)));
  glEnableVertexAttribArray(2);
  glVertexAttribPointer(2, 3, GL_FLOAT, GL_FALSE, sizeof(Vertex),
                        reinterpret_cast<void*>(offsetof(Vertex, texcoord)));
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// The renderer.

struct Renderer::Impl {
  RenderDevice device;
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLContext context = EGL_NO_CONTEXT;
  GLuint program = 0, texture_array = 0;
  GLuint static_vao = 0, static_vbo = 0, robot_vao = 0, robot_vbo = 0;
  GLsizei static_count = 0;
  std::vector<std::pair<int, int>> robot_ranges;
  GLuint framebuffer = 0, colour_buffer = 0, depth_out_buffer = 0, depth_buffer = 0;
  int framebuffer_width = 0, framebuffer_height = 0;
  GLint view_location = -1, projection_location = -1;
  std::vector<std::uint8_t> rgb_scratch;
  std::vector<float> depth_scratch;

  // Tries one display: initialise, bind OpenGL, make a 3.3 core context current with no surface.
  bool tryDisplay(EGLDisplay candidate, std::string& why) {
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

  void open(const RendererOptions& options) {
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
      if (tryDisplay(candidate, why)) {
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
        if (tryDisplay(candidate, why)) {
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

  void makeCurrent() {
    // The bound API is per thread (OpenGL ES by default): bind OpenGL first, or another thread
    // would neither see nor release this context.
    eglBindAPI(EGL_OPENGL_API);
    if (eglGetCurrentContext() != context &&
        !eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context)) {
      throw RenderError("renderer: eglMakeCurrent failed: " + eglErrorName(eglGetError()));
    }
  }

  void setUp(const Scene& scene) {
    const GLuint vertex = compileShader(GL_VERTEX_SHADER, kVertexShader);
    const GLuint fragment = compileShader(GL_FRAGMENT_SHADER, kFragmentShader);
    program = glCreateProgram();
    glAttachShader(program, vertex);
    glAttachShader(program, fragment);
    glLinkProgram(program);
    glDeleteShader(vertex);
    glDeleteShader(fragment);
    GLint linked = 0;
    glGetProgramiv(program, GL_LINK_STATUS, &linked);
    if (!linked) {
      char log[2048] = {};
      glGetProgramInfoLog(program, sizeof(log) - 1, nullptr, log);
      throw RenderError(std::string("renderer: shaders do not link: ") + log);
    }
    glUseProgram(program);
    view_location = glGetUniformLocation(program, "view");
    projection_location = glGetUniformLocation(program, "projection");
    glUniform1i(glGetUniformLocation(program, "textures"), 0);
    glUniform1i(glGetUniformLocation(program, "marker_layer"), static_cast<int>(Material::Marker));
    // Around the marker the underside has the hull's colour (a pixel from the texture's middle).
    const Texture mav = makeTexture(Material::MavBody);
    const std::size_t middle =
        (static_cast<std::size_t>(kTextureSize / 2) * kTextureSize + kTextureSize / 2) * 3;
    glUniform3f(glGetUniformLocation(program, "marker_surround"), mav.rgb[middle] / 255.0f,
                mav.rgb[middle + 1] / 255.0f, mav.rgb[middle + 2] / 255.0f);
    const Eigen::Vector3f light = Eigen::Vector3f(0.35f, 0.55f, 0.76f).normalized();
    glUniform3f(glGetUniformLocation(program, "light_direction"), light.x(), light.y(), light.z());

    // Textures: one array layer per material, with mipmaps.
    const int layers = static_cast<int>(Material::Count);
    glGenTextures(1, &texture_array);
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D_ARRAY, texture_array);
    glTexImage3D(GL_TEXTURE_2D_ARRAY, 0, GL_RGB8, kTextureSize, kTextureSize, layers, 0, GL_RGB,
                 GL_UNSIGNED_BYTE, nullptr);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    for (int layer = 0; layer < layers; ++layer) {
      const Texture texture = makeTexture(static_cast<Material>(layer));
      glTexSubImage3D(GL_TEXTURE_2D_ARRAY, 0, 0, 0, layer, kTextureSize, kTextureSize, 1, GL_RGB,
                      GL_UNSIGNED_BYTE, texture.rgb.data());
    }
    glGenerateMipmap(GL_TEXTURE_2D_ARRAY);
    // Bilinear within the nearest mipmap level: half the texel reads of trilinear filtering,
    // which on llvmpipe is most of a frame's time.
    glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_NEAREST);
    glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_WRAP_S, GL_REPEAT);
    glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_WRAP_T, GL_REPEAT);

    const std::vector<Vertex> vertices = staticVertices(scene);
    static_count = static_cast<GLsizei>(vertices.size());
    glGenVertexArrays(1, &static_vao);
    glBindVertexArray(static_vao);
    glGenBuffers(1, &static_vbo);
    glBindBuffer(GL_ARRAY_BUFFER, static_vbo);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(vertices.size() * sizeof(Vertex)),
                 vertices.data(), GL_STATIC_DRAW);
    setAttributes();
    glGenVertexArrays(1, &robot_vao);
    glBindVertexArray(robot_vao);
    glGenBuffers(1, &robot_vbo);
    glBindBuffer(GL_ARRAY_BUFFER, robot_vbo);
    setAttributes();
    glBindVertexArray(0);

    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    // Every solid is closed and wound counter-clockwise seen from outside (triangle_mesh.cpp).
    glEnable(GL_CULL_FACE);
    glCullFace(GL_BACK);
    glFrontFace(GL_CCW);
    checkGl("set-up");
  }

  void resize(int width, int height) {
    if (framebuffer != 0 && width == framebuffer_width && height == framebuffer_height) return;
    if (framebuffer == 0) {
      glGenFramebuffers(1, &framebuffer);
      glGenRenderbuffers(1, &colour_buffer);
      glGenRenderbuffers(1, &depth_out_buffer);
      glGenRenderbuffers(1, &depth_buffer);
    }
    glBindFramebuffer(GL_FRAMEBUFFER, framebuffer);
    glBindRenderbuffer(GL_RENDERBUFFER, colour_buffer);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, width, height);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, colour_buffer);
    glBindRenderbuffer(GL_RENDERBUFFER, depth_out_buffer);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_R32F, width, height);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT1, GL_RENDERBUFFER,
                              depth_out_buffer);
    glBindRenderbuffer(GL_RENDERBUFFER, depth_buffer);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, width, height);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth_buffer);
    const GLenum buffers[2] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
    glDrawBuffers(2, buffers);
    const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    if (status != GL_FRAMEBUFFER_COMPLETE)
      throw RenderError(fmt::format("renderer: framebuffer incomplete (0x{:04x})", status));
    framebuffer_width = width;
    framebuffer_height = height;
    checkGl("framebuffer");
  }

  void destroy() {
    eglBindAPI(EGL_OPENGL_API);
    if (context != EGL_NO_CONTEXT) {
      if (eglGetCurrentContext() == context ||
          eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context)) {
        if (framebuffer != 0) {
          glDeleteFramebuffers(1, &framebuffer);
          const GLuint buffers[3] = {colour_buffer, depth_out_buffer, depth_buffer};
          glDeleteRenderbuffers(3, buffers);
        }
        const GLuint vbos[2] = {static_vbo, robot_vbo};
        glDeleteBuffers(2, vbos);
        const GLuint vaos[2] = {static_vao, robot_vao};
        glDeleteVertexArrays(2, vaos);
        if (texture_array != 0) glDeleteTextures(1, &texture_array);
        if (program != 0) glDeleteProgram(program);
      }
      eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
      eglDestroyContext(display, context);
      context = EGL_NO_CONTEXT;
    }
    display = EGL_NO_DISPLAY;  // stays initialised (initializeDisplay)
    eglReleaseThread();
  }
};

Renderer::Renderer(const Scene& scene, const RendererOptions& options)
    : impl_(std::make_unique<Impl>()) {
  impl_->open(options);
  try {
    impl_->setUp(scene);
  } catch (...) {
    impl_->destroy();
    throw;
  }
}

Renderer::~Renderer() { impl_->destroy(); }

const RenderDevice& Renderer::device() const { return impl_->device; }

void Renderer::setRobots(const std::vector<RenderRobot>& robots) {
  impl_->makeCurrent();
  const std::vector<Vertex> vertices = robotVertices(robots, impl_->robot_ranges);
  glBindBuffer(GL_ARRAY_BUFFER, impl_->robot_vbo);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(vertices.size() * sizeof(Vertex)),
               vertices.empty() ? nullptr : vertices.data(), GL_DYNAMIC_DRAW);
  checkGl("robots");
}

void Renderer::render(const Eigen::Isometry3d& X_WC, const CameraIntrinsics& intrinsics,
                      RenderedFrame& frame, int ignore_robot) {
  intrinsics.validate();
  Impl& impl = *impl_;
  impl.makeCurrent();
  const int width = intrinsics.width, height = intrinsics.height;
  impl.resize(width, height);

  // View: world -> GL eye (x right, y up, z backwards) = optical frame with y and z flipped.
  Eigen::Matrix4d optical_to_eye = Eigen::Matrix4d::Identity();
  optical_to_eye(1, 1) = -1.0;
  optical_to_eye(2, 2) = -1.0;
  const Eigen::Matrix4d view = optical_to_eye * X_WC.inverse().matrix();
  // Projection from the intrinsics (pixel centres at integer coordinates: the GL window
  // coordinate of pixel u's centre is u + 0.5; rows are flipped when read back).
  const double n = intrinsics.near_plane, f = intrinsics.far_plane;
  Eigen::Matrix4d projection = Eigen::Matrix4d::Zero();
  projection(0, 0) = 2.0 * intrinsics.fx / width;
  projection(0, 2) = 1.0 - 2.0 * (intrinsics.cx + 0.5) / width;
  projection(1, 1) = 2.0 * intrinsics.fy / height;
  projection(1, 2) = 2.0 * (intrinsics.cy + 0.5) / height - 1.0;
  projection(2, 2) = -(f + n) / (f - n);
  projection(2, 3) = -2.0 * f * n / (f - n);
  projection(3, 2) = -1.0;
  const Eigen::Matrix4f view_f = view.cast<float>(), projection_f = projection.cast<float>();

  glBindFramebuffer(GL_FRAMEBUFFER, impl.framebuffer);
  glViewport(0, 0, width, height);
  const GLfloat background[4] = {0.82f, 0.84f, 0.88f, 1.0f};
  const GLfloat no_depth[4] = {0.0f, 0.0f, 0.0f, 0.0f};
  glClearBufferfv(GL_COLOR, 0, background);
  glClearBufferfv(GL_COLOR, 1, no_depth);
  glClear(GL_DEPTH_BUFFER_BIT);
  glUseProgram(impl.program);
  glUniformMatrix4fv(impl.view_location, 1, GL_FALSE, view_f.data());
  glUniformMatrix4fv(impl.projection_location, 1, GL_FALSE, projection_f.data());
  glBindVertexArray(impl.static_vao);
  glDrawArrays(GL_TRIANGLES, 0, impl.static_count);
  glBindVertexArray(impl.robot_vao);
  for (std::size_t i = 0; i < impl.robot_ranges.size(); ++i) {
    if (static_cast<int>(i) == ignore_robot) continue;
    glDrawArrays(GL_TRIANGLES, impl.robot_ranges[i].first, impl.robot_ranges[i].second);
  }
  glBindVertexArray(0);

  const std::size_t pixels = static_cast<std::size_t>(width) * height;
  impl.rgb_scratch.resize(pixels * 4);
  impl.depth_scratch.resize(pixels);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadBuffer(GL_COLOR_ATTACHMENT0);
  // RGBA is the framebuffer's own layout: read back without conversion, drop alpha below.
  glReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, impl.rgb_scratch.data());
  glReadBuffer(GL_COLOR_ATTACHMENT1);
  glReadPixels(0, 0, width, height, GL_RED, GL_FLOAT, impl.depth_scratch.data());
  checkGl("render");

  // GL rows run bottom up; images top down.
  frame.width = width;
  frame.height = height;
  frame.rgb.resize(pixels * 3);
  frame.depth.resize(pixels);
  for (int row = 0; row < height; ++row) {
    const std::size_t source = static_cast<std::size_t>(height - 1 - row);
    const std::uint8_t* from = impl.rgb_scratch.data() + source * width * 4;
    std::uint8_t* to = frame.rgb.data() + static_cast<std::size_t>(row) * width * 3;
    for (int column = 0; column < width; ++column, from += 4, to += 3) {
      to[0] = from[0];
      to[1] = from[1];
      to[2] = from[2];
    }
    std::memcpy(frame.depth.data() + static_cast<std::size_t>(row) * width,
                impl.depth_scratch.data() + source * width, sizeof(float) * width);
  }
}

RenderedFrame Renderer::render(const Eigen::Isometry3d& X_WC, const CameraIntrinsics& intrinsics,
                               int ignore_robot) {
  RenderedFrame frame;
  render(X_WC, intrinsics, frame, ignore_robot);
  return frame;
}

}  // namespace ugvmav::world
