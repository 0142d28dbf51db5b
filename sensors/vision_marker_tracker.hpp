// The vision marker tracker (`sensors.marker.model: vision`): the UGV's Kinect RGB frame is
// rendered (world/renderer.hpp, through sensors::Camera with its noise), OpenCV's ArUco detector
// looks in it for the MAVs' DICT_6X6_250 markers, and each marker's pose T_Marker^UGVcam comes
// from solvePnP (IPPE_SQUARE) on its four corners. The geometric tracker (marker_tracker.hpp)
// stays the default; this one is what a real Kinect and detector would give. No OpenCV type
// leaves the .cpp (library ugvmav_vision).
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <optional>
#include <vector>

#include "sensors/camera.hpp"
#include "sensors/marker_tracker.hpp"
#include "world/random.hpp"
#include "world/renderer.hpp"

namespace ugvmav::sensors {

/// A marker found in an image.
struct FoundMarker {
  int id = -1;  ///< DICT_6X6_250 id
  /// Corners in pixels (u right, v down), in the detector's order: the marker's top-left,
  /// top-right, bottom-right, bottom-left (its frame's (-s/2, s/2), (s/2, s/2), (s/2, -s/2),
  /// (-s/2, -s/2) for side s).
  std::array<Eigen::Vector2d, 4> corners;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< marker centre, camera optical frame, m
  /// Marker frame in the optical frame (x right and y up on the marker as seen, z towards the
  /// viewer: MarkerTracker's frame).
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  double reprojection_error = 0.0;  ///< RMS over the four corners, pixels
};

/// Every DICT_6X6_250 marker that OpenCV's detector (subpixel corners) finds in an RGB image
/// (rows top first, 3 bytes per pixel), with its pose for side `marker_size` (m) from
/// IPPE_SQUARE through the pinhole `intrinsics` (no distortion). Of IPPE's two poses the one with
/// the smaller reprojection error, or, given `expected_normal` (a direction in the optical frame),
/// the one whose marker normal lies nearer it. Ordered by id.
std::vector<FoundMarker> findMarkers(
    const world::RenderedFrame& frame, const world::CameraIntrinsics& intrinsics,
    double marker_size, const std::optional<Eigen::Vector3d>& expected_normal = std::nullopt);

/// The vision tracker of one UGV: its marker set-up (range, pan, marker side) and its Kinect
/// RGB camera (resolution, field of view, pixel noise).
class VisionMarkerTracker {
 public:
  VisionMarkerTracker(const MarkerParams& marker, const CameraParams& kinect);
  const MarkerTracker& geometric() const { return geometric_; }
  const Camera& camera() const { return camera_; }
  /// A measurement of marker `marker_id` (the MAV's, its underside centre at `marker_center`,
  /// world, m) from the UGV at `ugv` (floor position, m): the camera pans to face the MAV as the
  /// geometric tracker's does (MarkerTracker::cameraPose). A marker farther than range_max or
  /// whose centre lies outside the frame is not looked for (nothing rendered, nothing drawn).
  /// Otherwise the frame is captured with `renderer`
  /// (the robots placed already, the UGV's own body `ugv_body` left out) and the camera's noise
  /// from `rng`; `detected` and `visible` when the detector finds that id, with its pose (of
  /// IPPE's two, the one with the marker facing more nearly straight down: a flying MAV is
  /// level), distance and normal angle as measured; `probability` 1 then, else 0. Nothing else
  /// of the geometric model (its range and angle limits, its noise) applies. `frame`, when
  /// given, gets the captured image.
  MarkerDetection measure(world::Renderer& renderer, const Eigen::Vector2d& ugv, int ugv_body,
                          const Eigen::Vector3d& marker_center, int marker_id, world::Rng& rng,
                          world::RenderedFrame* frame = nullptr) const;

 private:
  MarkerTracker geometric_;
  Camera camera_;
};

}  // namespace ugvmav::sensors
