#include "tools/cli/video_writer.hpp"

#include <dlfcn.h>

#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

namespace ugvmav::tools {
namespace {

using OpenFunction = void* (*)(const char*, double, int, int);
using WriteFunction = int (*)(void*, const unsigned char*);
using CloseFunction = void (*)(void*);

struct Plugin {
  OpenFunction open = nullptr;
  WriteFunction write = nullptr;
  CloseFunction close = nullptr;
  std::string error;  // why it could not be loaded; empty when loaded
};

// The plugin's candidates: beside the running executable, then where the build put it.
std::string loadFrom(const std::filesystem::path& path, Plugin& plugin) {
  void* library = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (library == nullptr) {
    const char* reason = dlerror();
    return reason != nullptr ? reason : "dlopen failed";
  }
  plugin.open = reinterpret_cast<OpenFunction>(dlsym(library, "ugvmav_video_open"));
  plugin.write = reinterpret_cast<WriteFunction>(dlsym(library, "ugvmav_video_write"));
  plugin.close = reinterpret_cast<CloseFunction>(dlsym(library, "ugvmav_video_close"));
  if (plugin.open == nullptr || plugin.write == nullptr || plugin.close == nullptr) {
    return path.string() + ": not ugvmav's video plugin (functions missing)";
  }
  return {};
}

const Plugin& plugin() {
  static Plugin loaded;
  static std::once_flag once;
  std::call_once(once, [] {
    const std::string name = "libugvmav_video.so";
    std::error_code error;
    const std::filesystem::path executable = std::filesystem::read_symlink("/proc/self/exe", error);
    std::vector<std::filesystem::path> candidates;
    if (!error) candidates.push_back(executable.parent_path() / name);
#ifdef UGVMAV_VIDEO_PLUGIN
    candidates.push_back(UGVMAV_VIDEO_PLUGIN);
#endif
    std::string reasons;
    for (const std::filesystem::path& candidate : candidates) {
      if (!std::filesystem::exists(candidate, error)) {
        reasons += (reasons.empty() ? "" : "; ") + candidate.string() + " not found";
        continue;
      }
      const std::string reason = loadFrom(candidate, loaded);
      if (reason.empty()) {
        loaded.error.clear();
        return;
      }
      reasons += (reasons.empty() ? "" : "; ") + reason;
    }
    loaded.error = "cannot write videos: the video plugin " + name + " did not load (" +
                   (reasons.empty() ? std::string("no place to look") : reasons) + ")";
  });
  return loaded;
}

}  // namespace

void VideoWriter::requirePlugin() {
  if (!plugin().error.empty()) throw std::runtime_error(plugin().error);
}

VideoWriter::VideoWriter(const std::filesystem::path& file, double frames_per_second, int width,
                         int height)
    : width_(width), height_(height) {
  requirePlugin();
  handle_ = plugin().open(file.c_str(), frames_per_second, width, height);
  if (handle_ == nullptr) throw std::runtime_error("cannot write the video " + file.string());
}

VideoWriter::~VideoWriter() { close(); }

void VideoWriter::write(const std::uint8_t* blue_green_red) {
  if (handle_ == nullptr || plugin().write(handle_, blue_green_red) != 0) {
    throw std::runtime_error("writing a video frame failed");
  }
}

void VideoWriter::close() {
  if (handle_ == nullptr) return;
  plugin().close(handle_);
  handle_ = nullptr;
}

}  // namespace ugvmav::tools
