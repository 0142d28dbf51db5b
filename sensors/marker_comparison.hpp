// The geometric and the vision marker trackers on the same placements of a UGV and a MAV in a
// scene (`ugvmav markers`, docs/sensors.md): where each one sees the marker, and how far the
// vision tracker's pose is from the truth.
#pragma once

#include <cstdint>
#include <vector>

#include "sensors/camera_params.hpp"
#include "sensors/marker_tracker.hpp"
#include "world/scene.hpp"

namespace ugvmav::sensors {

/// How the placements are drawn: the UGV anywhere on the floor clear of every solid, the MAV at
/// a horizontal distance and height from these ranges (m), clear of every solid that reaches
/// its height, any yaw; both inside the walls.
struct MarkerPlacementParams {
  int placements = 500;
  std::uint64_t seed = 1;
  double distance_min = 0.3, distance_max = 5.0;  ///< horizontal, UGV to MAV, m
  double height_min = 1.0, height_max = 2.0;      ///< MAV body centre above the floor, m
  void validate() const;
};

/// One placement and what both trackers made of it.
struct MarkerComparison {
  Eigen::Vector2d ugv = Eigen::Vector2d::Zero();  ///< floor position, m
  Eigen::Vector3d mav = Eigen::Vector3d::Zero();  ///< body centre, m
  double mav_yaw = 0.0;                           ///< rad
  int marker_id = 0;
  double distance = 0.0;           ///< true camera to marker centre, m
  double normal_angle = 0.0;       ///< true angle between the marker normal and the ray, rad
  bool geometric_in_view = false;  ///< the geometric tracker's limits hold, line of sight aside
  bool geometric_visible = false;  ///< the geometric tracker's visibility (no noise)
  bool vision_detected = false;    ///< OpenCV found this marker id in the frame
  double position_error = 0.0;     ///< |vision - true| marker position, m (when detected)
  Eigen::Vector3d position_error_vector = Eigen::Vector3d::Zero();  ///< optical frame, m
  double angle_error = 0.0;  ///< rotation between vision and true orientation, rad
};

/// Draws the placements in `scene` (its static geometry; the placed UGV and MAV as the only
/// robots; the MAV's marker id cycling over the scene's MAVs) and runs both trackers: the
/// geometric one without noise, the vision one with the Kinect camera `kinect` (its pixel noise
/// drawn from the seed). Renders through EGL (throws world::RenderError without it).
std::vector<MarkerComparison> compareMarkerTrackers(const world::Scene& scene,
                                                    const MarkerParams& marker,
                                                    const CameraParams& kinect,
                                                    const MarkerPlacementParams& placement);

}  // namespace ugvmav::sensors
