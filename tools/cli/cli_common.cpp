#include "tools/cli/cli_common.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <iostream>

#include "robots/cylinder_body.hpp"
#include "sensors/frames.hpp"

namespace ugvmav::tools {

int exitCodeOf(const std::string& program, const std::function<int()>& run) {
  try {
    return run();
  } catch (const world::SceneError& scene_error) {
    std::cerr << scene_error.what() << "\n";
    return kExitBadInput;
  } catch (const InputError& input_error) {
    std::cerr << program << ": " << input_error.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& failure) {
    std::cerr << program << ": " << failure.what() << "\n";
    return kExitFailure;
  }
}

void checkMaxSimTime(double seconds) {
  if (!(seconds > 0.0 && seconds <= 1e6))
    throw InputError(fmt::format("--max-sim-time: must lie in (0, 1e6] s ({})", seconds));
}

std::vector<double> parseNumbers(const std::string& text, const std::string& option,
                                 std::size_t min_count, std::size_t max_count,
                                 const std::string& form) {
  std::vector<double> values;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t end = std::min(text.find(',', start), text.size());
    const std::string part = text.substr(start, end - start);
    std::size_t used = 0;
    double value = 0.0;
    try {
      value = std::stod(part, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != part.size() || !std::isfinite(value)) {
      throw InputError(option + ": must be " + form + " (" + text + ")");
    }
    values.push_back(value);
    start = end + 1;
  }
  if (values.size() < min_count || values.size() > max_count) {
    throw InputError(option + ": must be " + form + " (" + text + ")");
  }
  return values;
}

world::SceneOverride parseSetOption(const std::string& text) {
  const std::size_t equals = text.find('=');
  bool ok = equals != std::string::npos && equals > 0;
  const std::string key = ok ? text.substr(0, equals) : "";
  std::size_t start = 0;
  while (ok) {
    const std::size_t end = std::min(key.find('.', start), key.size());
    const std::string part = key.substr(start, end - start);
    ok = !part.empty() && std::all_of(part.begin(), part.end(), [](char c) {
      return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
             c == '_' || c == '-';
    });
    if (end == key.size()) break;
    start = end + 1;
  }
  if (!ok) throw InputError("--set: must be key=value (" + text + ")");
  return {key, text.substr(equals + 1)};
}

LoadedScene loadScene(const std::string& file) { return loadScene(file, {}); }

LoadedScene loadScene(const std::string& file, const std::vector<std::string>& set_options) {
  std::vector<world::SceneOverride> overrides;
  for (const std::string& option : set_options) overrides.push_back(parseSetOption(option));
  LoadedScene loaded{world::loadScene(file, overrides), {}, {}, {}};
  std::vector<world::SceneDiagnostic> problems;
  try {
    loaded.sensors = sensors::readSensorConfig(loaded.scene);
  } catch (const world::SceneError& error) {
    problems = error.diagnostics();
  }
  try {
    loaded.planner = planner::readPlannerConfig(loaded.scene);
  } catch (const world::SceneError& error) {
    problems.insert(problems.end(), error.diagnostics().begin(), error.diagnostics().end());
  }
  try {
    loaded.fleet = robots::readFleetParams(loaded.scene);
  } catch (const world::SceneError& error) {
    problems.insert(problems.end(), error.diagnostics().begin(), error.diagnostics().end());
  }
  if (!problems.empty()) throw world::SceneError(problems);
  return loaded;
}

world::GroundTruth groundTruth(const LoadedScene& loaded, double resolution) {
  if (!std::isfinite(resolution) || resolution < 0.005 || resolution > 1.0) {
    throw InputError(fmt::format("--res: must be a cell size from 0.005 to 1 m ({})", resolution));
  }
  try {
    return world::GroundTruth(loaded.scene, sensors::groundTruthParams(loaded.sensors, resolution));
  } catch (const std::invalid_argument& invalid) {
    throw InputError(std::string("--res: ") + invalid.what());
  }
}

world::RayCasterBackend rayCasterBackend(const std::string& name) {
  if (name.empty()) return world::defaultRayCasterBackend();
  try {
    return world::parseRayCasterBackend(name);
  } catch (const std::invalid_argument& invalid) {
    throw InputError(std::string("--raycaster: ") + invalid.what());
  }
}

Eigen::Isometry3d startBodyPose(const world::RobotSpec& robot) {
  const double z = robot.type == world::RobotType::Ugv ? 0.0 : world::kDefaultFlightAltitude;
  return sensors::planarPose(robot.position.x(), robot.position.y(), z, robot.yaw);
}

world::RobotBody robotBody(const world::RobotSpec& robot, const Eigen::Isometry3d& X_WB) {
  return robots::rayBody(robot.type, X_WB, world::defaultFootprintRadius(robot.type),
                         world::defaultBodyHeight(robot.type));
}

}  // namespace ugvmav::tools
