#include "world/scene.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "world/geometry.hpp"
#include "world/map_image.hpp"
#include "world/numeric.hpp"
#include "world/scene_parser.hpp"

namespace ugvmav::world {
namespace {

using namespace scene_parsing;

std::string formatNumber(double value) { return fmt::format("{}", value); }
std::string formatPair(const Eigen::Vector2d& value) {
  return "[" + formatNumber(value.x()) + ", " + formatNumber(value.y()) + "]";
}

bool yawEqual(double a, double b) { return std::abs(a - b) <= kYawTolerance; }

}  // namespace

bool WallSegment::operator==(const WallSegment& other) const {
  return start == other.start && end == other.end;
}

bool SceneObject::operator==(const SceneObject& other) const {
  return type == other.type && center == other.center && size == other.size &&
         radius == other.radius && height == other.height && yawEqual(yaw, other.yaw) &&
         legs == other.legs && leg_width == other.leg_width;
}

bool RobotSpec::operator==(const RobotSpec& other) const {
  return name == other.name && type == other.type && position == other.position &&
         yawEqual(yaw, other.yaw) && partner == other.partner;
}

bool MapImage::operator==(const MapImage& other) const {
  return yaml_path == other.yaml_path && resolution == other.resolution && origin == other.origin &&
         width == other.width && height == other.height && cells == other.cells;
}

bool Scene::operator==(const Scene& other) const {
  return name == other.name && seed == other.seed && bounds_min == other.bounds_min &&
         bounds_max == other.bounds_max && wall_height == other.wall_height &&
         wall_thickness == other.wall_thickness && walls == other.walls &&
         map_image == other.map_image && objects == other.objects && robots == other.robots &&
         robot_settings == other.robot_settings && sensors == other.sensors &&
         planner == other.planner;
}

const RobotSpec* Scene::findRobot(const std::string& robot_name) const {
  for (const RobotSpec& robot : robots) {
    if (robot.name == robot_name) return &robot;
  }
  return nullptr;
}

std::string SceneOverride::option() const { return "--set " + key + "=" + value; }

std::string toString(ObjectType type) {
  switch (type) {
    case ObjectType::Desk:
      return "desk";
    case ObjectType::Box:
      return "box";
    case ObjectType::Cylinder:
      return "cylinder";
  }
  return "unknown";
}

std::string toString(RobotType type) { return type == RobotType::Ugv ? "ugv" : "mav"; }

Scene parseScene(const std::string& text, const std::string& display_name,
                 const std::filesystem::path& base_directory) {
  return parseScene(text, display_name, base_directory, {});
}

Scene parseScene(const std::string& text, const std::string& display_name,
                 const std::filesystem::path& base_directory,
                 const std::vector<SceneOverride>& overrides) {
  return Parser(display_name, base_directory).parse(text, overrides);
}

Scene loadScene(const std::filesystem::path& file) { return loadScene(file, {}); }

Scene loadScene(const std::filesystem::path& file, const std::vector<SceneOverride>& overrides) {
  std::error_code error;
  if (!std::filesystem::is_regular_file(file, error)) {
    throw SceneError(
        {{file.string(), 1, "cannot read the scene file (not found or not a regular file)"}});
  }
  std::ifstream stream(file, std::ios::binary);
  std::stringstream buffer;
  buffer << stream.rdbuf();
  if (!stream) throw SceneError({{file.string(), 1, "cannot read the scene file"}});
  Scene scene = parseScene(buffer.str(), file.string(), file.parent_path(), overrides);
  scene.source_file = file;
  return scene;
}

namespace {
// A settings tree as block YAML, `indent` spaces deep.
void writeSettings(const Settings& node, int indent, std::string& out) {
  for (const auto& [key, child] : node.entries) {
    out += std::string(static_cast<std::size_t>(indent), ' ') + key + ":";
    if (child.kind == Settings::Kind::Map) {
      out += child.entries.empty() ? " {}\n" : "\n";
      writeSettings(child, indent + 2, out);
    } else {
      out += " " + child.value + "\n";
    }
  }
}
}  // namespace

std::string writeScene(const Scene& scene) {
  std::string out;
  out += "name: " + scene.name + "\n";
  out += "seed: " + std::to_string(scene.seed) + "\n";
  out += "world:\n";
  if (scene.map_image) {
    out += "  map_image: " + scene.map_image->yaml_path + "\n";
  } else {
    out += "  size: " + formatPair(scene.bounds_max - scene.bounds_min) + "\n";
  }
  out += "  wall_height: " + formatNumber(scene.wall_height) + "\n";
  out += "  wall_thickness: " + formatNumber(scene.wall_thickness) + "\n";
  if (!scene.walls.empty()) {
    out += "  walls:\n";
    for (const WallSegment& wall : scene.walls)
      out += "    - [" + formatPair(wall.start) + ", " + formatPair(wall.end) + "]\n";
  }
  if (!scene.objects.empty()) {
    out += "  objects:\n";
    for (const SceneObject& object : scene.objects) {
      out += "    - {type: " + toString(object.type) + ", center: " + formatPair(object.center);
      if (object.type == ObjectType::Cylinder) {
        out += ", radius: " + formatNumber(object.radius);
      } else {
        out += ", size: " + formatPair(object.size) +
               ", yaw_deg: " + formatNumber(radiansToDegrees(object.yaw));
      }
      out += ", height: " + formatNumber(object.height);
      if (object.type == ObjectType::Desk && object.legs) {
        out += ", legs: true, leg_width: " + formatNumber(object.leg_width);
      }
      out += "}\n";
    }
  }
  out += "robots:\n";
  // With settings, the mapping form: the list under `fleet`, then the settings.
  const bool mapping = !scene.robot_settings.entries.empty();
  if (mapping) out += std::string("  ") + kRobotListKey + ":\n";
  for (const RobotSpec& robot : scene.robots) {
    out += std::string(mapping ? "    " : "") + "  - {name: " + robot.name +
           ", type: " + toString(robot.type) + ", pose: [" + formatNumber(robot.position.x()) +
           ", " + formatNumber(robot.position.y()) + ", " +
           formatNumber(radiansToDegrees(robot.yaw)) + "]";
    if (!robot.partner.empty()) out += ", partner: " + robot.partner;
    out += "}\n";
  }
  if (mapping) writeSettings(scene.robot_settings, 2, out);
  if (!scene.sensors.entries.empty()) {
    out += "sensors:\n";
    writeSettings(scene.sensors, 2, out);
  }
  if (!scene.planner.entries.empty()) {
    out += "planner:\n";
    writeSettings(scene.planner, 2, out);
  }
  return out;
}

}  // namespace ugvmav::world
