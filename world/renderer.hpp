// Offscreen rendering of the world through EGL and OpenGL 3.3 core, with no display: colour and
// depth images of the same geometry the ray casters intersect, on a GPU when the machine has one
// and on the CPU (Mesa llvmpipe, surfaceless) otherwise. No EGL or GL type leaves the
// renderer's .cpp files (world/egl_context.hpp and world/render_scene.hpp are internal to them).
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "world/camera_intrinsics.hpp"
#include "world/ray_caster.hpp"
#include "world/scene.hpp"

namespace ugvmav::world {

/// A robot as rendered: its ray-casting body (the same prism the ray casters intersect) and what
/// it looks like.
struct RenderRobot {
  RobotBody body;
  RobotType type = RobotType::Ugv;
  /// MAV: side of the AR marker on its underside, m (0: none); it lies in the body's bottom face,
  /// x along the MAV's forward axis as MarkerTracker has it.
  double marker_size = 0.0;
  /// MAV: the id of its ArUco marker (DICT_6X6_250; its index among the scene's MAVs).
  int marker_id = 0;
};

/// One rendered frame. Colour rows top first, 3 bytes per pixel; depth along the optical axis (m,
/// the z of the optical frame), 0 where no geometry was hit.
struct RenderedFrame {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;
  std::vector<float> depth;
  /// Depth in whole millimetres (0 = no hit; 65535 for 65.535 m and beyond), rows top first.
  std::vector<std::uint16_t> depthMillimetres() const;
};

/// The EGL display and GL context the renderer runs on.
struct RenderDevice {
  std::string platform;  ///< "device" (EGL_EXT_platform_device) or "surfaceless" (Mesa)
  int index = -1;        ///< EGL device index on the device platform, -1 otherwise
  bool hardware = false;
  std::string egl_vendor;                    ///< EGL_VENDOR of the display
  std::string vendor, renderer, gl_version;  ///< GL_VENDOR, GL_RENDERER, GL_VERSION
  /// One line: "NVIDIA H100 (NVIDIA Corporation), OpenGL 4.6..., EGL device 0, hardware".
  std::string describe() const;
};

/// Which EGL device the renderer opens.
struct RendererOptions {
  /// Index into the EGL devices (EGL_EXT_device_enumeration); -1: automatic (the first hardware
  /// device that gives an OpenGL 3.3 core context, else Mesa surfaceless, else a software device).
  int egl_device = -1;
};

/// The EGL device index set by the environment variable UGVMAV_EGL_DEVICE, or -1 when it is unset
/// or empty; throws std::invalid_argument for anything but a whole number >= 0.
int eglDeviceFromEnvironment();

/// No EGL display or OpenGL 3.3 core context could be made: what() names each attempt and why it
/// failed.
class RenderError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The marker ids a renderer of `scene` draws, 0 .. markerCount - 1: one per MAV, in the scene's
/// order of MAVs (at least one).
int markerCount(const Scene& scene);

/// Renders one scene offscreen. Not thread-safe: use one renderer from one thread at a time (it
/// makes its context current on the calling thread in each call).
class Renderer {
 public:
  /// Opens the EGL display, creates the context, uploads the scene's geometry and textures.
  /// Throws std::invalid_argument when options.egl_device is not an EGL device of this machine,
  /// RenderError when nothing works.
  explicit Renderer(const Scene& scene, const RendererOptions& options = {});
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  const RenderDevice& device() const;
  /// Places the robots (index i = robot i of ignore_robot below). Throws std::invalid_argument for
  /// a marker id the scene has no MAV for.
  void setRobots(const std::vector<RenderRobot>& robots);
  /// Renders the view from optical pose X_WC (REP-103 optical frame: z forward, x right, y down;
  /// world, m), leaving out robot `ignore_robot` (the camera's own body; -1 none), and reads both
  /// images back into `frame` (resized as needed).
  void render(const Eigen::Isometry3d& X_WC, const CameraIntrinsics& intrinsics,
              RenderedFrame& frame, int ignore_robot = -1);
  RenderedFrame render(const Eigen::Isometry3d& X_WC, const CameraIntrinsics& intrinsics,
                       int ignore_robot = -1);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ugvmav::world
