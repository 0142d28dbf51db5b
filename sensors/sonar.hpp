// Horizontal sonar ring on each MAV: what tells regions a UGV cannot map (low obstacles the MAV
// flies over) from full-height ones, by comparing its ranges with the occupancy grid.
#pragma once

#include <Eigen/Geometry>
#include <vector>

#include "sensors/noise.hpp"
#include "world/random.hpp"
#include "world/ray_caster.hpp"
#include "world/settings.hpp"

namespace ugvmav::sensors {

/// Sonar ring set-up. Angles in rad, lengths in m, rate in Hz.
struct SonarParams {
  int transducers = 8;                      ///< at k * 2 pi / transducers from the body's x axis
  double beam_width = 30.0 * M_PI / 180.0;  ///< horizontal opening of each beam
  double beam_height = 8.0 * M_PI / 180.0;  ///< vertical opening of each beam
  int fan_horizontal = 7;                   ///< rays across the width
  int fan_vertical = 3;                     ///< rays across the height
  double range_min = 0.2;
  double range_max = 5.0;
  double rate = 10.0;
  /// A ray whose angle between its reverse and the surface normal exceeds this is lost (a
  /// specular reflection away from the transducer).
  double incidence_limit = 60.0 * M_PI / 180.0;
  RangeNoise noise{true, 0.0, 0.02, 0.0, 0.0, 0.0, 0.0};
  void validate(const std::string& where = "sensors.sonar") const;
};

/// The scene keys of a `sonar` section, its `noise:` included.
const world::KeyTable<SonarParams>& sonarKeys();

/// Angle of ray `index` of `count` spread evenly across a beam `opening` rad wide, from its
/// axis, rad (0 for a single ray).
double sonarFanOffset(int index, int count, double opening);

/// One reading of the ring: per transducer its nearest echo (range_max when none; echoes
/// closer than range_min read range_min) and its beam axis angle in the world frame.
struct SonarReading {
  double range_min = 0.0, range_max = 0.0;  ///< m
  std::vector<double> ranges;               ///< m
  std::vector<double> angles;               ///< rad, world frame yaw of each beam axis
};

/// The sonar ring. Holds its set-up and the bias drawn when it was made.
class Sonar {
 public:
  Sonar(const SonarParams& params, world::Rng& rng);
  const SonarParams& params() const { return params_; }
  /// All rays from sensor pose X_WS, transducer by transducer (fan_horizontal * fan_vertical each).
  std::vector<world::Ray> rays(const Eigen::Isometry3d& X_WS) const;
  SonarReading measure(const world::RayCaster& caster, const Eigen::Isometry3d& X_WS, int own_body,
                       world::Rng& rng) const;

 private:
  SonarParams params_;
  double bias_ = 0.0;
  /// Per ray, as rays() orders them: its unit direction, sensor frame.
  std::vector<Eigen::Vector3d> directions_;
};

}  // namespace ugvmav::sensors
