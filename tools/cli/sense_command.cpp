#include "tools/cli/sense_command.hpp"

#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "sensors/frames.hpp"
#include "sensors/mounts.hpp"
#include "tools/cli/cli_common.hpp"

namespace ugvmav::tools {
namespace {

// Parses --pose "x,y,yaw_deg[,z]" into x, y, yaw (rad), z.
Eigen::Vector4d parsePose(const std::string& text, bool& has_z) {
  const std::vector<double> values =
      parseNumbers(text, "--pose", 3, 4, "x,y,yaw_deg or x,y,yaw_deg,z in m and degrees");
  has_z = values.size() == 4;
  return Eigen::Vector4d(values[0], values[1], values[2] * M_PI / 180.0, has_z ? values[3] : 0.0);
}

nlohmann::json poseJson(const Eigen::Isometry3d& pose) {
  const auto values = sensors::xyzRollPitchYaw(pose);
  return {values[0], values[1], values[2], values[3], values[4], values[5]};
}

// The marker measurement of UGV `robot` at X_WB: --target's marker, else its partner's.
void senseMarker(const SenseOptions& options, const world::Scene& scene,
                 const world::RobotSpec* robot, const sensors::SensorSet& set,
                 const world::RayCaster& caster, const std::vector<Eigen::Isometry3d>& body_poses,
                 int own_body, world::Rng& rng, nlohmann::json& out, std::ostringstream& csv) {
  const Eigen::Isometry3d& X_WB = body_poses[static_cast<std::size_t>(own_body)];
  // The marker tracker looks for --target, else the UGV's partner MAV.
  const world::RobotSpec* mav = nullptr;
  if (!options.target.empty()) {
    mav = scene.findRobot(options.target);
    if (mav == nullptr || mav->type != world::RobotType::Mav) {
      throw InputError("--target: '" + options.target + "' is not a MAV of " + options.scene_file);
    }
  } else {
    for (const world::RobotSpec& candidate : scene.robots) {
      if (candidate.partner == robot->name) mav = &candidate;
    }
    if (mav == nullptr)
      throw InputError("--target: UGV '" + robot->name + "' has no partner MAV; name one");
  }
  int marker_id = 0, mav_index = 0;
  for (std::size_t i = 0, count = 0; i < scene.robots.size(); ++i) {
    if (scene.robots[i].type != world::RobotType::Mav) continue;
    if (&scene.robots[i] == mav)
      marker_id = static_cast<int>(count), mav_index = static_cast<int>(i);
    ++count;
  }
  const Eigen::Isometry3d& X_WM = body_poses[static_cast<std::size_t>(mav_index)];
  const sensors::MarkerTracker tracker(set.marker);
  const sensors::MarkerDetection detection =
      tracker.measure(caster, X_WB.translation().head<2>(), own_body, sensors::markerCenter(X_WM),
                      sensors::xyzRollPitchYaw(X_WM)[5], marker_id, rng);
  out["sensor_pose_world"] = poseJson(detection.camera_pose);
  out["target"] = mav->name;
  out["detected"] = detection.detected;
  out["visible"] = detection.visible;
  out["probability"] = detection.probability;
  out["id"] = detection.id;
  out["distance"] = detection.distance;
  out["normal_angle"] = detection.normal_angle;
  out["position"] = {detection.position.x(), detection.position.y(), detection.position.z()};
  out["quaternion"] = {detection.orientation.x(), detection.orientation.y(),
                       detection.orientation.z(), detection.orientation.w()};
  csv << "detected,id,x,y,z,qx,qy,qz,qw\n";
  csv << fmt::format("{},{},{},{},{},{},{},{},{}\n", detection.detected ? 1 : 0, detection.id,
                     detection.position.x(), detection.position.y(), detection.position.z(),
                     detection.orientation.x(), detection.orientation.y(),
                     detection.orientation.z(), detection.orientation.w());
}

}  // namespace

int runSense(const SenseOptions& options) {
  if (options.noise != "on" && options.noise != "off")
    throw InputError("--noise: must be on or off (" + options.noise + ")");
  if (options.format != "json" && options.format != "csv") {
    throw InputError("--format: must be json or csv (" + options.format + ")");
  }
  const std::vector<std::string> known = {"lrf", "sonar", "depth", "marker"};
  if (std::find(known.begin(), known.end(), options.sensor) == known.end()) {
    throw InputError("--sensor: must be lrf, sonar, depth or marker (" + options.sensor + ")");
  }
  const world::RayCasterBackend backend = rayCasterBackend(options.raycaster);
  LoadedScene loaded = loadScene(options.scene_file);
  const world::Scene& scene = loaded.scene;
  const world::RobotSpec* robot = scene.findRobot(options.robot);
  if (robot == nullptr)
    throw InputError("--robot: '" + options.robot + "' is not a robot of " + options.scene_file);
  const bool ugv_sensor = options.sensor == "lrf" || options.sensor == "marker";
  if (ugv_sensor != (robot->type == world::RobotType::Ugv)) {
    throw InputError(
        fmt::format("--sensor: a {} has no {} (UGVs carry lrf and marker, MAVs sonar and depth)",
                    world::toString(robot->type), options.sensor));
  }
  if (options.noise == "off") loaded.sensors.disableNoise();
  const sensors::SensorSet& set = loaded.sensors.forRobot(robot->name);

  // Robot bodies at their starts; the sensing robot at --pose.
  std::vector<Eigen::Isometry3d> body_poses;
  std::vector<world::RobotBody> bodies;
  int own_body = -1;
  for (std::size_t i = 0; i < scene.robots.size(); ++i) {
    Eigen::Isometry3d X_WB = startBodyPose(scene.robots[i]);
    if (&scene.robots[i] == robot) {
      own_body = static_cast<int>(i);
      if (!options.pose.empty()) {
        bool has_z = false;
        const Eigen::Vector4d pose = parsePose(options.pose, has_z);
        const double z =
            has_z ? pose[3]
                  : (robot->type == world::RobotType::Ugv ? 0.0 : world::kDefaultFlightAltitude);
        X_WB = sensors::planarPose(pose[0], pose[1], z, pose[2]);
      }
    }
    body_poses.push_back(X_WB);
    bodies.push_back(robotBody(scene.robots[i], X_WB));
  }
  const auto caster = world::makeRayCaster(backend, scene);
  caster->setRobotBodies(bodies);
  const Eigen::Isometry3d& X_WB = body_poses[static_cast<std::size_t>(own_body)];
  world::Rng rng =
      world::Rng::stream(options.seed ? *options.seed : scene.seed, robot->name, options.sensor);

  nlohmann::json out = {{"robot", robot->name},
                        {"sensor", options.sensor},
                        {"stamp_s", 0.0},
                        {"noise", options.noise == "on"},
                        {"raycaster", world::toString(backend)}};
  std::ostringstream csv;
  if (options.sensor == "lrf") {
    const sensors::Lrf lrf(set.lrf, rng);
    const Eigen::Isometry3d X_WS = sensors::lrfPose(X_WB, set.lrf);
    const sensors::LaserScan scan = lrf.measure(*caster, X_WS, own_body, rng);
    out["sensor_pose_world"] = poseJson(X_WS);
    out["angle_min"] = scan.angle_min;
    out["angle_max"] = scan.angle_max;
    out["angle_increment"] = scan.angle_increment;
    out["range_min"] = scan.range_min;
    out["range_max"] = scan.range_max;
    out["ranges"] = scan.ranges;
    csv << "angle,range\n";
    for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
      csv << fmt::format("{},{}\n", scan.angle_min + i * scan.angle_increment, scan.ranges[i]);
    }
  } else if (options.sensor == "sonar") {
    const sensors::Sonar sonar(set.sonar, rng);
    const Eigen::Isometry3d X_WS = sensors::sonarPose(X_WB);
    const sensors::SonarReading reading = sonar.measure(*caster, X_WS, own_body, rng);
    out["sensor_pose_world"] = poseJson(X_WS);
    out["range_min"] = reading.range_min;
    out["range_max"] = reading.range_max;
    out["ranges"] = reading.ranges;
    out["angles"] = reading.angles;
    csv << "angle,range\n";
    for (std::size_t i = 0; i < reading.ranges.size(); ++i)
      csv << fmt::format("{},{}\n", reading.angles[i], reading.ranges[i]);
  } else if (options.sensor == "depth") {
    const sensors::DepthSensor depth(set.depth);
    const Eigen::Isometry3d X_WC = sensors::depthOpticalPose(X_WB);
    const sensors::DepthCloud cloud = depth.measure(*caster, X_WC, own_body, rng);
    out["sensor_pose_world"] = poseJson(X_WC);
    out["frame"] = "world";
    nlohmann::json points = nlohmann::json::array();
    csv << "x,y,z\n";
    for (const Eigen::Vector3d& point : cloud.points) {
      const Eigen::Vector3d world_point = X_WC * point;
      points.push_back({world_point.x(), world_point.y(), world_point.z()});
      csv << fmt::format("{},{},{}\n", world_point.x(), world_point.y(), world_point.z());
    }
    out["points"] = points;
  } else {
    senseMarker(options, scene, robot, set, *caster, body_poses, own_body, rng, out, csv);
  }
  if (options.format == "json") {
    std::cout << out.dump() << "\n";
  } else {
    std::cout << csv.str();
  }
  return kExitOk;
}

void registerSense(CLI::App& app, Commands& commands) {
  auto options = std::make_shared<SenseOptions>();
  CLI::App* sense = app.add_subcommand("sense", "Print one measurement of one sensor of one robot");
  sense->add_option("scene", options->scene_file, "Scene file (YAML)")->required();
  sense->add_option("--robot", options->robot, "Robot name")->required();
  sense->add_option("--sensor", options->sensor, "lrf or marker (UGV), sonar or depth (MAV)")
      ->required();
  sense->add_option("--pose", options->pose,
                    "Place the robot body at x,y,yaw_deg[,z] first (z: floor for a UGV, flight "
                    "altitude for a MAV)");
  sense->add_option("--noise", options->noise, "on or off")->capture_default_str();
  sense->add_option("--format", options->format, "json or csv")->capture_default_str();
  sense->add_option("--raycaster", options->raycaster,
                    "bullet or embree (default: embree where built)");
  sense->add_option("--target", options->target,
                    "marker: the MAV to look for (default: the UGV's partner)");
  sense->add_option("--seed", options->seed, "Master seed (default: the scene's)");
  commands.push_back({sense, [options] { return runSense(*options); }});
}

}  // namespace ugvmav::tools
