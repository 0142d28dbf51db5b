// The in-run camera source of the aerial map (planner.aerial_source: camera; issue 23): each
// active MAV's down camera is rendered at its depth sensor's instants from its true pose (with
// the camera's noise, the other robots in view) and mapped by its own OnlineCameraMapper; what
// that places goes into the team's aerial map in place of the depth frames.
#pragma once

#include <memory>
#include <vector>

#include "planner/online_camera_mapping.hpp"
#include "robots/fleet.hpp"
#include "sensors/camera.hpp"
#include "sensors/sensor_config.hpp"
#include "world/random.hpp"
#include "world/renderer.hpp"
#include "world/scene.hpp"

namespace ugvmav::planner {

/// Every MAV's down camera and camera mapper of a run.
class CameraAerialSource {
 public:
  /// Opens a renderer of `scene` (throws std::runtime_error when none can be made) and sets up
  /// each MAV of `fleet` with its down camera (its sensor set), its own noise stream (`seed`, the
  /// robot's name, "camera_down") and a mapper with `params`.
  CameraAerialSource(const world::Scene& scene, const sensors::SensorConfig& sensors,
                     const robots::Fleet& fleet, const CameraMappingParams& params,
                     std::uint64_t seed);
  ~CameraAerialSource();

  /// Agent `index` (an active MAV) takes a frame at `stamp` s: rendered where it truly is,
  /// mapped with its estimate. Returns what its team's aerial map gets now.
  CameraMapUpdate frame(const robots::Fleet& fleet, int index, double stamp);
  /// Agent `index` stopped mapping from its camera (it turned passive or landed): its segment
  /// ends.
  void pause(int index);
  /// Every MAV's totals, ended segments only (call pauseAll first for the last ones).
  CameraMappingTotals totals() const;
  /// Ends every MAV's segment.
  void pauseAll();
  const CameraMappingParams& params() const { return params_; }

 private:
  struct Mav {
    std::unique_ptr<sensors::Camera> camera;
    std::unique_ptr<OnlineCameraMapper> mapper;
    world::Rng rng{0};
  };
  CameraMappingParams params_;
  sensors::MarkerParams marker_;  ///< the mounts' calibration (the down camera's pose)
  std::unique_ptr<world::Renderer> renderer_;
  std::vector<world::RenderRobot> robots_;
  std::vector<Mav> mavs_;  ///< per agent (UGVs: empty)
};

}  // namespace ugvmav::planner
