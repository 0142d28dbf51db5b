// Camera-based aerial mapping while a run explores (planner.aerial_source: camera; the paper's
// Section V, issue 23): an active MAV's down-camera frames go through the monocular mapper, one
// segment per active stint; at each keyframe, once the segment has enough keyframes for Eq. 15,
// its scale and the Eq. 13 placement from the MAV's estimated (marker-fixed) positions put the
// points seen often enough, and the keyframes' footprints, into the world for the aerial map.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <memory>
#include <vector>

#include "planner/camera_mapping.hpp"
#include "world/camera_intrinsics.hpp"
#include "world/renderer.hpp"

namespace ugvmav::planner {

/// One keyframe's view: a quadrilateral in the floor plane (its image corners, inset by a tenth,
/// on the plane of the highest tops placed under it; corners counter-clockwise, world m) and the
/// segment's placed points under it (floor and tops, world m): the surface samples the cells of
/// the view take their heights from.
struct CameraFootprint {
  std::array<Eigen::Vector2d, 4> corners;
  std::vector<Eigen::Vector3d> samples;
};

/// What a keyframe adds to the aerial map: cloud points not given before and the footprints of
/// the keyframes placed since the last update (world, m).
struct CameraMapUpdate {
  std::vector<Eigen::Vector3d> points;
  std::vector<CameraFootprint> footprints;
  bool empty() const { return points.empty() && footprints.empty(); }
};

/// Totals of a MAV's camera mapping over a run, for the summary.
struct CameraMappingTotals {
  int frames = 0, segments = 0, keyframes = 0, points = 0;
  /// Per segment that was placed: Eq. 15's scale over the true similarity, minus 1.
  std::vector<double> scale_errors;
  /// Per segment that was placed: the placement's mean keyframe error against the truth, m.
  std::vector<double> placement_errors;
};

/// One MAV's online camera mapping.
class OnlineCameraMapper {
 public:
  OnlineCameraMapper(const world::CameraIntrinsics& intrinsics, const CameraMappingParams& params);
  ~OnlineCameraMapper();
  OnlineCameraMapper(const OnlineCameraMapper&) = delete;
  OnlineCameraMapper& operator=(const OnlineCameraMapper&) = delete;

  /// One frame of the down camera: the image, its stamp (s), gravity in the optical frame (the
  /// IMU's roll and pitch), the camera's world position by the MAV's estimate (m), and the true
  /// optical pose (for the totals' errors only). Returns what the aerial map gets now.
  CameraMapUpdate addFrame(const world::RenderedFrame& image, double stamp,
                           const Eigen::Vector3d& gravity,
                           const Eigen::Vector3d& estimated_position,
                           const Eigen::Isometry3d& truth);
  /// Ends the segment (the MAV turned passive or landed); the next frame starts a new one.
  void endSegment();
  const CameraMappingTotals& totals() const { return totals_; }

 private:
  /// Places what the segment holds (from keyframe `from_keyframe` on for the footprints).
  CameraMapUpdate update();

  world::CameraIntrinsics intrinsics_;
  CameraMappingParams params_;
  std::unique_ptr<MonocularMapper> mapper_;
  std::vector<Eigen::Vector3d> estimated_, truth_;  ///< per frame fed to the mapper
  std::vector<char> given_;                         ///< per segment point: given to the map
  std::vector<Eigen::Vector3d> placed_tops_;        ///< the segment's points given, world
  std::size_t keyframes_seen_ = 0, keyframes_given_ = 0;
  bool placed_once_ = false;
  CameraMappingTotals totals_;
};

}  // namespace ugvmav::planner
