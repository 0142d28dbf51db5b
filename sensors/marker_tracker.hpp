// Kinect marker tracker on each UGV: detects the AR marker under a MAV. Its visibility model,
// a function of positions only, is what the planner's visibility pairs (FF, CF) and the
// paper's Eq. 12 rest on.
#pragma once

#include <Eigen/Geometry>
#include <vector>

#include "world/random.hpp"
#include "world/ray_caster.hpp"
#include "world/settings.hpp"

namespace ugvmav::sensors {

/// Which tracker a run's UGVs use: the geometric model (positions, ranges, noise drawn from the
/// model), or the vision pipeline (sensors/vision_marker_tracker.hpp: the Kinect frame rendered,
/// OpenCV's ArUco detector, solvePnP).
enum class MarkerModel { Geometric, Vision };

/// Marker tracker set-up. Angles in rad, lengths in m.
struct MarkerParams {
  MarkerModel model = MarkerModel::Geometric;
  double marker_size = 0.15;  ///< square side, on the MAV's underside, facing down
  double fov_horizontal = 62.0 * M_PI / 180.0;
  double fov_vertical = 48.0 * M_PI / 180.0;
  double camera_height = 0.40;        ///< above the floor
  double tilt = 45.0 * M_PI / 180.0;  ///< optical axis above the horizontal
  double range_min = 0.5;             ///< camera to marker centre
  double range_max = 4.5;
  double normal_limit = 60.0 * M_PI / 180.0;  ///< viewing ray vs marker normal
  double rate = 10.0;                         ///< Hz
  bool noise_enabled = true;
  /// m, plus position_stddev_per_m per m of distance d and position_stddev_per_m2 times d^2.
  /// The defaults (and the angle's) are the vision tracker's errors on rendered Kinect frames
  /// (`ugvmav markers`, docs/sensors.md): per axis 0.0026 d^2 m, 0.15 deg + 0.3 deg/m.
  double position_stddev = 0.001;
  double position_stddev_per_m = 0.0;
  double position_stddev_per_m2 = 0.0026;
  double angle_stddev = 0.15 * M_PI / 180.0;  ///< rad, plus angle_stddev_per_m per m
  double angle_stddev_per_m = 0.3 * M_PI / 180.0;
  /// Detection probability 1 - probability_loss_per_m * (d - range_min) - probability_loss_angle *
  /// (angle / normal_limit)^2, clamped to [0, 1], for a marker in view (with noise on).
  double probability_loss_per_m = 0.05;
  double probability_loss_angle = 0.3;
  void validate(const std::string& where = "sensors.marker") const;
};

/// The scene keys of a `marker` section, its `noise:` included.
const world::KeyTable<MarkerParams>& markerKeys();

/// What the tracker makes of one MAV.
struct MarkerDetection {
  bool visible = false;   ///< the geometry allows a detection (FOV, range, angle, line of sight)
  bool detected = false;  ///< visible and, with noise on, drawn with `probability`
  int id = -1;            ///< the marker's id (the MAV's)
  double probability = 0.0;
  double distance = 0.0;                               ///< camera to marker centre, m
  double normal_angle = 0.0;                           ///< rad
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< marker in the camera optical frame, m
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  ///< T_Marker^UGVcam rotation
  Eigen::Isometry3d camera_pose = Eigen::Isometry3d::Identity();    ///< X_WC used (after the pan)
};

/// The marker tracker. The UGV pans in place to face the MAV, so the result does not depend on
/// the UGV's heading.
class MarkerTracker {
 public:
  explicit MarkerTracker(const MarkerParams& params);
  const MarkerParams& params() const { return params_; }
  /// Camera optical pose X_WC for a UGV at `ugv` (floor position, m) facing `target` (m).
  Eigen::Isometry3d cameraPose(const Eigen::Vector2d& ugv, const Eigen::Vector3d& target) const;
  /// Whether the marker of a MAV whose underside centre is at `marker_center` (world, m; MAV yaw
  /// `mav_yaw`) is visible from the UGV at `ugv`, and where. No noise.
  MarkerDetection observe(const world::RayCaster& caster, const Eigen::Vector2d& ugv, int ugv_body,
                          const Eigen::Vector3d& marker_center, double mav_yaw,
                          int marker_id) const;
  /// The geometric part of observe(), positions only: range, marker normal angle and all four
  /// corners in the field of view (`visible` then true), without the line of sight; the rays
  /// from the camera to the four corners go into `corner_rays` when given.
  MarkerDetection geometry(const Eigen::Vector2d& ugv, const Eigen::Vector3d& marker_center,
                           double mav_yaw, std::vector<world::Ray>* corner_rays = nullptr) const;
  /// A measurement: observe() plus noise and the detection draw.
  MarkerDetection measure(const world::RayCaster& caster, const Eigen::Vector2d& ugv, int ugv_body,
                          const Eigen::Vector3d& marker_center, double mav_yaw, int marker_id,
                          world::Rng& rng) const;

 private:
  MarkerParams params_;
};

}  // namespace ugvmav::sensors
