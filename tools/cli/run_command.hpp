// `ugvmav run`: a whole heterogeneous exploration of a scene, headless, with its outputs
// (summary.json, iterations.csv, trajectories.csv, maps, cloud, pictures, optional video and
// allocation instances).
#pragma once

#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "sensors/camera_params.hpp"
#include "tools/cli/command.hpp"

namespace ugvmav::planner {
class Exploration;
}  // namespace ugvmav::planner

namespace ugvmav::world {
struct RenderedFrame;
struct RobotSpec;
}  // namespace ugvmav::world

namespace ugvmav::tools {

struct CameraFrameInfo;

/// Options of `ugvmav run`.
struct RunOptions {
  std::string scene_file;
  std::string allocator = "ip";  ///< ip or greedy
  std::optional<unsigned long long> seed;
  std::string out;               ///< "" = out/<scene>-<allocator>-<seed>/
  double max_sim_time = 1800.0;  ///< s
  std::vector<std::string> set;  ///< key=value overrides
  bool dump_instances = false;
  int snapshots = 0;  ///< a snapshot every this many iterations (0: none)
  bool video = false;
  bool quiet = false;
  std::string raycaster;
  /// "NAME[:camera]": write this robot's camera stream into OUT/camera/ at the camera's rate
  /// (camera: front or down for a MAV, kinect for a UGV; default front / kinect); "" = none.
  std::string record_camera;
  int egl_device = -1;  ///< EGL device for --record-camera (-1: UGVMAV_EGL_DEVICE, else automatic)
  int threads = 0;      ///< threads the sensors measure on (0: every core this process may use)
};

struct LoadedScene;

/// What another front end (the ROS bridge) adds to a run of `ugvmav run`.
class RunExtension {
 public:
  virtual ~RunExtension() = default;
  /// Checks its own options against the scene before anything is written (InputError).
  virtual void check(const LoadedScene& loaded) = 0;
  /// Once the exploration is built, before its first step (e.g. to observe its measurements).
  virtual void attach(planner::Exploration& exploration, const LoadedScene& loaded) = 0;
  /// After every physics step, the maps up to date.
  virtual void afterStep() = 0;
  /// Before summary.json is written: may add its own entries.
  virtual void finish(nlohmann::json& summary) = 0;
  /// With --record-camera, before attach: the robot and camera recorded.
  virtual void recordingCamera(const world::RobotSpec& /*robot*/, sensors::CameraKind /*kind*/) {}
  /// With --record-camera, each frame as it is recorded (pixels, intrinsics, pose and stamp).
  virtual void cameraFrame(const world::RenderedFrame& /*frame*/,
                           const world::CameraIntrinsics& /*intrinsics*/,
                           const CameraFrameInfo& /*info*/) {}
};

/// Runs the exploration (with `extension`'s additions, if any); exit code 0 when it ended
/// normally (complete, time limit or interrupted), InputError / SceneError for bad input.
int runRun(const RunOptions& options, RunExtension* extension = nullptr);

/// Adds the options of `ugvmav run` (its scene among them) to `command`, filling `options`.
void addRunOptions(CLI::App* command, RunOptions* options);

/// Adds `ugvmav run` with its options to `app` and to `commands`.
void registerRun(CLI::App& app, Commands& commands);

}  // namespace ugvmav::tools
