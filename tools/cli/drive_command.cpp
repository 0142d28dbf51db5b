#include "tools/cli/drive_command.hpp"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "robots/drive.hpp"
#include "tools/cli/cli_common.hpp"
#include "world/atomic_file.hpp"

namespace ugvmav::tools {
int runDrive(const DriveOptions& options) {
  if (!(options.max_time > 0.0 && options.max_time <= 86400.0)) {
    throw InputError(fmt::format("--max-time: must lie in (0, 86400] s ({})", options.max_time));
  }
  const LoadedScene loaded = loadScene(options.scene_file);
  const world::Scene& scene = loaded.scene;
  const world::RobotSpec* robot = scene.findRobot(options.robot);
  if (robot == nullptr)
    throw InputError("--robot: '" + options.robot + "' is not a robot of " + options.scene_file);
  std::vector<Eigen::Vector2d> path = {robot->position};
  auto inside = [&](const Eigen::Vector2d& point) {
    return (point.array() >= scene.bounds_min.array()).all() &&
           (point.array() <= scene.bounds_max.array()).all();
  };
  if (!options.via.empty()) {
    std::stringstream stream(options.via);
    std::string waypoint;
    while (std::getline(stream, waypoint, ';')) {
      const std::vector<double> values =
          parseNumbers(waypoint, "--via", 2, 2, "waypoints x,y;x,y;... in m");
      path.emplace_back(values[0], values[1]);
      if (!inside(path.back()))
        throw InputError("--via: waypoint (" + waypoint + ") is outside the world");
    }
  }
  const std::vector<double> goal = parseNumbers(options.to, "--to", 2, 3, "x,y or x,y,z in m");
  path.emplace_back(goal[0], goal[1]);
  if (!inside(path.back())) {
    throw InputError(fmt::format("--to: goal ({}) is outside the world [{:g}, {:g}] x [{:g}, {:g}]",
                                 options.to, scene.bounds_min.x(), scene.bounds_max.x(),
                                 scene.bounds_min.y(), scene.bounds_max.y()));
  }
  if (robot->type != world::RobotType::Ugv) {
    std::cerr
        << "ugvmav drive: MAV flight is not built yet (only UGVs can be driven in this version)\n";
    return kExitFailure;
  }
  if (goal.size() == 3) throw InputError("--to: a UGV goal is x,y (no z)");
  if (!options.out.empty()) {
    const std::filesystem::path out(options.out);
    const std::filesystem::path directory = out.has_parent_path() ? out.parent_path() : ".";
    std::error_code error;
    if (!std::filesystem::is_directory(directory, error)) {
      throw InputError("--out: directory " + directory.string() + " does not exist");
    }
  }

  world::World world(scene);
  // Every UGV of the scene stands as a body (the others stay still); MAVs are not in the
  // world yet.
  std::vector<std::unique_ptr<robots::UgvBody>> bodies;
  std::size_t index = 0;
  for (std::size_t i = 0; i < scene.robots.size(); ++i) {
    if (scene.robots[i].type != world::RobotType::Ugv) continue;
    if (&scene.robots[i] == robot) index = bodies.size();
    bodies.push_back(std::make_unique<robots::UgvBody>(world, robots::UgvParams{},
                                                       scene.robots[i].position,
                                                       scene.robots[i].yaw, static_cast<int>(i)));
  }
  const robots::DriveResult result =
      robots::driveUgv(world, bodies, index, path, robots::FollowerParams{}, options.max_time);
  const char* status_names[] = {"idle", "following", "arrived", "backing_off", "stuck"};
  nlohmann::json collisions = nlohmann::json::array();
  for (const robots::CollisionEvent& event : result.collisions) {
    collisions.push_back(
        {{"time_s", event.time},
         {"with", event.other_robot >= 0
                      ? scene.robots[static_cast<std::size_t>(event.other_robot)].name
                      : "static"},
         {"solid", event.solid}});
  }
  const nlohmann::json out = {{"robot", robot->name},
                              {"arrived", result.arrived},
                              {"status", status_names[static_cast<int>(result.status)]},
                              {"time_s", result.time},
                              {"distance_m", result.distance},
                              {"collisions", result.collisions.size()},
                              {"collision_events", collisions},
                              {"final_pose",
                               {result.final_pose.position.x(), result.final_pose.position.y(),
                                result.final_pose.position.z(), result.final_pose.yaw}}};
  if (!options.out.empty()) {
    std::string csv = "time_s,x,y,z,yaw\n";
    for (const robots::TrajectorySample& sample : result.trajectory) {
      csv += fmt::format("{},{},{},{},{}\n", sample.time, sample.position.x(), sample.position.y(),
                         sample.position.z(), sample.yaw);
    }
    world::writeFileAtomically(options.out, csv);
  }
  std::cout << out.dump() << "\n";
  return kExitOk;
}

}  // namespace ugvmav::tools
