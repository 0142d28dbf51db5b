// A MAV's estimate of its own pose, drifting like monocular SLAM (the reason for the paper's
// visibility constraint), corrected whenever a UGV's marker tracker sees the MAV (Eq. 12).
#pragma once

#include <Eigen/Geometry>

#include "sensors/marker_tracker.hpp"
#include "world/random.hpp"
#include "world/settings.hpp"

namespace ugvmav::robots {

/// Drift of the pose estimate: seeded random walks that grow with the distance flown since
/// the last fix. Standard deviations per square root of metres flown.
struct DriftParams {
  bool enabled = true;          ///< false: the estimate is the true pose
  double position_walk = 0.03;  ///< m / sqrt(m), horizontal (vertical: a third of it)
  double scale_walk = 0.01;     ///< 1 / sqrt(m): relative error of the distances it sees
  double yaw_walk = 0.01;       ///< rad / sqrt(m)
  /// An altimeter (barometer fused with the downward sonar, as on an AR.Drone) holds the
  /// estimate's height: true height plus this noise, m; negative: no altimeter, the height
  /// drifts too (a third of position_walk).
  double altimeter_stddev = 0.01;
  void validate() const;
};

/// The scene keys of the drift (robots.mav.drift; `enabled` is robots.mav.pose_drift).
const world::KeyTable<DriftParams>& driftKeys();

/// The estimate. Feed it the true pose each step (what the MAV's own odometry sees, with the
/// drift added) and the marker fixes.
class MavPoseEstimate {
 public:
  MavPoseEstimate(const DriftParams& params, const Eigen::Isometry3d& start, world::Rng rng);
  /// Moves the estimate with the MAV's true motion since the last call, adding drift.
  void update(const Eigen::Isometry3d& true_pose);
  /// A fix: the MAV's pose measured from outside (world frame); the drift starts again.
  void correct(const Eigen::Isometry3d& measured_pose);
  /// A real MAV's estimate is what it reports (its odometry, world frame), with no drift added
  /// here; the distance since the last fix grows by the move from the last pose.
  void place(const Eigen::Isometry3d& pose);
  const Eigen::Isometry3d& pose() const { return estimate_; }
  /// Metres flown since the last fix (or the start).
  double distanceSinceFix() const { return since_fix_; }
  /// What the drift model predicts for the error now, from the distance d flown since the last
  /// fix: the standard deviation of the horizontal position error along one axis, m (the
  /// position walk's sqrt(d) with the shares of the heading and scale walks, integrated over
  /// the path: (2/3) d^1.5 each), and of the heading error, rad (yaw walk * sqrt(d)). Both 0
  /// when drift is off.
  double positionStddev() const;
  double yawStddev() const;

 private:
  DriftParams params_;
  world::Rng rng_;
  Eigen::Isometry3d estimate_;
  Eigen::Isometry3d last_true_;
  double scale_error_ = 0.0;
  double yaw_error_ = 0.0;
  double since_fix_ = 0.0;
};

/// The paper's Eq. 12: the MAV's body pose from a marker detection, X_WB = X_WC * X_CM * X_MB,
/// with X_WC the UGV camera pose (UGV pose and camera mount, after its pan), X_CM the measured
/// marker pose, and X_MB the marker-to-body calibration (marker on the underside, facing down,
/// `body_height` / 2 below the body centre).
Eigen::Isometry3d bodyPoseFromMarker(const sensors::MarkerDetection& detection, double body_height);

}  // namespace ugvmav::robots
