#include "tools/cli/camera_output.hpp"

#include <fmt/format.h>

#include <condition_variable>
#include <cstdlib>
#include <deque>
#include <exception>
#include <iostream>
#include <mutex>
#include <thread>

#include "tools/cli/cli_common.hpp"
#include "tools/cli/video_writer.hpp"
#include "world/atomic_file.hpp"
#include "world/image_io.hpp"

namespace ugvmav::tools {
namespace {

// Fast compression (a run may write ten frames a second): Huffman coding only, which on noisy
// camera images is also the smallest of zlib's fast settings.
std::string encodeFramePng(int width, int height, int channels, int bits, const void* data) {
  world::ImageView view;
  view.width = width;
  view.height = height;
  view.channels = channels;
  view.bits = bits;
  view.data = data;
  view.row_bytes = static_cast<std::size_t>(width) * channels * bits / 8;
  return world::encodePng(view, world::PngCompression::HuffmanOnly);
}

// The frame's pixels blue-green-red, as the video writer takes them.
std::vector<std::uint8_t> blueGreenRed(const world::RenderedFrame& frame) {
  std::vector<std::uint8_t> pixels(frame.rgb.size());
  for (std::size_t i = 0; i + 2 < pixels.size(); i += 3) {
    pixels[i] = frame.rgb[i + 2];
    pixels[i + 1] = frame.rgb[i + 1];
    pixels[i + 2] = frame.rgb[i];
  }
  return pixels;
}

}  // namespace

nlohmann::json cameraInfoJson(const world::CameraIntrinsics& k, const CameraFrameInfo& info) {
  const Eigen::Matrix4d T = info.X_WC.matrix();
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) rows.push_back({T(r, 0), T(r, 1), T(r, 2), T(r, 3)});
  const Eigen::Quaterniond q(info.X_WC.linear());
  return {{"frame", info.index},
          {"stamp_s", info.stamp},
          {"robot", info.robot},
          {"camera", sensors::toString(info.camera)},
          {"width", k.width},
          {"height", k.height},
          {"fx", k.fx},
          {"fy", k.fy},
          {"cx", k.cx},
          {"cy", k.cy},
          {"K", {k.fx, 0.0, k.cx, 0.0, k.fy, k.cy, 0.0, 0.0, 1.0}},
          {"P", {k.fx, 0.0, k.cx, 0.0, 0.0, k.fy, k.cy, 0.0, 0.0, 0.0, 1.0, 0.0}},
          {"distortion_model", "plumb_bob"},
          {"D", {0.0, 0.0, 0.0, 0.0, 0.0}},
          {"convention",
           "OpenCV/ROS: pixel centres at integer coordinates; optical frame z "
           "forward, x right, y down"},
          {"T_W_C", rows},
          {"position",
           {info.X_WC.translation().x(), info.X_WC.translation().y(), info.X_WC.translation().z()}},
          {"quaternion_xyzw", {q.x(), q.y(), q.z(), q.w()}},
          {"depth_unit", "mm along the optical axis, 0 = no hit"},
          {"near_plane_m", k.near_plane},
          {"far_plane_m", k.far_plane},
          {"device", info.device}};
}

std::filesystem::path writeCameraFrame(const std::filesystem::path& directory,
                                       const world::RenderedFrame& frame,
                                       const world::CameraIntrinsics& intrinsics,
                                       const CameraFrameInfo& info) {
  const std::string number = fmt::format("{:04d}", info.index);
  const std::vector<std::uint16_t> millimetres = frame.depthMillimetres();
  const std::filesystem::path rgb_file = directory / ("rgb_" + number + ".png");
  world::writeFileAtomically(rgb_file,
                             encodeFramePng(frame.width, frame.height, 3, 8, frame.rgb.data()),
                             world::Durability::Unsynced);
  world::writeFileAtomically(directory / ("depth_" + number + ".png"),
                             encodeFramePng(frame.width, frame.height, 1, 16, millimetres.data()),
                             world::Durability::Unsynced);
  world::writeFileAtomically(directory / ("camera_info_" + number + ".json"),
                             cameraInfoJson(intrinsics, info).dump(2) + "\n",
                             world::Durability::Unsynced);
  return rgb_file;
}

struct CameraFrameWriter::State {
  struct Job {
    world::RenderedFrame frame;
    world::CameraIntrinsics intrinsics;
    CameraFrameInfo info;
  };
  std::filesystem::path directory, video_file, video_partial;
  double video_rate = 10.0;
  std::unique_ptr<VideoWriter> video;
  std::mutex mutex;
  std::condition_variable changed;
  std::deque<Job> queue;
  bool closing = false;
  bool abandoned = false;  // finished by the destructor, not by finish()
  std::exception_ptr error;
  std::thread worker;

  void run() {
    for (;;) {
      Job job;
      {
        std::unique_lock<std::mutex> lock(mutex);
        changed.wait(lock, [&] { return closing || !queue.empty(); });
        if (queue.empty()) return;
        job = std::move(queue.front());
      }
      try {
        if (!error) writeOne(job);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex);
        error = std::current_exception();
      }
      {
        std::lock_guard<std::mutex> lock(mutex);
        queue.pop_front();
      }
      changed.notify_all();
    }
  }

  void writeOne(Job& job) {
    writeCameraFrame(directory, job.frame, job.intrinsics, job.info);
    if (video_file.empty()) return;
    if (!video) {
      video = std::make_unique<VideoWriter>(video_partial, video_rate, job.frame.width,
                                            job.frame.height);
    }
    if (job.frame.width != video->width() || job.frame.height != video->height()) {
      throw std::runtime_error("camera frames of different sizes in one video");
    }
    video->write(blueGreenRed(job.frame).data());
  }
};

CameraFrameWriter::CameraFrameWriter(std::filesystem::path directory,
                                     std::filesystem::path video_file, double video_rate)
    : state_(std::make_unique<State>()) {
  state_->directory = std::move(directory);
  state_->video_file = std::move(video_file);
  state_->video_rate = video_rate;
  if (!state_->video_file.empty()) {
    // OpenCV picks the container by the extension: keep it last.
    state_->video_partial =
        state_->video_file.parent_path() / ("." + state_->video_file.stem().string() + ".partial" +
                                            state_->video_file.extension().string());
  }
  if (!state_->video_file.empty()) VideoWriter::requirePlugin();
  std::filesystem::create_directories(state_->directory);
  state_->worker = std::thread([state = state_.get()] { state->run(); });
}

CameraFrameWriter::~CameraFrameWriter() {
  // Not finished explicitly (an error elsewhere ends the run): write what is queued, but leave no
  // video behind that would pass for complete.
  try {
    state_->abandoned = true;
    finish();
  } catch (...) {
  }
}

void CameraFrameWriter::write(const world::RenderedFrame& frame,
                              const world::CameraIntrinsics& intrinsics,
                              const CameraFrameInfo& info) {
  std::unique_lock<std::mutex> lock(state_->mutex);
  // A few frames in flight keep both cores busy without holding many frames in memory.
  state_->changed.wait(lock, [&] { return state_->queue.size() < 4 || state_->error; });
  if (state_->error) std::rethrow_exception(state_->error);
  state_->queue.push_back({frame, intrinsics, info});
  lock.unlock();
  state_->changed.notify_all();
}

void CameraFrameWriter::finish() {
  if (!state_->worker.joinable()) {
    if (state_->error) std::rethrow_exception(state_->error);
    return;
  }
  {
    std::lock_guard<std::mutex> lock(state_->mutex);
    state_->closing = true;
  }
  state_->changed.notify_all();
  state_->worker.join();
  if (state_->video) {
    state_->video->close();
    if (state_->error || state_->abandoned) {
      std::error_code ignored;
      std::filesystem::remove(state_->video_partial, ignored);
    } else {
      std::error_code ignored;
      std::filesystem::rename(state_->video_partial, state_->video_file, ignored);
      if (ignored) {
        state_->error = std::make_exception_ptr(
            std::runtime_error("cannot write the video " + state_->video_file.string()));
      }
    }
  }
  if (state_->error) std::rethrow_exception(state_->error);
}

world::RendererOptions rendererOptions(int egl_device_option) {
  world::RendererOptions options;
  if (egl_device_option < -1)
    throw InputError(
        fmt::format("--egl-device: must be a device index 0, 1, ... ({})", egl_device_option));
  if (egl_device_option >= 0) {
    options.egl_device = egl_device_option;
    return options;
  }
  try {
    options.egl_device = world::eglDeviceFromEnvironment();
  } catch (const std::invalid_argument& invalid) {
    throw InputError(invalid.what());
  }
  return options;
}

std::unique_ptr<world::Renderer> openRenderer(const world::Scene& scene, int egl_device_option,
                                              const std::string& command, bool quiet) {
  const world::RendererOptions options = rendererOptions(egl_device_option);
  std::unique_ptr<world::Renderer> renderer;
  try {
    renderer = std::make_unique<world::Renderer>(scene, options);
  } catch (const std::invalid_argument& invalid) {
    throw InputError((egl_device_option >= 0 ? "--egl-device: " : "UGVMAV_EGL_DEVICE: ") +
                     std::string(invalid.what()));
  }
  if (!quiet) std::cerr << command << ": rendering on " << renderer->device().describe() << "\n";
  return renderer;
}

}  // namespace ugvmav::tools
