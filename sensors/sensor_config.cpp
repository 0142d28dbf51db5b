#include "sensors/sensor_config.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <stdexcept>

namespace ugvmav::sensors {
namespace {

constexpr double kRadiansPerDegree = M_PI / 180.0;

// One settable key of a sensor section: how to store a number into the set.
struct Key {
  const char* name;
  enum class Type { Number, Angle, Count, Flag } type;
  std::function<void(SensorSet&, double)> set;
};

using Keys = std::vector<Key>;

#define UGVMAV_NUMBER(name, expr)                                     \
  Key {                                                               \
    name, Key::Type::Number, [](SensorSet& s, double v) { expr = v; } \
  }
#define UGVMAV_ANGLE(name, expr)                                                         \
  Key {                                                                                  \
    name, Key::Type::Angle, [](SensorSet& s, double v) { expr = v * kRadiansPerDegree; } \
  }
#define UGVMAV_COUNT(name, expr)                                                       \
  Key {                                                                                \
    name, Key::Type::Count, [](SensorSet& s, double v) { expr = static_cast<int>(v); } \
  }
#define UGVMAV_FLAG(name, expr)                                            \
  Key {                                                                    \
    name, Key::Type::Flag, [](SensorSet& s, double v) { expr = v != 0.0; } \
  }

// The keys of a camera section (the same for each camera of the set), then of its `noise:`.
std::pair<Keys, Keys> cameraKeys(CameraParams SensorSet::*camera) {
  auto number = [camera](const char* name, double CameraParams::*field, double scale = 1.0) {
    return Key{name, scale == 1.0 ? Key::Type::Number : Key::Type::Angle,
               [camera, field, scale](SensorSet& s, double v) { (s.*camera).*field = v * scale; }};
  };
  auto count = [camera](const char* name, int CameraParams::*field) {
    return Key{name, Key::Type::Count, [camera, field](SensorSet& s, double v) {
                 (s.*camera).*field = static_cast<int>(v);
               }};
  };
  return {{count("width", &CameraParams::width), count("height", &CameraParams::height),
           number("fov_horizontal_deg", &CameraParams::fov_horizontal, kRadiansPerDegree),
           number("fx", &CameraParams::fx), number("fy", &CameraParams::fy),
           number("cx", &CameraParams::cx), number("cy", &CameraParams::cy),
           number("rate", &CameraParams::rate), number("far_plane", &CameraParams::far_plane)},
          {Key{"enabled", Key::Type::Flag,
               [camera](SensorSet& s, double v) { (s.*camera).noise_enabled = v != 0.0; }},
           number("pixel_stddev", &CameraParams::pixel_stddev),
           count("motion_blur_samples", &CameraParams::motion_blur_samples),
           number("exposure", &CameraParams::exposure)}};
}

// Keys of each section, then of its `noise:` subsection.
const std::map<std::string, std::pair<Keys, Keys>>& sectionKeys() {
  static const std::map<std::string, std::pair<Keys, Keys>> sections = {
      {"lrf",
       {{UGVMAV_ANGLE("fov_deg", s.lrf.fov), UGVMAV_COUNT("beams", s.lrf.beams),
         UGVMAV_NUMBER("range_min", s.lrf.range_min), UGVMAV_NUMBER("range_max", s.lrf.range_max),
         UGVMAV_NUMBER("rate", s.lrf.rate), UGVMAV_NUMBER("mount_height", s.lrf.mount_height)},
        {UGVMAV_FLAG("enabled", s.lrf.noise.enabled), UGVMAV_NUMBER("mean", s.lrf.noise.mean),
         UGVMAV_NUMBER("stddev", s.lrf.noise.stddev),
         UGVMAV_NUMBER("bias_mean", s.lrf.noise.bias_mean),
         UGVMAV_NUMBER("bias_stddev", s.lrf.noise.bias_stddev),
         UGVMAV_NUMBER("quantisation", s.lrf.noise.quantisation),
         UGVMAV_NUMBER("dropout", s.lrf.noise.dropout)}}},
      {"sonar",
       {{UGVMAV_COUNT("transducers", s.sonar.transducers),
         UGVMAV_ANGLE("beam_width_deg", s.sonar.beam_width),
         UGVMAV_ANGLE("beam_height_deg", s.sonar.beam_height),
         UGVMAV_COUNT("fan_horizontal", s.sonar.fan_horizontal),
         UGVMAV_COUNT("fan_vertical", s.sonar.fan_vertical),
         UGVMAV_NUMBER("range_min", s.sonar.range_min),
         UGVMAV_NUMBER("range_max", s.sonar.range_max), UGVMAV_NUMBER("rate", s.sonar.rate),
         UGVMAV_ANGLE("incidence_limit_deg", s.sonar.incidence_limit)},
        {UGVMAV_FLAG("enabled", s.sonar.noise.enabled), UGVMAV_NUMBER("mean", s.sonar.noise.mean),
         UGVMAV_NUMBER("stddev", s.sonar.noise.stddev),
         UGVMAV_NUMBER("bias_mean", s.sonar.noise.bias_mean),
         UGVMAV_NUMBER("bias_stddev", s.sonar.noise.bias_stddev),
         UGVMAV_NUMBER("quantisation", s.sonar.noise.quantisation),
         UGVMAV_NUMBER("dropout", s.sonar.noise.dropout)}}},
      {"depth",
       {{UGVMAV_ANGLE("fov_horizontal_deg", s.depth.fov_horizontal),
         UGVMAV_ANGLE("fov_vertical_deg", s.depth.fov_vertical),
         UGVMAV_COUNT("columns", s.depth.columns), UGVMAV_COUNT("rows", s.depth.rows),
         UGVMAV_NUMBER("range_min", s.depth.range_min),
         UGVMAV_NUMBER("range_max", s.depth.range_max),
         UGVMAV_NUMBER("rate_active", s.depth.rate_active),
         UGVMAV_NUMBER("rate_passive", s.depth.rate_passive)},
        {UGVMAV_FLAG("enabled", s.depth.noise_enabled), UGVMAV_NUMBER("scale", s.depth.noise_scale),
         UGVMAV_NUMBER("edge_threshold", s.depth.edge_threshold),
         UGVMAV_NUMBER("edge_dropout", s.depth.edge_dropout)}}},
      {"marker",
       {{UGVMAV_NUMBER("marker_size", s.marker.marker_size),
         UGVMAV_ANGLE("fov_horizontal_deg", s.marker.fov_horizontal),
         UGVMAV_ANGLE("fov_vertical_deg", s.marker.fov_vertical),
         UGVMAV_NUMBER("camera_height", s.marker.camera_height),
         UGVMAV_ANGLE("tilt_deg", s.marker.tilt), UGVMAV_NUMBER("range_min", s.marker.range_min),
         UGVMAV_NUMBER("range_max", s.marker.range_max),
         UGVMAV_ANGLE("normal_limit_deg", s.marker.normal_limit),
         UGVMAV_NUMBER("rate", s.marker.rate)},
        {UGVMAV_FLAG("enabled", s.marker.noise_enabled),
         UGVMAV_NUMBER("position_stddev", s.marker.position_stddev),
         UGVMAV_NUMBER("position_stddev_per_m", s.marker.position_stddev_per_m),
         UGVMAV_ANGLE("angle_stddev_deg", s.marker.angle_stddev),
         UGVMAV_ANGLE("angle_stddev_per_m_deg", s.marker.angle_stddev_per_m),
         UGVMAV_NUMBER("probability_loss_per_m", s.marker.probability_loss_per_m),
         UGVMAV_NUMBER("probability_loss_angle", s.marker.probability_loss_angle)}}},
      {"camera_front", cameraKeys(&SensorSet::camera_front)},
      {"camera_down", cameraKeys(&SensorSet::camera_down)},
      {"kinect", cameraKeys(&SensorSet::kinect)},
  };
  return sections;
}

#undef UGVMAV_NUMBER
#undef UGVMAV_ANGLE
#undef UGVMAV_COUNT
#undef UGVMAV_FLAG

std::vector<std::string> names(const Keys& keys) {
  std::vector<std::string> result;
  for (const Key& key : keys) result.push_back(key.name);
  return result;
}

// Reads the section tree, collecting diagnostics.
class Reader {
 public:
  explicit Reader(const world::Scene& scene) : scene_(scene), diagnostics_(scene) {}

  SensorConfig read() {
    SensorConfig config;
    const world::Settings& root = scene_.sensors;
    checkKeys(root, "sensors",
              {"lrf", "sonar", "depth", "marker", "camera_front", "camera_down", "kinect", "noise",
               "robots"});
    bool noise = true;
    if (const world::Settings* global = root.find("noise")) {
      if (const auto flag = boolean(*global, "sensors.noise")) noise = *flag;
    }
    for (const auto& [section, keys] : sectionKeys()) {
      if (const world::Settings* node = root.find(section))
        applySection(*node, "sensors." + section, keys, config.defaults);
    }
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
        checkKeys(node, path,
                  ugv ? std::vector<std::string>{"lrf", "marker", "kinect"}
                      : std::vector<std::string>{"sonar", "depth", "camera_front", "camera_down"});
        SensorSet& set = config.per_robot[name];
        for (const auto& [section, keys] : sectionKeys()) {
          if (const world::Settings* child = node.find(section))
            applySection(*child, path + "." + section, keys, set);
        }
        if (defaults_valid) validate(set, path, node);
      }
    }
    if (!noise) config.disableNoise();
    diagnostics_.throwIfAny();
    return config;
  }

 private:
  void error(int line, const std::string& message) { diagnostics_.error(line, message); }

  void checkKeys(const world::Settings& node, const std::string& path,
                 const std::vector<std::string>& known) {
    diagnostics_.checkKeys(node, path, known);
  }

  std::optional<bool> boolean(const world::Settings& node, const std::string& path) {
    if (node.kind == world::Settings::Kind::Scalar) {
      try {
        return YAML::Node(node.value).as<bool>();
      } catch (const YAML::Exception&) {
      }
    }
    error(node.line, path + ": must be true or false (" + node.value + ")");
    return std::nullopt;
  }

  std::optional<double> number(const world::Settings& node, const std::string& path,
                               Key::Type type) {
    if (type == Key::Type::Flag) {
      const auto flag = boolean(node, path);
      return flag ? std::optional<double>(*flag ? 1.0 : 0.0) : std::nullopt;
    }
    double value = 0.0;
    bool ok = node.kind == world::Settings::Kind::Scalar;
    if (ok) {
      try {
        value = YAML::Node(node.value).as<double>();
      } catch (const YAML::Exception&) {
        ok = false;
      }
    }
    if (!ok) {
      error(node.line, path + ": must be a number (" + node.value + ")");
      return std::nullopt;
    }
    if (!std::isfinite(value)) {
      error(node.line, path + ": must be finite (" + node.value + ")");
      return std::nullopt;
    }
    if (type == Key::Type::Count && (value != std::floor(value) || std::abs(value) > 1e6)) {
      error(node.line, path + ": must be a whole number (" + node.value + ")");
      return std::nullopt;
    }
    return value;
  }

  void applySection(const world::Settings& node, const std::string& path,
                    const std::pair<Keys, Keys>& keys, SensorSet& set) {
    std::vector<std::string> known = names(keys.first);
    known.push_back("noise");
    checkKeys(node, path, known);
    if (node.kind != world::Settings::Kind::Map) return;
    for (const Key& key : keys.first) {
      if (const world::Settings* child = node.find(key.name)) {
        if (const auto value = number(*child, path + "." + key.name, key.type))
          key.set(set, *value);
      }
    }
    if (const world::Settings* noise = node.find("noise")) {
      checkKeys(*noise, path + ".noise", names(keys.second));
      for (const Key& key : keys.second) {
        if (const world::Settings* child = noise->find(key.name)) {
          if (const auto value = number(*child, path + ".noise." + key.name, key.type))
            key.set(set, *value);
        }
      }
    }
  }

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
