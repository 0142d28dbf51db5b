// Motion-JPEG AVI videos (a run's snapshots, camera frames) written frame by frame with OpenCV's
// built-in MJPG writer. OpenCV's video I/O, which loads ~240 shared libraries, lives in a plugin
// (libugvmav_video.so beside the ugvmav executable) that is loaded only when a video is written,
// so that every other command starts without it.
#pragma once

#include <cstdint>
#include <filesystem>

namespace ugvmav::tools {

/// One MJPG AVI file being written. Throws std::runtime_error when the plugin cannot be loaded
/// or the file cannot be written.
class VideoWriter {
 public:
  /// Opens `file` for frames of width x height pixels shown at `frames_per_second` (Hz).
  VideoWriter(const std::filesystem::path& file, double frames_per_second, int width, int height);
  ~VideoWriter();
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  /// Appends a frame: width x height pixels, rows from the top, 3 bytes each (blue, green, red).
  void write(const std::uint8_t* blue_green_red);
  /// Finishes the file (the destructor does it too).
  void close();

  int width() const { return width_; }
  int height() const { return height_; }

  /// Loads the plugin now (once per process), so that a command that will write a video fails
  /// before it starts; throws std::runtime_error naming the plugin and the loader's reason.
  static void requirePlugin();

 private:
  void* handle_ = nullptr;
  int width_ = 0;
  int height_ = 0;
};

}  // namespace ugvmav::tools
