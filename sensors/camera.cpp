#include "sensors/camera.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace ugvmav::sensors {
namespace {

// Standard normal values at the 65536 probabilities (i + 0.5) / 65536: pixel noise takes four
// 16-bit indices from each 64-bit draw (a normal quantised in probability; tails end at 4.3
// sigma, far below what 8-bit pixels resolve).
const std::vector<float>& normalTable() {
  static const std::vector<float> table = [] {
    std::vector<float> values(65536);
    for (std::size_t i = 0; i < values.size(); ++i)
      values[i] =
          static_cast<float>(world::normalQuantile((static_cast<double>(i) + 0.5) / 65536.0));
    return values;
  }();
  return table;
}

}  // namespace

Camera::Camera(CameraKind kind, const CameraParams& params)
    : kind_(kind), params_(params), intrinsics_(params.intrinsics()) {
  params_.validate(kind == CameraKind::Kinect ? "sensors.kinect"
                                              : "sensors.camera_" + toString(kind));
  intrinsics_.validate();
}

void Camera::capture(world::Renderer& renderer, const Eigen::Isometry3d& X_WC, int own_body,
                     world::Rng& rng, world::RenderedFrame& frame,
                     const Eigen::Isometry3d* exposure_start) const {
  const int samples = params_.motion_blur_samples;
  if (samples > 1 && exposure_start != nullptr) {
    // Average the colour of `samples` renders from the exposure's start to its end.
    std::vector<double> sum;
    world::RenderedFrame sample;
    const Eigen::Quaterniond from(exposure_start->linear()), to(X_WC.linear());
    for (int k = 0; k < samples; ++k) {
      const double t = static_cast<double>(k + 1) / samples;
      Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
      pose.linear() = from.slerp(t, to).toRotationMatrix();
      pose.translation() = (1.0 - t) * exposure_start->translation() + t * X_WC.translation();
      renderer.render(k + 1 == samples ? X_WC : pose, intrinsics_, sample, own_body);
      if (sum.empty()) sum.assign(sample.rgb.size(), 0.0);
      for (std::size_t i = 0; i < sample.rgb.size(); ++i) sum[i] += sample.rgb[i];
    }
    frame = std::move(sample);
    for (std::size_t i = 0; i < sum.size(); ++i)
      frame.rgb[i] = static_cast<std::uint8_t>(std::lround(sum[i] / samples));
  } else {
    renderer.render(X_WC, intrinsics_, frame, own_body);
  }
  if (params_.noise_enabled && params_.pixel_stddev > 0.0) {
    const std::vector<float>& normal = normalTable();
    const float stddev = static_cast<float>(params_.pixel_stddev);
    std::uint64_t bits = 0;
    for (std::size_t i = 0; i < frame.rgb.size(); ++i) {
      if (i % 4 == 0) bits = rng.next();
      const float noisy = frame.rgb[i] + stddev * normal[bits & 0xffff] + 0.5f;
      bits >>= 16;
      frame.rgb[i] = static_cast<std::uint8_t>(std::clamp(noisy, 0.0f, 255.0f));
    }
  }
}

std::vector<world::RenderRobot> ugvAndMav(const Eigen::Vector2d& ugv, const Eigen::Vector3d& mav,
                                          double mav_yaw, double marker_size, int marker_id) {
  world::RenderRobot ugv_robot, mav_robot;
  ugv_robot.body.position = ugv;
  ugv_robot.body.radius = world::defaultFootprintRadius(world::RobotType::Ugv);
  ugv_robot.body.z_max = world::defaultBodyHeight(world::RobotType::Ugv);
  mav_robot.type = world::RobotType::Mav;
  mav_robot.body.position = mav.head<2>();
  mav_robot.body.yaw = mav_yaw;
  mav_robot.body.radius = world::defaultFootprintRadius(world::RobotType::Mav);
  mav_robot.body.z_min = mav.z() - 0.5 * world::defaultBodyHeight(world::RobotType::Mav);
  mav_robot.body.z_max = mav.z() + 0.5 * world::defaultBodyHeight(world::RobotType::Mav);
  mav_robot.marker_size = marker_size;
  mav_robot.marker_id = marker_id;
  return {ugv_robot, mav_robot};
}

std::vector<world::RenderRobot> renderRobots(const world::Scene& scene, const SensorConfig& sensors,
                                             const std::vector<world::RobotBody>& bodies) {
  std::vector<world::RenderRobot> robots;
  int marker_id = 0;
  for (std::size_t i = 0; i < bodies.size() && i < scene.robots.size(); ++i) {
    const world::RobotSpec& spec = scene.robots[i];
    world::RenderRobot robot;
    robot.body = bodies[i];
    robot.type = spec.type;
    if (spec.type == world::RobotType::Mav) {
      const std::string& tracker = spec.partner.empty() ? spec.name : spec.partner;
      robot.marker_size = sensors.forRobot(tracker).marker.marker_size;
      robot.marker_id = marker_id++;
    }
    robots.push_back(robot);
  }
  return robots;
}

}  // namespace ugvmav::sensors
