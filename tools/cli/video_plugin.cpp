// The video plugin (libugvmav_video.so): OpenCV's MJPG AVI writer behind a C interface, loaded by
// tools/cli/video_writer.cpp with dlopen. The only file that includes OpenCV's video I/O.
#include <exception>
#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>
#include <string>

namespace {

struct Video {
  cv::VideoWriter writer;
  int width = 0;
  int height = 0;
};

}  // namespace

extern "C" {

// Opens an MJPG AVI file for width x height frames at `frames_per_second` (Hz); null on failure.
__attribute__((visibility("default"))) void* ugvmav_video_open(const char* path,
                                                               double frames_per_second, int width,
                                                               int height) {
  try {
    auto* video = new Video;
    video->width = width;
    video->height = height;
    if (!video->writer.open(path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), frames_per_second,
                            cv::Size(width, height))) {
      delete video;
      return nullptr;
    }
    return video;
  } catch (const std::exception&) {
    return nullptr;
  }
}

// Appends a frame of width x height blue-green-red pixels; 0 on success.
__attribute__((visibility("default"))) int ugvmav_video_write(void* handle,
                                                              const unsigned char* pixels) {
  try {
    auto* video = static_cast<Video*>(handle);
    const cv::Mat frame(video->height, video->width, CV_8UC3, const_cast<unsigned char*>(pixels));
    video->writer.write(frame);
    return 0;
  } catch (const std::exception&) {
    return 1;
  }
}

// Finishes the file and frees the writer.
__attribute__((visibility("default"))) void ugvmav_video_close(void* handle) {
  auto* video = static_cast<Video*>(handle);
  try {
    video->writer.release();
  } catch (const std::exception&) {
  }
  delete video;
}
}
