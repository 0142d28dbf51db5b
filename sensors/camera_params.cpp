#include "sensors/camera_params.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

#include "sensors/depth.hpp"
#include "world/scene.hpp"

namespace ugvmav::sensors {

std::string toString(CameraKind kind) {
  switch (kind) {
    case CameraKind::Front:
      return "front";
    case CameraKind::Down:
      return "down";
    case CameraKind::Kinect:
      return "kinect";
  }
  return "?";
}

std::optional<CameraKind> parseCameraKind(const std::string& name) {
  for (const CameraKind kind : {CameraKind::Front, CameraKind::Down, CameraKind::Kinect})
    if (toString(kind) == name) return kind;
  return std::nullopt;
}

world::CameraIntrinsics CameraParams::intrinsics() const {
  world::CameraIntrinsics intrinsics =
      world::CameraIntrinsics::fromHorizontalFov(width, height, fov_horizontal);
  if (fx > 0.0) intrinsics.fx = fx;
  if (fy > 0.0) intrinsics.fy = fy;
  if (cx != 0.0) intrinsics.cx = cx;
  if (cy != 0.0) intrinsics.cy = cy;
  intrinsics.far_plane = far_plane;
  return intrinsics;
}

void CameraParams::validate(const std::string& where) const {
  auto fail = [&](const char* key, double value) {
    throw std::invalid_argument(where + "." + key + ": out of range (" +
                                fmt::format("{:g}", value) + ")");
  };
  if (!(width >= 1 && width <= 8192)) fail("width", width);
  if (!(height >= 1 && height <= 8192)) fail("height", height);
  if (!(fov_horizontal > 0.0 && fov_horizontal < M_PI))
    fail("fov_horizontal_deg", fov_horizontal * 180.0 / M_PI);
  if (!(fx >= 0.0 && std::isfinite(fx))) fail("fx", fx);
  if (!(fy >= 0.0 && std::isfinite(fy))) fail("fy", fy);
  if ((fx > 0.0) != (fy > 0.0))
    throw std::invalid_argument(where + ".fx: give fx and fy together (fx " +
                                fmt::format("{:g}", fx) + ", fy " + fmt::format("{:g}", fy) + ")");
  if (!(std::isfinite(cx) && cx >= 0.0 && cx <= width)) fail("cx", cx);
  if (!(std::isfinite(cy) && cy >= 0.0 && cy <= height)) fail("cy", cy);
  if (!(rate > 0.0 && rate <= 1000.0)) fail("rate", rate);
  if (!(far_plane > 0.1 && std::isfinite(far_plane))) fail("far_plane", far_plane);
  if (!(pixel_stddev >= 0.0 && pixel_stddev <= 255.0)) fail("noise.pixel_stddev", pixel_stddev);
  if (!(motion_blur_samples >= 0 && motion_blur_samples <= 64))
    fail("noise.motion_blur_samples", motion_blur_samples);
  if (!(exposure > 0.0 && exposure <= 1.0)) fail("noise.exposure", exposure);
}

CameraParams defaultCameraParams(CameraKind kind) {
  CameraParams params;
  switch (kind) {
    case CameraKind::Front:
      break;
    case CameraKind::Down:
      params.width = 320;
      params.height = 240;
      params.fov_horizontal = 64.0 * M_PI / 180.0;
      break;
    case CameraKind::Kinect:
      params.fov_horizontal = 62.0 * M_PI / 180.0;
      break;
  }
  return params;
}

Eigen::Isometry3d cameraOpticalPose(CameraKind kind, const Eigen::Isometry3d& X_WB,
                                    const MarkerParams& marker) {
  switch (kind) {
    case CameraKind::Front: {
      Eigen::Matrix3d body_to_optical;
      // Optical z = body x, optical x = -body y (right), optical y = -body z (down).
      body_to_optical.col(0) = -Eigen::Vector3d::UnitY();
      body_to_optical.col(1) = -Eigen::Vector3d::UnitZ();
      body_to_optical.col(2) = Eigen::Vector3d::UnitX();
      Eigen::Isometry3d pose = X_WB * Eigen::Translation3d(kFrontCameraForward, 0.0, 0.0);
      pose.linear() = X_WB.linear() * body_to_optical;
      return pose;
    }
    case CameraKind::Down: {
      Eigen::Isometry3d pose =
          X_WB *
          Eigen::Translation3d(0.0, 0.0, -0.5 * world::defaultBodyHeight(world::RobotType::Mav));
      pose.linear() = X_WB.linear() * DepthSensor::bodyToOptical();
      return pose;
    }
    case CameraKind::Kinect: {
      const Eigen::Vector2d at = X_WB.translation().head<2>();
      const Eigen::Vector3d heading = X_WB.linear().col(0);
      const MarkerTracker tracker(marker);
      return tracker.cameraPose(
          at, Eigen::Vector3d(at.x() + heading.x(), at.y() + heading.y(), marker.camera_height));
    }
  }
  return X_WB;
}

}  // namespace ugvmav::sensors
