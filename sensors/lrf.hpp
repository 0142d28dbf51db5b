// Laser range finder on each UGV: a SICK-like planar scan.
#pragma once

#include <Eigen/Geometry>
#include <vector>

#include "sensors/noise.hpp"
#include "world/random.hpp"
#include "world/ray_caster.hpp"
#include "world/settings.hpp"

namespace ugvmav::sensors {

/// LRF set-up. Angles in rad, lengths in m, rate in Hz.
struct LrfParams {
  double fov = M_PI;  ///< scan width, centred on the sensor's x axis
  int beams = 361;    ///< beams across the fov, first at -fov/2, last at +fov/2
  double range_min = 0.05;
  double range_max = 8.0;
  double rate = 10.0;
  double mount_height = 0.30;  ///< scan plane above the floor
  RangeNoise noise;
  /// Throws std::invalid_argument naming the offending key (under `where`).
  void validate(const std::string& where = "sensors.lrf") const;
};

/// The scene keys of an `lrf` section, its `noise:` included.
const world::KeyTable<LrfParams>& lrfKeys();

/// One scan, in sensor_msgs/LaserScan terms. A miss, a lost return or a return closer than
/// range_min reads range_max.
struct LaserScan {
  double angle_min = 0.0, angle_max = 0.0, angle_increment = 0.0;  ///< rad, sensor frame
  double range_min = 0.0, range_max = 0.0;                         ///< m
  std::vector<double> ranges;                                      ///< m
  std::vector<int> robot_hit;  ///< per beam: the robot body it hit, or -1 (mapping skips these)
};

/// The LRF. Holds its set-up and the bias drawn when it was made.
class Lrf {
 public:
  Lrf(const LrfParams& params, world::Rng& rng);
  const LrfParams& params() const { return params_; }
  /// The beams from sensor pose X_WS (world frame).
  std::vector<world::Ray> rays(const Eigen::Isometry3d& X_WS) const;
  /// A scan from pose X_WS, skipping robot body `own_body`, noise from `rng`.
  LaserScan measure(const world::RayCaster& caster, const Eigen::Isometry3d& X_WS, int own_body,
                    world::Rng& rng) const;

 private:
  LrfParams params_;
  double bias_ = 0.0;
  std::vector<Eigen::Vector3d> directions_;  ///< per beam: its unit direction, sensor frame
};

}  // namespace ugvmav::sensors
