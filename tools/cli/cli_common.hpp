// Shared pieces of the `ugvmav` commands: exit codes, input errors, loading a scene with its
// sensor settings, robot placement for the commands that run sensors before the robots layer.
#pragma once

#include <Eigen/Geometry>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "planner/planner_config.hpp"
#include "robots/robot_config.hpp"
#include "sensors/sensor_config.hpp"
#include "world/ground_truth.hpp"
#include "world/ray_caster.hpp"
#include "world/scene.hpp"

namespace ugvmav::tools {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitBadInput = 2;

/// Bad input found after option parsing; the message names the option. Exit code 2.
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Runs a command's `run` and gives its exit code; bad input (InputError, world::SceneError)
/// gives 2 and any other failure 1, each with its message on stderr (an InputError's and a
/// failure's after "`program`: ").
int exitCodeOf(const std::string& program, const std::function<int()>& run);

/// Checks a --max-sim-time option: simulated seconds in (0, 1e6] (else an InputError).
void checkMaxSimTime(double seconds);

/// A scene with its validated sensor, planner and fleet settings.
struct LoadedScene {
  world::Scene scene;
  sensors::SensorConfig sensors;
  planner::PlannerConfig planner;
  robots::FleetParams fleet;
};

/// Comma-separated finite numbers, between `min_count` and `max_count` of them; otherwise an
/// InputError "OPTION: must be FORM (TEXT)".
std::vector<double> parseNumbers(const std::string& text, const std::string& option,
                                 std::size_t min_count, std::size_t max_count,
                                 const std::string& form);

/// Loads and validates a scene and its `sensors:`, `planner:` and robot settings (throws
/// world::SceneError with the problems of every section, sorted unknown keys first per section).
LoadedScene loadScene(const std::string& file);

/// Loads a scene like loadScene(file) after applying the repeated `--set KEY=VALUE` options, raw
/// text in command-line order (later ones win; see world::loadScene with overrides). A malformed
/// option is an InputError "--set: must be key=value (TEXT)"; a key path that cannot be set or a
/// value that fails validation is a world::SceneError naming the option ("--set KEY=VALUE: ...").
LoadedScene loadScene(const std::string& file, const std::vector<std::string>& set_options);

/// One `--set` option text "KEY=VALUE" as a scene override: KEY is words of letters, digits, '_'
/// or '-' joined by dots, VALUE (after the first '=') YAML text; otherwise an InputError.
world::SceneOverride parseSetOption(const std::string& text);

/// The ground truth at --res m, following the scene's sensors; bad --res is an InputError.
world::GroundTruth groundTruth(const LoadedScene& loaded, double resolution);

/// The ray-casting backend named by --raycaster ("" = the default).
world::RayCasterBackend rayCasterBackend(const std::string& name);

/// Body pose of each robot at its scene start: UGVs on the floor, MAVs at flight altitude.
Eigen::Isometry3d startBodyPose(const world::RobotSpec& robot);

/// A robot's body for ray casting at body pose X_WB.
world::RobotBody robotBody(const world::RobotSpec& robot, const Eigen::Isometry3d& X_WB);

}  // namespace ugvmav::tools
