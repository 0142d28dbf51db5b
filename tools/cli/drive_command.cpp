#include "tools/cli/drive_command.hpp"

#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "robots/drive.hpp"
#include "robots/mav.hpp"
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
  const bool is_mav = robot->type == world::RobotType::Mav;
  if (!is_mav && goal.size() == 3) throw InputError("--to: a UGV goal is x,y (no z)");
  const robots::MavParams mav_params;
  if (is_mav && goal.size() == 3 && !(goal[2] > 0.2 && goal[2] < scene.wall_height - 0.1)) {
    throw InputError(fmt::format("--to: a MAV goal's z must lie between 0.2 m and {:g} m ({})",
                                 scene.wall_height - 0.1, options.to));
  }
  if (!options.out.empty()) {
    const std::filesystem::path out(options.out);
    const std::filesystem::path directory = out.has_parent_path() ? out.parent_path() : ".";
    std::error_code error;
    if (!std::filesystem::is_directory(directory, error)) {
      throw InputError("--out: directory " + directory.string() + " does not exist");
    }
  }

  world::World world(scene);
  // Every robot of the scene stands as a body where it starts (MAVs landed); only one moves.
  std::vector<std::unique_ptr<robots::UgvBody>> ugvs;
  std::vector<std::unique_ptr<robots::MavBody>> mavs;
  std::size_t index = 0;
  for (std::size_t i = 0; i < scene.robots.size(); ++i) {
    const world::RobotSpec& spec = scene.robots[i];
    if (spec.type == world::RobotType::Ugv) {
      if (&spec == robot) index = ugvs.size();
      ugvs.push_back(std::make_unique<robots::UgvBody>(world, robots::UgvParams{}, spec.position,
                                                       spec.yaw, static_cast<int>(i)));
    } else {
      if (&spec == robot) index = mavs.size();
      mavs.push_back(std::make_unique<robots::MavBody>(
          world, mav_params, spec.position, spec.yaw, static_cast<int>(i),
          world::Rng::stream(scene.seed, spec.name, "thrust")));
    }
  }
  world.step(20);  // settle on the floor
  robots::DriveResult result;
  if (is_mav) {
    // Take off straight up, then fly the via points and the goal at flight altitude (or the goal's
    // z).
    const double altitude = mav_params.flight_altitude;
    std::vector<Eigen::Vector3d> flight = {{robot->position.x(), robot->position.y(), altitude}};
    for (std::size_t i = 1; i < path.size(); ++i)
      flight.emplace_back(path[i].x(), path[i].y(), altitude);
    if (goal.size() == 3) flight.back().z() = goal[2];
    result = robots::flyMav(world, mavs, ugvs, index, flight, options.max_time);
  } else {
    result = robots::driveUgv(world, ugvs, index, path, robots::FollowerParams{}, options.max_time);
  }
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

void registerDrive(CLI::App& app, Commands& commands) {
  auto options = std::make_shared<DriveOptions>();
  CLI::App* drive =
      app.add_subcommand("drive", "Drive one robot to a goal with its controller (UGVs for now)");
  drive->add_option("scene", options->scene_file, "Scene file (YAML)")->required();
  drive->add_option("--robot", options->robot, "Robot name")->required();
  drive->add_option("--to", options->to, "Goal x,y (m)")->required();
  drive->add_option("--via", options->via, "Waypoints before the goal: x,y;x,y;...");
  drive->add_option("--out", options->out, "Write the trajectory as CSV (time_s,x,y,z,yaw)");
  drive->add_option("--max-time", options->max_time, "Simulated seconds at most")
      ->capture_default_str();
  commands.push_back({drive, [options] { return runDrive(*options); }});
}

}  // namespace ugvmav::tools
