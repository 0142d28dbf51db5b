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

const world::KeyTable<CameraParams>& cameraKeys() {
  using K = world::KeyMaker<CameraParams>;
  using world::Range;
  static const world::KeyTable<CameraParams> keys = {
      K::count(
          "width", Range::closed(1, 8192), "image width in pixels",
          [](auto& s) -> auto& { return s.width; }),
      K::count(
          "height", Range::closed(1, 8192), "image height in pixels",
          [](auto& s) -> auto& { return s.height; }),
      K::angle(
          "fov_horizontal_deg", Range::open(0, 180), "deg",
          "gives fx = fy = width / (2 tan(fov/2)) when fx, fy are 0",
          [](auto& s) -> auto& { return s.fov_horizontal; }),
      K::number(
          "fx", Range::atLeast(0), "px",
          "focal length; give fx and fy both or neither (0: from the field of view)",
          [](auto& s) -> auto& { return s.fx; }),
      K::number(
          "fy", Range::atLeast(0), "px", "focal length (0: from the field of view)",
          [](auto& s) -> auto& { return s.fy; }),
      K::number(
          "cx", Range::atLeast(0), "px",
          "principal point, at most width (0: the image centre, (width - 1) / 2)",
          [](auto& s) -> auto& { return s.cx; }),
      K::number(
          "cy", Range::atLeast(0), "px",
          "principal point, at most height (0: the image centre, (height - 1) / 2)",
          [](auto& s) -> auto& { return s.cy; }),
      K::number(
          "rate", Range::openClosed(0, 1000), "Hz", "frames per second of a recorded stream",
          [](auto& s) -> auto& { return s.rate; }),
      K::number(
          "far_plane", Range::above(0.1), "m", "nothing farther is drawn (depth 0)",
          [](auto& s) -> auto& { return s.far_plane; }),
      K::flag(
          "noise.enabled", "off also with sensors.noise: false or --noise off",
          [](auto& s) -> auto& { return s.noise_enabled; }),
      K::number(
          "noise.pixel_stddev", Range::closed(0, 255), "levels",
          "Gaussian noise on each 8-bit colour channel",
          [](auto& s) -> auto& { return s.pixel_stddev; }),
      K::count(
          "noise.motion_blur_samples", Range::closed(0, 64),
          "renders averaged over the exposure (0 or 1: no blur)",
          [](auto& s) -> auto& { return s.motion_blur_samples; }),
      K::number(
          "noise.exposure", Range::openClosed(0, 1), "s",
          "from the pose this long before the frame to the frame's",
          [](auto& s) -> auto& { return s.exposure; }),
  };
  return keys;
}

void CameraParams::validate(const std::string& where) const {
  world::checkKeyRanges(cameraKeys(), *this, where);
  if ((fx > 0.0) != (fy > 0.0))
    throw std::invalid_argument(where + ".fx: give fx and fy together (fx " +
                                fmt::format("{:g}", fx) + ", fy " + fmt::format("{:g}", fy) + ")");
  if (!(cx <= width))
    throw std::invalid_argument(fmt::format("{}.cx: out of range ({:g})", where, cx));
  if (!(cy <= height))
    throw std::invalid_argument(fmt::format("{}.cy: out of range ({:g})", where, cy));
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
