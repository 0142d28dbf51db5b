// The outputs of `ugvmav run`: summary.json, iterations.csv, trajectories.csv, the map pictures
// and video.avi, and the camera recorder of --record-camera (camera/ and camera.avi).
#pragma once

#include <cstdint>
#include <deque>
#include <filesystem>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "planner/exploration.hpp"
#include "sensors/camera.hpp"
#include "tools/cli/camera_output.hpp"
#include "tools/cli/cli_common.hpp"
#include "world/random.hpp"
#include "world/renderer.hpp"

namespace ugvmav::tools {

/// PNG bytes of the team's map with the frontiers, the robots (with their teams when
/// `distributed`) and the visibility pairs the allocation allotted (thin lines). Robots
/// yielding now are ringed; `stops_before` (optional: each agent's AgentState::safety_stops at
/// the previous snapshot, scene order) marks those whose safety layer stopped them since.
std::string snapshotPng(const planner::Exploration& exploration,
                        const planner::FrontierSet& frontiers,
                        const planner::AllocationInstance& instance,
                        const planner::Allocation& allocation, bool distributed,
                        const std::vector<int>& stops_before = {});

/// iterations.csv: one row per planning iteration (sim time s, candidate counts, allocation,
/// coverage fractions, distance m, collisions and the fleet's safety-layer interventions so
/// far, the parts' times ms, teams).
std::string iterationsCsv(const planner::Exploration& exploration);

/// trajectories.csv: every recorded agent sample (t s, position m, yaw rad, role; a MAV's
/// estimated position m; team).
std::string trajectoriesCsv(const planner::Exploration& exploration);

/// What summary.json records of how the run was made, beside what the exploration measured.
struct RunDescription {
  std::string scene_file;     ///< as given on the command line
  std::string allocator;      ///< ip or greedy
  std::uint64_t seed = 0;     ///< the master seed used
  double max_sim_time = 0.0;  ///< s
  bool pose_drift = false;    ///< MAV pose drift on
  planner::StopReason reason = planner::StopReason::Completed;
  double wall_seconds = 0.0;  ///< s of wall time of the exploration loop
};

/// summary.json of a finished exploration (see docs/outputs.md): the run's description, the
/// metrics, collisions, target failures, teams and their events, leftovers, and `timing` (each
/// part's iteration time median / p95 / max in ms, wall s, real-time factor).
nlohmann::json runSummary(const planner::Exploration& exploration,
                          const planner::ExplorationMetrics& metrics, const world::Scene& scene,
                          const planner::PlannerConfig& config, const RunDescription& run);

/// Tells on stderr of each team split where METIS's cut was worse than the exhaustive optimum.
void warnWorseMetisSplits(const planner::ExplorationMetrics& metrics);

/// Writes the snapshot pictures `frames` as an MJPG video at 4 frames per second into `file`
/// (each resized to the first's size; written beside it as .video.partial.avi, then renamed).
void writeSnapshotVideo(const std::vector<std::filesystem::path>& frames,
                        const std::filesystem::path& file);

/// --record-camera: renders one robot's camera from its true pose, with every robot where it is
/// now, after each physics step that reaches the next frame time (the camera's rate), and
/// writes the frames into OUT/camera/ (and camera.avi with a video).
class CameraRecorder {
 public:
  /// Records robot `robot`'s camera `kind` of `exploration`'s fleet into `out`/camera (with
  /// `video` also `out`/camera.avi); frame noise from the stream of `seed`.
  CameraRecorder(const LoadedScene& loaded, const world::RobotSpec& robot, sensors::CameraKind kind,
                 world::Renderer& renderer, const planner::Exploration& exploration,
                 const std::filesystem::path& out, bool video, std::uint64_t seed);
  /// Called after each physics step: renders and queues a frame when one is due.
  void afterStep();
  /// Called with each frame once it is queued for writing.
  using FrameObserver = std::function<void(const world::RenderedFrame&,
                                           const world::CameraIntrinsics&, const CameraFrameInfo&)>;
  void onFrame(FrameObserver observer) { observer_ = std::move(observer); }
  /// Writes what is queued and closes the video; summary.json's `camera_recording` entry.
  nlohmann::json finish();

 private:
  const LoadedScene& loaded_;
  const world::RobotSpec& robot_;
  sensors::CameraKind kind_;
  world::Renderer& renderer_;
  const planner::Exploration& exploration_;
  bool video_;
  sensors::Camera camera_;
  sensors::MarkerParams marker_;  ///< the robot's marker set-up (the Kinect's mount)
  world::Rng rng_;
  int agent_ = -1;  ///< the robot's agent index
  int frames_ = 0;  ///< frames written so far
  world::RenderedFrame frame_;
  std::deque<std::pair<double, Eigen::Isometry3d>> history_;  ///< (t s, X_WB) within exposure
  std::unique_ptr<CameraFrameWriter> writer_;
  FrameObserver observer_;
};

}  // namespace ugvmav::tools
