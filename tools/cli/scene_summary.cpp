#include "tools/cli/scene_summary.hpp"
#include "world/numeric.hpp"

#include <fmt/format.h>

#include <cmath>
#include <map>

namespace ugvmav::tools {
namespace {

using world::kPi;

double degrees(double radians) { return radians * 180.0 / kPi; }

// Rounds an area to 0.0001 m², below any cell's area, so the JSON shows no float noise.
double roundArea(double area) { return std::round(area * 1e4) / 1e4; }

std::string plural(std::size_t count, const std::string& one, const std::string& many) {
  return fmt::format("{} {}", count, count == 1 ? one : many);
}

}  // namespace

std::string surfaceName(world::Surface surface) {
  switch (surface) {
    case world::Surface::Outside:
      return "outside";
    case world::Surface::Floor:
      return "floor";
    case world::Surface::BelowLaser:
      return "below_laser";
    case world::Surface::Elevated:
      return "elevated";
    case world::Surface::LowObstacle:
      return "low_obstacle";
    case world::Surface::TallObstacle:
      return "tall_obstacle";
  }
  return "unknown";
}

nlohmann::json sceneSummaryJson(const world::Scene& scene, const world::GroundTruth& ground_truth) {
  using nlohmann::json;
  json summary;
  summary["scene"] = scene.name;
  summary["file"] = scene.source_file.string();
  summary["seed"] = scene.seed;
  summary["bounds_min_m"] = {scene.bounds_min.x(), scene.bounds_min.y()};
  summary["bounds_max_m"] = {scene.bounds_max.x(), scene.bounds_max.y()};
  summary["size_m"] = {scene.size().x(), scene.size().y()};
  summary["wall_height_m"] = scene.wall_height;
  summary["wall_thickness_m"] = scene.wall_thickness;
  summary["inner_walls"] = scene.walls.size();
  if (scene.map_image) {
    const world::MapImage& map = *scene.map_image;
    summary["map_image"] = {{"yaml", map.yaml_path},
                            {"width_cells", map.width},
                            {"height_cells", map.height},
                            {"resolution_m", map.resolution}};
  } else {
    summary["map_image"] = nullptr;
  }
  summary["resolution_m"] = ground_truth.resolution();
  summary["area_F_m2"] = roundArea(ground_truth.areaFreeFloor());
  summary["area_A_m2"] = roundArea(ground_truth.areaElevated());
  summary["area_low_obstacles_m2"] = roundArea(ground_truth.areaOf(world::Surface::LowObstacle));
  summary["area_tall_obstacles_m2"] = roundArea(ground_truth.areaOf(world::Surface::TallObstacle));
  summary["area_below_laser_m2"] = roundArea(ground_truth.areaOf(world::Surface::BelowLaser));
  json objects = json::array();
  for (const world::SceneObject& object : scene.objects) {
    json entry = {{"type", world::toString(object.type)},
                  {"center", {object.center.x(), object.center.y()}},
                  {"height", object.height},
                  {"class", surfaceName(world::classifyTop(object.height, ground_truth.params()))}};
    if (object.type == world::ObjectType::Cylinder) {
      entry["radius"] = object.radius;
    } else {
      entry["size"] = {object.size.x(), object.size.y()};
      entry["yaw_deg"] = degrees(object.yaw);
    }
    if (object.type == world::ObjectType::Desk) entry["legs"] = object.legs;
    objects.push_back(entry);
  }
  summary["objects"] = objects;
  json robots = json::array();
  for (const world::RobotSpec& robot : scene.robots) {
    json entry = {{"name", robot.name},
                  {"type", world::toString(robot.type)},
                  {"pose", {robot.position.x(), robot.position.y(), degrees(robot.yaw)}},
                  {"footprint_radius_m", world::defaultFootprintRadius(robot.type)}};
    entry["partner"] = robot.partner.empty() ? json(nullptr) : json(robot.partner);
    robots.push_back(entry);
  }
  summary["robots"] = robots;
  return summary;
}

std::string sceneSummaryText(const world::Scene& scene, const world::GroundTruth& ground_truth) {
  const world::GroundTruthParams& params = ground_truth.params();
  std::string text =
      fmt::format("{}: a {:g} m x {:g} m world", scene.name, scene.size().x(), scene.size().y());
  if (scene.map_image) {
    const world::MapImage& map = *scene.map_image;
    text += fmt::format(" from the map image {} ({} x {} cells of {:g} m, walls {:g} m high)",
                        map.yaml_path, map.width, map.height, map.resolution, scene.wall_height);
  } else {
    text +=
        fmt::format(" (walls {:g} m high, {:g} m thick, {})", scene.wall_height,
                    scene.wall_thickness, plural(scene.walls.size(), "inner wall", "inner walls"));
  }

  std::map<world::ObjectType, std::size_t> count;
  std::size_t tables = 0;
  std::map<world::Surface, std::size_t> by_class;
  for (const world::SceneObject& object : scene.objects) {
    ++count[object.type];
    if (object.type == world::ObjectType::Desk && object.legs) ++tables;
    ++by_class[world::classifyTop(object.height, params)];
  }
  text += fmt::format(" with {}", plural(scene.objects.size(), "object", "objects"));
  if (!scene.objects.empty()) {
    std::vector<std::string> parts;
    if (count[world::ObjectType::Desk]) {
      parts.push_back(plural(count[world::ObjectType::Desk], "desk", "desks") +
                      (tables ? fmt::format(" ({} on legs)", tables) : ""));
    }
    if (count[world::ObjectType::Box])
      parts.push_back(plural(count[world::ObjectType::Box], "box", "boxes"));
    if (count[world::ObjectType::Cylinder]) {
      parts.push_back(plural(count[world::ObjectType::Cylinder], "cylinder", "cylinders"));
    }
    std::string joined;
    for (const auto& part : parts) joined += (joined.empty() ? "" : ", ") + part;
    text += " (" + joined + ")";
  }
  std::size_t ugvs = 0, mavs = 0;
  std::string pairs;
  for (const world::RobotSpec& robot : scene.robots) {
    if (robot.type == world::RobotType::Ugv) {
      ++ugvs;
    } else {
      ++mavs;
      pairs += (pairs.empty() ? "" : ", ") + robot.partner + "+" + robot.name;
    }
  }
  text += fmt::format(" and {}: {}, {}", plural(scene.robots.size(), "robot", "robots"),
                      plural(ugvs, "UGV", "UGVs"), plural(mavs, "MAV", "MAVs"));
  if (!pairs.empty()) text += " (pairs " + pairs + ")";
  text += fmt::format("; seed {}. ", scene.seed);
  text += fmt::format(
      "Ground truth at {:g} m: free floor F {:.2f} m², elevated area A {:.2f} m² (tops above the "
      "{:g} m laser plane "
      "and at most {:g} m, mappable from the {:g} m flight altitude)",
      ground_truth.resolution(), ground_truth.areaFreeFloor(), ground_truth.areaElevated(),
      params.laser_height, params.elevatedMaxHeight(), params.flight_altitude);
  if (by_class[world::Surface::LowObstacle]) {
    text += fmt::format("; {} ({:.2f} m², tops between {:g} m and {:g} m)",
                        plural(by_class[world::Surface::LowObstacle], "unmappable low obstacle",
                               "unmappable low obstacles"),
                        ground_truth.areaOf(world::Surface::LowObstacle),
                        params.elevatedMaxHeight(), params.flight_altitude);
  }
  if (by_class[world::Surface::TallObstacle]) {
    text += fmt::format("; {} at or above flight altitude, obstacles for MAVs too",
                        plural(by_class[world::Surface::TallObstacle], "object", "objects"));
  }
  if (by_class[world::Surface::BelowLaser]) {
    text += fmt::format("; {} at or below the laser plane, which the LRF does not see",
                        plural(by_class[world::Surface::BelowLaser], "object", "objects"));
  }
  text += ".";
  return text;
}

}  // namespace ugvmav::tools
