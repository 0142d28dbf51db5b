// `ugvmav map`: every sensor of chosen robots at chosen poses, the maps and frontiers built from
// them, written as map_server map, PCD cloud, frontier list and a picture (the paper's Fig. 3).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "planner/mapping.hpp"
#include "tools/cli/cli_common.hpp"
#include "tools/cli/command.hpp"

namespace ugvmav::tools {

/// Options of `ugvmav map`.
struct MapOptions {
  std::string scene_file;
  std::vector<std::string> scan_from;  ///< "ROBOT@x,y,yaw_deg[,z]", in order
  std::string out;                     ///< output directory (made when missing)
  std::string noise = "on";            ///< on or off
  std::string raycaster;               ///< bullet, embree or empty (default)
  std::optional<unsigned long long> seed;
};

/// The scene's mapping settings (its `planner:` section) with what follows its sensors and
/// robots: the LRF range and field of view for the visibility gain, flight altitude, radii.
planner::MappingParams mappingParams(const LoadedScene& loaded);

/// A robot drawn on the map picture.
struct PictureRobot {
  Eigen::Vector2d position = Eigen::Vector2d::Zero();  ///< world, m
  double yaw = 0.0;                                    ///< rad
  bool mav = false;
  bool active = false;  ///< an active MAV (drawn blue)
  /// Distributed exploration: the robot's team id, drawn as a filled disc of the team's colour
  /// (six colours, by id); -1 draws none.
  int team = -1;
  bool yielding = false;  ///< yielding to another robot now: drawn inside an orange ring
  /// Stopped by its safety layer since the previous snapshot: drawn inside a red square.
  bool stopped = false;
};

/// PNG bytes of the team's maps seen from above, north up: free, occupied and unknown cells,
/// the elevated region, what the aerial cloud covers, the robots, and the candidates as arrows
/// in the paper's colours (red UGV, green passive MAV, blue MAV frontiers).
/// `pairs` (optional, world m) are drawn as thin lines: the visibility pairs allotted (a UGV or
/// its target and the MAV target it watches). Cloud cells are coloured by their height.
std::string mapPicturePng(
    const planner::TeamMap& map, const planner::FrontierSet& frontiers,
    const std::vector<PictureRobot>& robots,
    const std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>>& pairs = {});

/// Checks that directory `out` can be made or written into, before anything is written
/// (InputError naming --out otherwise).
void checkOutputDirectory(const std::filesystem::path& out);

/// Runs the command; returns the exit code. Throws InputError / SceneError on bad input.
int runMap(const MapOptions& options);

/// Adds `ugvmav map` with its options to `app` and to `commands`.
void registerMap(CLI::App& app, Commands& commands);

}  // namespace ugvmav::tools
