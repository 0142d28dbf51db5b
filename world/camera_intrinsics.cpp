#include "world/camera_intrinsics.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

namespace ugvmav::world {

CameraIntrinsics CameraIntrinsics::fromHorizontalFov(int width, int height, double fov_horizontal) {
  CameraIntrinsics intrinsics;
  intrinsics.width = width;
  intrinsics.height = height;
  intrinsics.fx = 0.5 * width / std::tan(0.5 * fov_horizontal);
  intrinsics.fy = intrinsics.fx;
  intrinsics.cx = 0.5 * (width - 1);
  intrinsics.cy = 0.5 * (height - 1);
  return intrinsics;
}

double CameraIntrinsics::fovHorizontal() const { return 2.0 * std::atan(0.5 * width / fx); }
double CameraIntrinsics::fovVertical() const { return 2.0 * std::atan(0.5 * height / fy); }

void CameraIntrinsics::validate(const std::string& where) const {
  auto fail = [&](const char* key, double value) {
    throw std::invalid_argument(where + "." + key + ": out of range (" +
                                fmt::format("{:g}", value) + ")");
  };
  if (!(width >= 1 && width <= 8192)) fail("width", width);
  if (!(height >= 1 && height <= 8192)) fail("height", height);
  if (!(fx > 0.0 && std::isfinite(fx))) fail("fx", fx);
  if (!(fy > 0.0 && std::isfinite(fy))) fail("fy", fy);
  if (!std::isfinite(cx)) fail("cx", cx);
  if (!std::isfinite(cy)) fail("cy", cy);
  if (!(near_plane > 0.0)) fail("near_plane", near_plane);
  if (!(far_plane > near_plane && std::isfinite(far_plane))) fail("far_plane", far_plane);
}

}  // namespace ugvmav::world
