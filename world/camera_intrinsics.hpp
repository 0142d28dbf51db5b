// A pinhole camera model (intrinsics), shared by the renderer (world/renderer.hpp) and the
// cameras (sensors/camera_params.hpp). No rendering here: anything that only describes a camera
// includes this header without linking EGL or OpenGL.
#pragma once

#include <string>

namespace ugvmav::world {

/// Pinhole intrinsics in the OpenCV / ROS camera_info convention: pixel (u, v) has its centre at
/// integer coordinates, u to the right, v down, so a point (x, y, z) of the optical frame (m) lands
/// at u = fx x / z + cx, v = fy y / z + cy. Pixels; clip planes in m.
struct CameraIntrinsics {
  int width = 640;
  int height = 480;
  double fx = 457.0, fy = 457.0;  ///< focal lengths, pixels
  double cx = 319.5, cy = 239.5;  ///< principal point, pixels
  double near_plane = 0.02;       ///< m: nearer surfaces are clipped
  double far_plane = 100.0;       ///< m: farther surfaces are not drawn (depth 0)
  /// Square pixels and the principal point in the image centre, for a horizontal field of view
  /// (rad).
  static CameraIntrinsics fromHorizontalFov(int width, int height, double fov_horizontal);
  /// Horizontal and vertical field of view, rad.
  double fovHorizontal() const;
  double fovVertical() const;
  /// Throws std::invalid_argument naming `where` and the offending value.
  void validate(const std::string& where = "camera") const;
};

}  // namespace ugvmav::world
