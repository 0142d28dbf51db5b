#include "world/renderer.hpp"

#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstring>

#include "world/egl_context.hpp"
#include "world/render_scene.hpp"
#include "world/textures.hpp"

namespace ugvmav::world {

// ---------------------------------------------------------------------------------------------
// Frames, device descriptions.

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

namespace {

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
uniform float marker_quiet_zone;
uniform vec3 marker_quiet;
uniform vec3 marker_surround;
uniform vec3 light_direction;
layout(location = 0) out vec4 colour;
layout(location = 1) out float depth;
void main() {
  // Sampled outside any branch: implicit derivatives (the mip level) are defined only in uniform
  // control flow.
  vec3 sampled = texture(textures, texcoord).rgb;
  // A marker's layer covers the square [0, 1]^2; a white quiet zone lies around it, then the hull.
  bool marker = int(texcoord.z + 0.5) >= marker_layer;
  bool off_marker = any(lessThan(texcoord.xy, vec2(0.0))) || any(greaterThan(texcoord.xy, vec2(1.0)));
  bool off_quiet = any(lessThan(texcoord.xy, vec2(-marker_quiet_zone))) ||
                   any(greaterThan(texcoord.xy, vec2(1.0 + marker_quiet_zone)));
  vec3 albedo = !marker || !off_marker ? sampled : off_quiet ? marker_surround : marker_quiet;
  float diffuse = abs(dot(normalize(world_normal), light_direction));
  colour = vec4(albedo * (0.45 + 0.55 * diffuse), 1.0);
  depth = eye_depth;
}
)";

using detail::Vertex;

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

void checkGl(const char* what) {
  const GLenum error = glGetError();
  if (error != GL_NO_ERROR)
    throw RenderError(fmt::format("renderer: OpenGL error 0x{:04x} in {}", error, what));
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
  detail::EglContext egl;
  GLuint program = 0, texture_array = 0;
  GLuint static_vao = 0, static_vbo = 0, robot_vao = 0, robot_vbo = 0;
  GLsizei static_count = 0;
  std::vector<std::pair<int, int>> robot_ranges;
  int marker_count = 0;  ///< marker layers: ids 0 .. marker_count - 1
  GLuint framebuffer = 0, colour_buffer = 0, depth_out_buffer = 0, depth_buffer = 0;
  int framebuffer_width = 0, framebuffer_height = 0;
  GLint view_location = -1, projection_location = -1;
  std::vector<std::uint8_t> rgb_scratch;
  std::vector<float> depth_scratch;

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
    glUniform1i(glGetUniformLocation(program, "marker_layer"), markerLayer(0));
    glUniform1f(glGetUniformLocation(program, "marker_quiet_zone"),
                static_cast<float>(kMarkerQuietZoneCells / 8.0));
    glUniform3f(glGetUniformLocation(program, "marker_quiet"), 245.0f / 255, 245.0f / 255,
                245.0f / 255);
    // Around the marker the underside has the hull's colour (a pixel from the texture's middle).
    const Texture mav = makeTexture(Material::MavBody);
    const std::size_t middle =
        (static_cast<std::size_t>(kTextureSize / 2) * kTextureSize + kTextureSize / 2) * 3;
    glUniform3f(glGetUniformLocation(program, "marker_surround"), mav.rgb[middle] / 255.0f,
                mav.rgb[middle + 1] / 255.0f, mav.rgb[middle + 2] / 255.0f);
    const Eigen::Vector3f light = Eigen::Vector3f(0.35f, 0.55f, 0.76f).normalized();
    glUniform3f(glGetUniformLocation(program, "light_direction"), light.x(), light.y(), light.z());

    // Textures: one array layer per material, with mipmaps; the desk tops' other variants; then
    // one layer per MAV's marker (ids 0, 1, ... in the scene's order of MAVs).
    marker_count = markerCount(scene);
    if (marker_count > kMarkerDictionarySize)
      throw std::invalid_argument(fmt::format("renderer: {} MAVs, but markers exist for {} only",
                                              marker_count, kMarkerDictionarySize));
    const int layers = markerLayer(marker_count);
    glGenTextures(1, &texture_array);
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D_ARRAY, texture_array);
    glTexImage3D(GL_TEXTURE_2D_ARRAY, 0, GL_RGB8, kTextureSize, kTextureSize, layers, 0, GL_RGB,
                 GL_UNSIGNED_BYTE, nullptr);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    for (int layer = 0; layer < layers; ++layer) {
      const int materials = static_cast<int>(Material::Count);
      const Texture texture = layer < materials        ? makeTexture(static_cast<Material>(layer))
                              : layer < markerLayer(0) ? deskTopTexture(layer - materials + 1)
                                                       : markerTexture(layer - markerLayer(0));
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

    const std::vector<Vertex> vertices = detail::staticVertices(scene);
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
    if (egl.beginRelease()) {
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
    egl.release();
  }
};

Renderer::Renderer(const Scene& scene, const RendererOptions& options)
    : impl_(std::make_unique<Impl>()) {
  impl_->egl.open(options, impl_->device);
  try {
    impl_->setUp(scene);
  } catch (...) {
    impl_->destroy();
    throw;
  }
}

Renderer::~Renderer() { impl_->destroy(); }

int markerCount(const Scene& scene) {
  return std::max<int>(1, static_cast<int>(std::count_if(
                              scene.robots.begin(), scene.robots.end(),
                              [](const RobotSpec& r) { return r.type == RobotType::Mav; })));
}

const RenderDevice& Renderer::device() const { return impl_->device; }

void Renderer::setRobots(const std::vector<RenderRobot>& robots) {
  for (const RenderRobot& robot : robots)
    if (robot.marker_size > 0.0 && (robot.marker_id < 0 || robot.marker_id >= impl_->marker_count))
      throw std::invalid_argument(
          fmt::format("renderer: marker id {} (the scene's MAVs have 0 to {})", robot.marker_id,
                      impl_->marker_count - 1));
  impl_->egl.makeCurrent();
  const std::vector<Vertex> vertices = detail::robotVertices(robots, impl_->robot_ranges);
  glBindBuffer(GL_ARRAY_BUFFER, impl_->robot_vbo);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(vertices.size() * sizeof(Vertex)),
               vertices.empty() ? nullptr : vertices.data(), GL_DYNAMIC_DRAW);
  checkGl("robots");
}

void Renderer::render(const Eigen::Isometry3d& X_WC, const CameraIntrinsics& intrinsics,
                      RenderedFrame& frame, int ignore_robot) {
  intrinsics.validate();
  Impl& impl = *impl_;
  impl.egl.makeCurrent();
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
