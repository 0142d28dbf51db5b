// Camera frames on disk, shared by `ugvmav render` and `ugvmav run --record-camera`: per frame N
// rgb_NNNN.png (8-bit RGB), depth_NNNN.png (16-bit, mm, 0 = no hit) and camera_info_NNNN.json
// (intrinsics as ROS camera_info has them, pose T_W_C, sim time).
#pragma once

#include <Eigen/Geometry>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "sensors/camera.hpp"
#include "sensors/sensor_config.hpp"
#include "world/renderer.hpp"
#include "world/scene.hpp"

namespace ugvmav::tools {

/// What camera_info_NNNN.json says besides the intrinsics.
struct CameraFrameInfo {
  int index = 0;
  double stamp = 0.0;  ///< s of simulation time
  std::string robot;
  sensors::CameraKind camera = sensors::CameraKind::Front;
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();  ///< optical frame in the world
  std::string device;                                      ///< the renderer's device line
};

/// The camera_info document of a frame.
nlohmann::json cameraInfoJson(const world::CameraIntrinsics& intrinsics,
                              const CameraFrameInfo& info);

/// Writes the three files of one frame into `directory` (each atomically); returns the RGB file.
std::filesystem::path writeCameraFrame(const std::filesystem::path& directory,
                                       const world::RenderedFrame& frame,
                                       const world::CameraIntrinsics& intrinsics,
                                       const CameraFrameInfo& info);

/// Writes camera frames (writeCameraFrame) and optionally an MJPG video of them on a thread of its
/// own, in the order given: encoding a frame's PNGs costs several times its rendering. The files
/// do not depend on the thread's timing.
class CameraFrameWriter {
 public:
  /// Frames go into `directory` (made if missing); with `video_file` non-empty also into that AVI
  /// at `video_rate` Hz (written as .NAME.partial.EXT beside it, renamed when finished).
  CameraFrameWriter(std::filesystem::path directory, std::filesystem::path video_file = {},
                    double video_rate = 10.0);
  /// Writes what is queued; a video not finished by finish() is removed (an error elsewhere ended
  /// the stream), and an error then is dropped: call finish() to see it.
  ~CameraFrameWriter();
  CameraFrameWriter(const CameraFrameWriter&) = delete;
  CameraFrameWriter& operator=(const CameraFrameWriter&) = delete;
  /// Queues a copy of the frame (waits while a few frames are queued); rethrows an error of an
  /// earlier write.
  void write(const world::RenderedFrame& frame, const world::CameraIntrinsics& intrinsics,
             const CameraFrameInfo& info);
  /// Writes what is queued, closes the video and renames it into place; rethrows the first
  /// error of any write.
  void finish();

 private:
  struct State;
  std::unique_ptr<State> state_;
};

/// The EGL device chosen by --egl-device (when given, >= -1) or else by UGVMAV_EGL_DEVICE; bad
/// values are InputErrors naming the option or the variable.
world::RendererOptions rendererOptions(int egl_device_option);

/// Opens the renderer; an EGL device that does not exist is an InputError naming --egl-device or
/// UGVMAV_EGL_DEVICE, a machine where nothing renders a world::RenderError (exit 1). Logs the
/// device on stderr unless quiet.
std::unique_ptr<world::Renderer> openRenderer(const world::Scene& scene, int egl_device_option,
                                              const std::string& command, bool quiet = false);

}  // namespace ugvmav::tools
