// Downward depth sensor on each MAV (Kinect-like): a point cloud of what lies below it.
#pragma once

#include <Eigen/Geometry>
#include <vector>

#include "world/random.hpp"
#include "world/ray_caster.hpp"
#include "world/settings.hpp"

namespace ugvmav::sensors {

/// Depth sensor set-up. Angles in rad, lengths in m, rates in Hz.
struct DepthParams {
  double fov_horizontal = 58.0 * M_PI / 180.0;
  double fov_vertical = 45.0 * M_PI / 180.0;
  int columns = 80;
  int rows = 60;
  double range_min = 0.5;  ///< depth (along the optical axis) limits
  double range_max = 4.0;
  double rate_active = 10.0;  ///< while the MAV maps (active role)
  double rate_passive = 2.0;  ///< while it follows its UGV (passive role)
  bool noise_enabled = true;
  /// Axial noise: stddev = noise_scale * (0.0012 + 0.0019 (z - 0.4)^2) m at depth z
  /// (Nguyen, Izadi, Lovell 2012).
  double noise_scale = 1.0;
  double edge_threshold = 0.05;  ///< m: a pixel whose neighbour's depth differs more is an edge
  double edge_dropout = 0.5;     ///< probability that an edge pixel returns nothing
  void validate(const std::string& where = "sensors.depth") const;
};

/// The scene keys of a `depth` section, its `noise:` included.
const world::KeyTable<DepthParams>& depthKeys();

/// Axial depth noise stddev of the Kinect model at depth z, m.
double kinectDepthStddev(double depth);

/// A depth frame as a point cloud in the sensor's optical frame (z forward = down, x right,
/// y down in the image; image up is the body's forward axis), m.
struct DepthCloud {
  std::vector<Eigen::Vector3d> points;
  std::vector<int> robot_hit;  ///< per point: robot body it lies on, or -1
  /// Per point: its pixel, u + v * columns (the organized image a Kinect gives); may be empty
  /// for a cloud made by hand.
  std::vector<int> pixel;
  int columns = 0;  ///< image width in pixels (0: not organized)
};

/// The downward depth sensor.
class DepthSensor {
 public:
  explicit DepthSensor(const DepthParams& params);
  const DepthParams& params() const { return params_; }
  /// Rotation of the optical frame in the body frame (looking down).
  static Eigen::Matrix3d bodyToOptical();
  /// One ray per pixel, row by row, from optical pose X_WC.
  std::vector<world::Ray> rays(const Eigen::Isometry3d& X_WC) const;
  DepthCloud measure(const world::RayCaster& caster, const Eigen::Isometry3d& X_WC, int own_body,
                     world::Rng& rng) const;

 private:
  DepthParams params_;
  std::vector<Eigen::Vector3d> pixel_directions_;  // unit, optical frame, row by row
};

}  // namespace ugvmav::sensors
