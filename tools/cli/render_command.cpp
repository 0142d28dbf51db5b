#include "tools/cli/render_command.hpp"

#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>

#include "sensors/camera.hpp"
#include "sensors/frames.hpp"
#include "tools/cli/camera_output.hpp"
#include "tools/cli/cli_common.hpp"
#include "tools/cli/map_command.hpp"

namespace ugvmav::tools {

int runRender(const RenderOptions& options) {
  if (options.noise != "on" && options.noise != "off")
    throw InputError("--noise: must be on or off (" + options.noise + ")");
  if (options.frames < 1 || options.frames > 100000)
    throw InputError(fmt::format("--frames: must be 1 to 100000 ({})", options.frames));
  if (options.rate && !(*options.rate > 0.0 && *options.rate <= 1000.0))
    throw InputError(
        fmt::format("--rate: must be a positive number of Hz, at most 1000 ({:g})", *options.rate));
  std::optional<sensors::CameraKind> requested;
  if (!options.camera.empty()) {
    requested = sensors::parseCameraKind(options.camera);
    if (!requested)
      throw InputError("--camera: must be front, down or kinect (" + options.camera + ")");
  }
  const std::filesystem::path out(options.out);
  checkOutputDirectory(out);
  LoadedScene loaded = loadScene(options.scene_file, options.set);
  const world::Scene& scene = loaded.scene;
  const world::RobotSpec* robot = scene.findRobot(options.robot);
  if (robot == nullptr)
    throw InputError("--robot: '" + options.robot + "' is not a robot of " + options.scene_file);
  const bool ugv = robot->type == world::RobotType::Ugv;
  const sensors::CameraKind kind =
      requested ? *requested : (ugv ? sensors::CameraKind::Kinect : sensors::CameraKind::Front);
  if ((kind == sensors::CameraKind::Kinect) != ugv) {
    throw InputError(
        fmt::format("--camera: a {} has no {} camera (MAVs carry front and down, "
                    "UGVs kinect)",
                    world::toString(robot->type), sensors::toString(kind)));
  }
  if (options.noise == "off") loaded.sensors.disableNoise();
  const sensors::SensorSet& set = loaded.sensors.forRobot(robot->name);
  const sensors::CameraParams& params = set.camera(kind);
  const double rate = options.rate ? *options.rate : params.rate;

  // Robot bodies at their starts; the rendering robot at --pose (z = its body height: the floor
  // for a UGV, the body centre for a MAV).
  std::vector<world::RobotBody> bodies;
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  int own_body = -1;
  for (std::size_t i = 0; i < scene.robots.size(); ++i) {
    Eigen::Isometry3d pose = startBodyPose(scene.robots[i]);
    if (&scene.robots[i] == robot) {
      own_body = static_cast<int>(i);
      if (!options.pose.empty()) {
        const std::vector<double> values = parseNumbers(
            options.pose, "--pose", 3, 4, "x,y,yaw_deg or x,y,yaw_deg,z in m and degrees");
        const double z =
            values.size() == 4 ? values[3] : (ugv ? 0.0 : world::kDefaultFlightAltitude);
        pose = sensors::planarPose(values[0], values[1], z, values[2] * M_PI / 180.0);
      }
      X_WB = pose;
    }
    bodies.push_back(robotBody(scene.robots[i], pose));
  }
  const sensors::Camera camera(kind, params);
  const Eigen::Isometry3d X_WC = sensors::cameraOpticalPose(kind, X_WB, set.marker);

  const std::unique_ptr<world::Renderer> renderer =
      openRenderer(scene, options.egl_device, "ugvmav render", options.quiet);
  renderer->setRobots(sensors::renderRobots(scene, loaded.sensors, bodies));
  CameraFrameWriter writer(out);
  world::Rng rng = world::Rng::stream(options.seed ? *options.seed : scene.seed, robot->name,
                                      "camera_" + sensors::toString(kind));
  world::RenderedFrame frame;
  CameraFrameInfo info;
  info.robot = robot->name;
  info.camera = kind;
  info.X_WC = X_WC;
  info.device = renderer->device().describe();
  for (int index = 0; index < options.frames; ++index) {
    // The world stands still: frames differ in their time stamp and their noise draw.
    camera.capture(*renderer, X_WC, own_body, rng, frame, &X_WC);
    info.index = index;
    info.stamp = index / rate;
    writer.write(frame, camera.intrinsics(), info);
  }
  writer.finish();
  if (!options.quiet) {
    std::cerr << fmt::format("ugvmav render: {} frame{} of {}:{} ({}x{}) in {}\n", options.frames,
                             options.frames == 1 ? "" : "s", robot->name, sensors::toString(kind),
                             frame.width, frame.height, out.string());
  }
  return kExitOk;
}

void registerRender(CLI::App& app, Commands& commands) {
  auto options = std::make_shared<RenderOptions>();
  CLI::App* render = app.add_subcommand(
      "render",
      "Render a robot's camera offscreen (EGL): rgb_NNNN.png, depth_NNNN.png (16-bit mm), "
      "camera_info_NNNN.json");
  render->add_option("scene", options->scene_file, "Scene file (YAML)")->required();
  render->add_option("--robot", options->robot, "Robot name")->required();
  render->add_option("--camera", options->camera,
                     "front or down (MAV), kinect (UGV) [default: front for a MAV, kinect for a "
                     "UGV]");
  render->add_option("--pose", options->pose,
                     "Place the robot body at x,y,yaw_deg[,z] first (z: the body height, 0 for a "
                     "UGV on the floor, the body centre of a MAV, default 1.5)");
  render->add_option("--out", options->out, "Output directory")->required();
  render->add_option("--frames", options->frames, "Frames to render, numbered from 0000")
      ->capture_default_str();
  render->add_option("--rate", options->rate,
                     "Hz between the frames' time stamps [default: the camera's rate]");
  render->add_option("--noise", options->noise, "on or off")->capture_default_str();
  render->add_option("--seed", options->seed, "Master seed (default: the scene's)");
  render->add_option("--set", options->set,
                     "Override a scene key: key=value (e.g. sensors.camera_front.width=320)");
  render->add_option("--egl-device", options->egl_device,
                     "EGL device index (default: UGVMAV_EGL_DEVICE, else the first GPU, else Mesa "
                     "llvmpipe)");
  render->add_flag("--quiet", options->quiet, "Print nothing but errors");
  commands.push_back({render, [options] { return runRender(*options); }});
}

}  // namespace ugvmav::tools
