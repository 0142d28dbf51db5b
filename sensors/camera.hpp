// Cameras rendered from the world (world/renderer.hpp): each MAV's front and downward camera and
// each UGV's Kinect RGB. A camera is a const function of the world's geometry, its pose and its
// own random stream, like every other sensor. The camera's model and set-up are in
// sensors/camera_params.hpp; this part (library ugvmav_camera) links the renderer.
#pragma once

#include <Eigen/Geometry>
#include <vector>

#include "sensors/camera_params.hpp"
#include "sensors/sensor_config.hpp"
#include "world/random.hpp"
#include "world/renderer.hpp"

namespace ugvmav::sensors {

/// A camera: renders a frame, then applies its noise and blur.
class Camera {
 public:
  Camera(CameraKind kind, const CameraParams& params);
  CameraKind kind() const { return kind_; }
  const CameraParams& params() const { return params_; }
  const world::CameraIntrinsics& intrinsics() const { return intrinsics_; }
  /// One frame from optical pose X_WC, leaving out robot `own_body` (-1: none). With motion blur
  /// on and `exposure_start` given (the optical pose `exposure` s earlier), the colour image is
  /// the mean of motion_blur_samples renders along the way; depth is the frame pose's. Pixel
  /// noise (each channel + pixel_stddev x a standard normal, rounded and clamped to 0..255) is
  /// drawn from `rng` in pixel order, four values per 64-bit draw, so the same stream gives the
  /// same image.
  void capture(world::Renderer& renderer, const Eigen::Isometry3d& X_WC, int own_body,
               world::Rng& rng, world::RenderedFrame& frame,
               const Eigen::Isometry3d* exposure_start = nullptr) const;

 private:
  CameraKind kind_;
  CameraParams params_;
  world::CameraIntrinsics intrinsics_;
};

/// The renderer's robots for bodies (index = robot index of the scene / agent index) of `scene`'s
/// robots; each MAV carries its marker (id = its index among the scene's MAVs) of the size its
/// partner's tracker expects (its own settings' without a partner).
std::vector<world::RenderRobot> renderRobots(const world::Scene& scene, const SensorConfig& sensors,
                                             const std::vector<world::RobotBody>& bodies);

/// A UGV standing at `ugv` (floor, m) and a MAV with its body centre at `mav` (m, yaw rad)
/// carrying marker `marker_id` of side `marker_size` (m), with the default bodies, as the ray
/// casters (their `body`) and the renderer take them: for placing the two in tests and studies.
std::vector<world::RenderRobot> ugvAndMav(const Eigen::Vector2d& ugv, const Eigen::Vector3d& mav,
                                          double mav_yaw, double marker_size, int marker_id = 0);

}  // namespace ugvmav::sensors
