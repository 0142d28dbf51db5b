// The cameras' model: which camera of a robot, its set-up (resolution, field of view or
// intrinsics, rate, noise) and where it sits on the robot. No rendering here (that is
// sensors/camera.hpp, library ugvmav_camera), so the scene's sensor settings need no renderer.
#pragma once

#include <Eigen/Geometry>
#include <cmath>
#include <optional>
#include <string>

#include "sensors/marker_tracker.hpp"
#include "world/camera_intrinsics.hpp"
#include "world/settings.hpp"

namespace ugvmav::sensors {

/// Which camera of a robot.
enum class CameraKind {
  Front,  ///< MAV: looking ahead along its body's x axis (AR.Drone front camera)
  Down,   ///< MAV: looking straight down from its underside, image up = the body's x axis
  Kinect  ///< UGV: the Kinect RGB camera of the marker tracker (its height and tilt)
};

/// "front", "down", "kinect".
std::string toString(CameraKind kind);
/// Parses "front", "down" or "kinect"; std::nullopt otherwise.
std::optional<CameraKind> parseCameraKind(const std::string& name);

/// A camera's set-up. Pixels, rad, Hz, s.
struct CameraParams {
  int width = 640;
  int height = 480;
  double fov_horizontal = 70.0 * M_PI / 180.0;  ///< used when fx (and fy) are 0
  /// Focal lengths and principal point, pixels (OpenCV convention); 0 = from fov_horizontal with
  /// square pixels (fx, fy) and the image centre ((width - 1) / 2, (height - 1) / 2) (cx, cy).
  double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0;
  double rate = 10.0;        ///< frames per second during a run
  double far_plane = 100.0;  ///< m: nothing farther is drawn
  bool noise_enabled = true;
  double pixel_stddev = 2.0;  ///< Gaussian noise on each colour channel, 8-bit levels
  /// Motion blur: frames averaged over the exposure, from the pose `exposure` s before the frame
  /// to the frame's pose (0 or 1: no blur, the default).
  int motion_blur_samples = 0;
  double exposure = 0.02;  ///< s

  /// The pinhole model these settings give.
  world::CameraIntrinsics intrinsics() const;
  /// Throws std::invalid_argument naming `where` and the key (fov_horizontal_deg, fx, ...).
  void validate(const std::string& where = "sensors.camera") const;
};

/// The scene keys of a camera section (`camera_front`, `camera_down`, `kinect`), its `noise:`
/// included.
const world::KeyTable<CameraParams>& cameraKeys();

/// The default set-up of each camera: front 640 x 480, 70 deg (AR.Drone 2 class); down 320 x 240,
/// 64 deg; Kinect RGB 640 x 480, 62 deg. All at 10 Hz.
CameraParams defaultCameraParams(CameraKind kind);

/// Forward offset of the MAV's front camera from the body centre, m.
inline constexpr double kFrontCameraForward = 0.10;

/// The optical pose X_WC (REP-103 optical frame) of a camera on a robot at body pose X_WB. Front:
/// kFrontCameraForward ahead of a MAV's body centre, looking along its x axis; down: at the centre
/// of its underside (half a body height below the centre), looking down with image up along the
/// body's x axis; Kinect: marker.camera_height above a UGV's reference point, looking along its
/// heading tilted up by marker.tilt (MarkerTracker::cameraPose with the pan = the heading).
Eigen::Isometry3d cameraOpticalPose(CameraKind kind, const Eigen::Isometry3d& X_WB,
                                    const MarkerParams& marker);

}  // namespace ugvmav::sensors
