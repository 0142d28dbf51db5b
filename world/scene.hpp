// The scene model: an immutable, validated description of one indoor world (walls, objects,
// robots) parsed from a YAML scene file. See docs/scenes.md for the file format.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "world/robot_dimensions.hpp"
#include "world/settings.hpp"

namespace ugvmav::world {

/// An inner wall: a straight segment in the floor plane, world frame, metres.
struct WallSegment {
  Eigen::Vector2d start = Eigen::Vector2d::Zero();
  Eigen::Vector2d end = Eigen::Vector2d::Zero();
  bool operator==(const WallSegment& other) const;
};

/// Kinds of objects standing on the floor.
enum class ObjectType { Desk, Box, Cylinder };

/// An object standing on the floor. Lengths in metres, yaw in radians (about +z).
struct SceneObject {
  ObjectType type = ObjectType::Box;
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  Eigen::Vector2d size =
      Eigen::Vector2d::Zero();  ///< footprint (x, y) in the object frame; desk, box
  double radius = 0.0;          ///< cylinder only
  double height = 0.0;          ///< top above the floor
  double yaw = 0.0;             ///< rad; desk, box
  bool legs = false;            ///< desk only: a table on four legs
  double leg_width = 0.05;      ///< desk with legs: square leg side, m
  bool operator==(const SceneObject& other) const;
};

/// Table top thickness of a desk on legs, m (the legs carry it).
inline constexpr double kTableTopThickness = 0.03;

/// A robot's start: planar pose on the floor (x, y in m, yaw in rad) and, for a MAV, its UGV
/// partner.
struct RobotSpec {
  std::string name;
  RobotType type = RobotType::Ugv;
  Eigen::Vector2d position = Eigen::Vector2d::Zero();
  double yaw = 0.0;
  std::string partner;  ///< MAV: the UGV it starts paired with; empty for a UGV
  bool operator==(const RobotSpec& other) const;
};

/// Occupancy of one map_server image cell.
enum class MapCell : std::uint8_t { Free, Occupied, Unknown };

/// A ROS map_server map imported as the world's walls. Cells are stored row by row from the
/// bottom (y = origin.y) upwards, each row from x = origin.x eastwards.
struct MapImage {
  std::string yaml_path;  ///< as written in the scene file (relative to it)
  std::filesystem::path resolved_yaml_path;
  std::filesystem::path image_path;                  ///< resolved image file
  double resolution = 0.0;                           ///< m per cell
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();  ///< world position of the lower-left corner, m
  int width = 0;                                     ///< cells along x
  int height = 0;                                    ///< cells along y
  std::vector<MapCell> cells;
  MapCell at(int column, int row) const {
    return cells[static_cast<std::size_t>(row) * width + column];
  }
  bool operator==(const MapImage& other) const;
};

/// The key of the robot list in the mapping form of a scene's `robots:` section (`robots:` as a
/// list is the same as `robots: {fleet: LIST}`).
inline constexpr const char* kRobotListKey = "fleet";

/// A validated scene. Immutable once built by parseScene/loadScene.
struct Scene {
  std::string name;
  std::uint64_t seed = 1;
  std::filesystem::path source_file;                     ///< file it was read from (empty for text)
  Eigen::Vector2d bounds_min = Eigen::Vector2d::Zero();  ///< floor rectangle, world frame, m
  Eigen::Vector2d bounds_max = Eigen::Vector2d::Zero();
  double wall_height = 2.5;     ///< m, inner, outer and map walls
  double wall_thickness = 0.1;  ///< m, inner and outer walls
  std::vector<WallSegment> walls;
  std::optional<MapImage> map_image;
  std::vector<SceneObject> objects;
  std::vector<RobotSpec> robots;
  /// The settings of the `robots:` section in its mapping form (`ugv:`, `mav:`, ...; every key
  /// but `fleet`, the robot list), validated by the robots layer (robots/robot_config.hpp).
  Settings robot_settings;
  Settings sensors;  ///< the `sensors:` section, validated by the sensors layer
                     ///< (sensors/sensor_config.hpp)
  Settings planner;  ///< the `planner:` section, validated by the planner layer
                     ///< (planner/planner_config.hpp)
  std::vector<OverrideLines> override_lines;  ///< where the `--set` overrides' lines lie (none
                                              ///< without overrides); not compared by ==

  Eigen::Vector2d size() const { return bounds_max - bounds_min; }
  /// The robot with this name, or nullptr.
  const RobotSpec* findRobot(const std::string& robot_name) const;
  bool operator==(const Scene& other) const;
};

/// Cells of the planning grid at 0.05 m above which a world is refused: 64 Mi cells, i.e. 1 GiB at
/// the 16 bytes per cell the maps and distance fields take (about 400 m x 400 m).
inline constexpr std::uint64_t kMaxPlanningCells = 64ull * 1024 * 1024;
/// Resolution at which kMaxPlanningCells is checked, m.
inline constexpr double kPlanningCellSize = 0.05;

/// Largest wall height and thickness a scene may set, m (indoor worlds).
inline constexpr double kMaxWallHeight = 20.0;
inline constexpr double kMaxWallThickness = 1.0;

/// A `--set KEY=VALUE` change to a scene file, applied before the scene is validated. `key` is a
/// dotted path of mapping keys ("seed", "planner.replan", "sensors.robots.ugv1.lrf.beams"); `value`
/// is YAML text ("7", "on_arrival", "[1, 2]", "{a: 1}"; empty is null).
struct SceneOverride {
  std::string key;
  std::string value;
  /// The override as named in messages: "--set KEY=VALUE".
  std::string option() const;
};

/// Reads and validates a scene file; throws SceneError naming the file and line of each problem.
Scene loadScene(const std::filesystem::path& file);

/// Reads a scene file, applies `overrides` in order, and validates the result exactly as a file.
/// Each override replaces the value of its key, or adds the key, creating missing mappings on the
/// way; a key path through a list or a scalar is an error. A problem at an overridden key or inside
/// its value is reported as "--set KEY=VALUE: message"; problems elsewhere keep FILE:LINE. Relative
/// paths still resolve against the file's directory.
Scene loadScene(const std::filesystem::path& file, const std::vector<SceneOverride>& overrides);

/// Parses and validates scene text. `display_name` names it in errors; relative paths in it
/// resolve against `base_directory`.
Scene parseScene(const std::string& text, const std::string& display_name,
                 const std::filesystem::path& base_directory);

/// Parses scene text, applies `overrides` as loadScene does, and validates the result.
Scene parseScene(const std::string& text, const std::string& display_name,
                 const std::filesystem::path& base_directory,
                 const std::vector<SceneOverride>& overrides);

/// Writes a scene back as YAML text that parseScene reads into an equal scene.
std::string writeScene(const Scene& scene);

/// Scene-file names of the enums.
std::string toString(ObjectType type);
std::string toString(RobotType type);

}  // namespace ugvmav::world
