// The scene's `sensors:` section: per-type settings for every robot of that type, and per-robot
// overrides on top (docs/sensors.md lists every key).
#pragma once

#include <map>
#include <string>

#include "sensors/camera_params.hpp"
#include "sensors/depth.hpp"
#include "sensors/lrf.hpp"
#include "sensors/marker_tracker.hpp"
#include "sensors/sonar.hpp"
#include "world/ground_truth.hpp"
#include "world/scene.hpp"

namespace ugvmav::sensors {

/// The sensors of one robot: a UGV uses lrf, marker and kinect, a MAV sonar, depth,
/// camera_front and camera_down (the cameras render only when asked for: ugvmav render,
/// ugvmav run --record-camera).
struct SensorSet {
  LrfParams lrf;
  SonarParams sonar;
  DepthParams depth;
  MarkerParams marker;
  CameraParams camera_front = defaultCameraParams(CameraKind::Front);
  CameraParams camera_down = defaultCameraParams(CameraKind::Down);
  CameraParams kinect = defaultCameraParams(CameraKind::Kinect);
  /// The set-up of one camera.
  const CameraParams& camera(CameraKind kind) const;
  /// Switches every noise model of the set off (exact measurements).
  void disableNoise();
};

/// All sensor settings of a scene.
struct SensorConfig {
  SensorSet defaults;                          ///< the per-type sections
  std::map<std::string, SensorSet> per_robot;  ///< every robot of the scene, overrides applied
  bool noise = true;  ///< sensors.noise: false switches every noise model off (after reading)
  /// The set of a robot of the scene (defaults for an unknown name).
  const SensorSet& forRobot(const std::string& name) const;
  void disableNoise();
};

/// The keys of a robot's sensor set: its sections lrf, sonar, depth, marker, camera_front,
/// camera_down and kinect (the keys of `sensors:` and of `sensors.robots.NAME:`).
const world::KeyTable<SensorSet>& sensorSetKeys();

/// The keys of the `sensors:` section: the per-type sections and the global `noise` switch
/// (`robots:`, the per-robot overrides, is read apart).
const world::KeyTable<SensorConfig>& sensorConfigKeys();

/// Reads and validates scene.sensors; throws world::SceneError (FILE:LINE: message for each
/// problem, unknown keys first).
SensorConfig readSensorConfig(const world::Scene& scene);

/// The ground-truth set-up that follows the sensors: laser plane = lrf.mount_height, depth
/// minimum range = depth.range_min (scene-wide sections), at `resolution` m.
world::GroundTruthParams groundTruthParams(const SensorConfig& config, double resolution,
                                           double flight_altitude = world::kDefaultFlightAltitude);

}  // namespace ugvmav::sensors
