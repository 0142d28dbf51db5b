// `ugvmav render`: camera frames of one robot's camera, rendered offscreen (EGL), as PNG images
// with their camera_info (tools/cli/camera_output.hpp).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "tools/cli/command.hpp"

namespace ugvmav::tools {

/// Options of `ugvmav render`.
struct RenderOptions {
  std::string scene_file;
  std::string robot;
  std::string
      camera;        ///< front, down (MAV) or kinect (UGV); "" = front for a MAV, kinect for a UGV
  std::string pose;  ///< "x,y,yaw_deg[,z]" of the robot body, or "" (its scene start)
  std::string out;
  int frames = 1;
  std::optional<double> rate;  ///< Hz between frame stamps (default: the camera's rate)
  std::string noise = "on";
  std::optional<unsigned long long> seed;
  std::vector<std::string> set;  ///< key=value scene overrides
  int egl_device = -1;           ///< -1: UGVMAV_EGL_DEVICE, else automatic
  bool quiet = false;
};

/// Renders the frames into options.out; returns the exit code. Throws InputError / SceneError for
/// bad input (before anything is written), world::RenderError when nothing can render.
int runRender(const RenderOptions& options);

/// Adds `ugvmav render` with its options to `app` and to `commands`.
void registerRender(CLI::App& app, Commands& commands);

}  // namespace ugvmav::tools
