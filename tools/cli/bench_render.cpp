// `ugvmav bench render`: frames per second of each camera on the shipped scenes (render and
// read-back of colour and depth, the renderer alone: no noise, no files), against a plain scene of
// 200 boxes rendered in the same run.
#include <fmt/format.h>

#include <chrono>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "sensors/camera.hpp"
#include "tools/cli/bench_command.hpp"
#include "tools/cli/camera_output.hpp"
#include "tools/cli/cli_common.hpp"

namespace ugvmav::tools {
namespace {

// A 40 m x 40 m room with 200 boxes on a grid (the design note's baseline).
std::string boxesScene() {
  std::ostringstream text;
  text << "name: boxes_200\nworld:\n  size: [40, 40]\n  objects:\n";
  for (int i = 0; i < 200; ++i) {
    const double x = 2.0 + 2.5 * (i % 15), y = 2.0 + 2.8 * (i / 15);
    text << fmt::format("    - {{type: box, center: [{}, {}], size: [0.6, 0.6], height: {}}}\n", x,
                        y, 0.4 + 0.1 * (i % 7));
  }
  text << "robots:\n  - {name: ugv1, type: ugv, pose: [1, 1, 45]}\n"
          "  - {name: mav1, type: mav, pose: [1, 1.8, 45], partner: ugv1}\n";
  return text.str();
}

struct Measured {
  double fps = 0.0;
  int width = 0, height = 0;
};

// Renders from the camera of `robot` at its start for `seconds` (after 5 warm-up frames).
Measured measure(world::Renderer& renderer, const LoadedScene& loaded,
                 const world::RobotSpec& robot, sensors::CameraKind kind, double seconds) {
  const sensors::SensorSet& set = loaded.sensors.forRobot(robot.name);
  const world::CameraIntrinsics intrinsics = set.camera(kind).intrinsics();
  std::vector<world::RobotBody> bodies;
  int own = -1;
  for (std::size_t i = 0; i < loaded.scene.robots.size(); ++i) {
    bodies.push_back(robotBody(loaded.scene.robots[i], startBodyPose(loaded.scene.robots[i])));
    if (loaded.scene.robots[i].name == robot.name) own = static_cast<int>(i);
  }
  renderer.setRobots(sensors::renderRobots(loaded.scene, loaded.sensors, bodies));
  const Eigen::Isometry3d X_WC = sensors::cameraOpticalPose(kind, startBodyPose(robot), set.marker);
  world::RenderedFrame frame;
  for (int k = 0; k < 5; ++k) renderer.render(X_WC, intrinsics, frame, own);
  const auto start = std::chrono::steady_clock::now();
  int frames = 0;
  double elapsed = 0.0;
  do {
    renderer.render(X_WC, intrinsics, frame, own);
    ++frames;
    elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  } while (elapsed < seconds);
  return {frames / elapsed, intrinsics.width, intrinsics.height};
}

}  // namespace

int runBenchRender(const BenchRenderOptions& options) {
  if (!(options.seconds > 0.0 && options.seconds <= 600.0))
    throw InputError(fmt::format("--seconds: must lie in (0, 600] ({:g})", options.seconds));
  std::vector<LoadedScene> scenes;
  for (const std::string& file : options.scene_files) scenes.push_back(loadScene(file));
  LoadedScene boxes;
  boxes.scene = world::parseScene(boxesScene(), "boxes_200", ".");
  boxes.sensors = sensors::readSensorConfig(boxes.scene);
  scenes.push_back(boxes);

  nlohmann::json out = nlohmann::json::object();
  std::string device;
  double baseline = 0.0, office = 0.0;
  for (const LoadedScene& loaded : scenes) {
    const std::unique_ptr<world::Renderer> renderer =
        openRenderer(loaded.scene, options.egl_device, "ugvmav bench render", true);
    device = renderer->device().describe();
    nlohmann::json cameras = nlohmann::json::object();
    const world::RobotSpec* mav = nullptr;
    const world::RobotSpec* ugv = nullptr;
    for (const world::RobotSpec& robot : loaded.scene.robots) {
      if (robot.type == world::RobotType::Mav && mav == nullptr) mav = &robot;
      if (robot.type == world::RobotType::Ugv && ugv == nullptr) ugv = &robot;
    }
    std::vector<std::pair<const world::RobotSpec*, sensors::CameraKind>> runs;
    if (mav != nullptr) {
      runs.emplace_back(mav, sensors::CameraKind::Front);
      if (loaded.scene.name != "boxes_200") runs.emplace_back(mav, sensors::CameraKind::Down);
    }
    if (ugv != nullptr && loaded.scene.name != "boxes_200")
      runs.emplace_back(ugv, sensors::CameraKind::Kinect);
    for (const auto& [robot, kind] : runs) {
      const Measured measured = measure(*renderer, loaded, *robot, kind, options.seconds);
      const std::string key = robot->name + ":" + sensors::toString(kind);
      cameras[key] = {
          {"fps", measured.fps}, {"width", measured.width}, {"height", measured.height}};
      if (!options.json) {
        std::cout << fmt::format("{:<22} {:<14} {:>4}x{:<4} {:8.1f} FPS\n", loaded.scene.name, key,
                                 measured.width, measured.height, measured.fps);
      }
      if (kind == sensors::CameraKind::Front && loaded.scene.name == "boxes_200")
        baseline = measured.fps;
      if (kind == sensors::CameraKind::Front && loaded.scene.name == "office_1")
        office = measured.fps;
    }
    out[loaded.scene.name] = cameras;
  }
  out["device"] = device;
  if (baseline > 0.0 && office > 0.0) out["office_1_front_vs_boxes_200"] = office / baseline;
  if (options.json) {
    std::cout << out.dump(2) << "\n";
  } else {
    std::cout << "device: " << device << "\n";
    if (baseline > 0.0 && office > 0.0) {
      std::cout << fmt::format(
          "office_1 front camera / 200-box baseline: {:.2f} (goal: >= 200 FPS at 640x480 on "
          "llvmpipe, >= 2000 on a GPU)\n",
          office / baseline);
    }
  }
  return kExitOk;
}

}  // namespace ugvmav::tools
