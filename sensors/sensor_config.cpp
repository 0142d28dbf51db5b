#include "sensors/sensor_config.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <stdexcept>

namespace ugvmav::sensors {
namespace {

// The sections of a robot's overrides, by its type.
const std::vector<std::string> kUgvSections = {"lrf", "marker", "kinect"};
const std::vector<std::string> kMavSections = {"sonar", "depth", "camera_front", "camera_down"};

// Reads the section tree, collecting diagnostics.
class Reader {
 public:
  explicit Reader(const world::Scene& scene) : scene_(scene), diagnostics_(scene) {}

  SensorConfig read() {
    SensorConfig config;
    const world::Settings& root = scene_.sensors;
    world::readKeyTable(root, "sensors", sensorConfigKeys(), config, diagnostics_, {"robots"});
    validate(config.defaults, "sensors", root);
    // Robots inherit the defaults: check their overrides only when the defaults are sound, or
    // every robot would repeat the same error.
    const bool defaults_valid = !diagnostics_.hasErrors();
    for (const world::RobotSpec& robot : scene_.robots)
      config.per_robot[robot.name] = config.defaults;
    if (const world::Settings* robots = root.find("robots")) {
      if (robots->kind != world::Settings::Kind::Map) {
        error(robots->line,
              "sensors.robots: must be a mapping of robot names (" + robots->value + ")");
      }
      for (const auto& [name, node] : robots->entries) {
        const std::string path = "sensors.robots." + name;
        const world::RobotSpec* robot = scene_.findRobot(name);
        if (robot == nullptr) {
          error(node.line, path + ": '" + name + "' is not a robot of this scene");
          continue;
        }
        const bool ugv = robot->type == world::RobotType::Ugv;
        world::readKeyTable(node, path,
                            world::keysUnder(sensorSetKeys(), ugv ? kUgvSections : kMavSections),
                            config.per_robot[name], diagnostics_);
        const SensorSet& set = config.per_robot[name];
        if (defaults_valid) validate(set, path, node);
      }
    }
    if (!config.noise) config.disableNoise();
    diagnostics_.throwIfAny();
    return config;
  }

 private:
  void error(int line, const std::string& message) { diagnostics_.error(line, message); }

  // Runs each sensor's validate(); reports at the line of the key its message names.
  void validate(const SensorSet& set, const std::string& path, const world::Settings& node) {
    auto run = [&](const char* section, const std::function<void(const std::string&)>& check) {
      try {
        check(path + "." + section);
      } catch (const std::invalid_argument& invalid) {
        const std::string message = invalid.what();
        const std::string dotted = message.substr(0, message.find(':'));
        error(lineOf(node, dotted.substr(std::min(dotted.size(), path.size() + 1))), message);
      }
    };
    run("lrf", [&](const std::string& where) { set.lrf.validate(where); });
    run("sonar", [&](const std::string& where) { set.sonar.validate(where); });
    run("depth", [&](const std::string& where) { set.depth.validate(where); });
    run("marker", [&](const std::string& where) { set.marker.validate(where); });
    run("camera_front", [&](const std::string& where) { set.camera_front.validate(where); });
    run("camera_down", [&](const std::string& where) { set.camera_down.validate(where); });
    run("kinect", [&](const std::string& where) { set.kinect.validate(where); });
  }

  // The line of a dotted key path below `node` (as deep as it exists).
  static int lineOf(const world::Settings& node, const std::string& dotted) {
    const world::Settings* current = &node;
    std::size_t start = 0;
    while (start < dotted.size()) {
      const std::size_t end = dotted.find('.', start);
      const std::string key =
          dotted.substr(start, end == std::string::npos ? std::string::npos : end - start);
      const world::Settings* child = current->find(key);
      if (child == nullptr) break;
      current = child;
      if (end == std::string::npos) break;
      start = end + 1;
    }
    return current->line;
  }

  const world::Scene& scene_;
  world::SettingsDiagnostics diagnostics_;
};

}  // namespace

void SensorSet::disableNoise() {
  lrf.noise.enabled = false;
  sonar.noise.enabled = false;
  depth.noise_enabled = false;
  marker.noise_enabled = false;
  camera_front.noise_enabled = false;
  camera_down.noise_enabled = false;
  kinect.noise_enabled = false;
}

const CameraParams& SensorSet::camera(CameraKind kind) const {
  switch (kind) {
    case CameraKind::Front:
      return camera_front;
    case CameraKind::Down:
      return camera_down;
    case CameraKind::Kinect:
      return kinect;
  }
  return camera_front;
}

const SensorSet& SensorConfig::forRobot(const std::string& name) const {
  const auto found = per_robot.find(name);
  return found == per_robot.end() ? defaults : found->second;
}

void SensorConfig::disableNoise() {
  defaults.disableNoise();
  for (auto& [name, set] : per_robot) set.disableNoise();
}

const world::KeyTable<SensorSet>& sensorSetKeys() {
  static const world::KeyTable<SensorSet> keys = [] {
    world::KeyTable<SensorSet> table;
    world::appendKeys(table, "lrf", lrfKeys(), [](auto& s) -> auto& { return s.lrf; });
    world::appendKeys(table, "sonar", sonarKeys(), [](auto& s) -> auto& { return s.sonar; });
    world::appendKeys(table, "depth", depthKeys(), [](auto& s) -> auto& { return s.depth; });
    world::appendKeys(table, "marker", markerKeys(), [](auto& s) -> auto& { return s.marker; });
    world::appendKeys(table, "camera_front", cameraKeys(),
                      [](auto& s) -> auto& { return s.camera_front; });
    world::appendKeys(table, "camera_down", cameraKeys(),
                      [](auto& s) -> auto& { return s.camera_down; });
    world::appendKeys(table, "kinect", cameraKeys(), [](auto& s) -> auto& { return s.kinect; });
    return table;
  }();
  return keys;
}

const world::KeyTable<SensorConfig>& sensorConfigKeys() {
  static const world::KeyTable<SensorConfig> keys = [] {
    world::KeyTable<SensorConfig> table;
    world::appendKeys(table, "", sensorSetKeys(), [](auto& s) -> auto& { return s.defaults; });
    table.push_back(world::KeyMaker<SensorConfig>::flag(
        "noise", "false switches every noise model off (also: --noise off)",
        [](auto& s) -> auto& { return s.noise; }));
    return table;
  }();
  return keys;
}

SensorConfig readSensorConfig(const world::Scene& scene) { return Reader(scene).read(); }

world::GroundTruthParams groundTruthParams(const SensorConfig& config, double resolution,
                                           double flight_altitude) {
  world::GroundTruthParams params;
  params.resolution = resolution;
  params.laser_height = config.defaults.lrf.mount_height;
  params.depth_min_range = config.defaults.depth.range_min;
  params.flight_altitude = flight_altitude;
  return params;
}

}  // namespace ugvmav::sensors
