#include "sensors/marker_tracker.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

#include "sensors/frames.hpp"
#include "sensors/mounts.hpp"

namespace ugvmav::sensors {

const world::KeyTable<MarkerParams>& markerKeys() {
  using K = world::KeyMaker<MarkerParams>;
  using world::Range;
  static const world::KeyTable<MarkerParams> keys = {
      K::choice(
          "model", {"geometric", "vision"},
          "geometric: the model below; vision: the Kinect frame rendered (EGL) and read by "
          "OpenCV's ArUco detector, its pose by solvePnP (slow: a frame per MAV in range)",
          [](auto& s) -> auto& { return s.model; }),
      K::number(
          "marker_size", Range::open(0, 2), "m",
          "side of the square marker on the MAV's underside, facing down",
          [](auto& s) -> auto& { return s.marker_size; }),
      K::angle(
          "fov_horizontal_deg", Range::open(0, 180), "deg", "camera field of view",
          [](auto& s) -> auto& { return s.fov_horizontal; }),
      K::angle(
          "fov_vertical_deg", Range::open(0, 180), "deg", "camera field of view",
          [](auto& s) -> auto& { return s.fov_vertical; }),
      K::number(
          "camera_height", Range::above(0), "m", "above the floor",
          [](auto& s) -> auto& { return s.camera_height; }),
      K::angle(
          "tilt_deg", Range::closed(-90, 90), "deg", "optical axis above the horizontal",
          [](auto& s) -> auto& { return s.tilt; }),
      K::number(
          "range_min", Range::atLeast(0), "m", "camera to marker centre",
          [](auto& s) -> auto& { return s.range_min; }),
      K::number(
          "range_max", Range::above(0), "m", "camera to marker centre; above range_min",
          [](auto& s) -> auto& { return s.range_max; }),
      K::angle(
          "normal_limit_deg", Range::openClosed(0, 90), "deg",
          "largest angle between the viewing ray and the marker's normal",
          [](auto& s) -> auto& { return s.normal_limit; }),
      K::number(
          "rate", Range::openClosed(0, 1000), "Hz", "detections per second",
          [](auto& s) -> auto& { return s.rate; }),
      K::flag(
          "noise.enabled", "false: exact poses, every marker in view detected",
          [](auto& s) -> auto& { return s.noise_enabled; }),
      K::number(
          "noise.position_stddev", Range::atLeast(0), "m", "sigma of each position axis",
          [](auto& s) -> auto& { return s.position_stddev; }),
      K::number(
          "noise.position_stddev_per_m", Range::atLeast(0), "m/m", "added to it per m of distance",
          [](auto& s) -> auto& { return s.position_stddev_per_m; }),
      K::number(
          "noise.position_stddev_per_m2", Range::atLeast(0), "1/m",
          "added to it times the squared distance (a PnP pose's depth error grows with d²)",
          [](auto& s) -> auto& { return s.position_stddev_per_m2; }),
      K::angle(
          "noise.angle_stddev_deg", Range::atLeast(0), "deg", "rotation noise",
          [](auto& s) -> auto& { return s.angle_stddev; }),
      K::angle(
          "noise.angle_stddev_per_m_deg", Range::atLeast(0), "deg/m",
          "added to it per m of distance", [](auto& s) -> auto& { return s.angle_stddev_per_m; }),
      K::number(
          "noise.probability_loss_per_m", Range::atLeast(0), "1/m",
          "detection probability 1 - loss_per_m (d - range_min) - loss_angle "
          "(angle / normal_limit)^2, clamped to [0, 1]",
          [](auto& s) -> auto& { return s.probability_loss_per_m; }),
      K::number(
          "noise.probability_loss_angle", Range::atLeast(0), "", "see probability_loss_per_m",
          [](auto& s) -> auto& { return s.probability_loss_angle; }),
  };
  return keys;
}

void MarkerParams::validate(const std::string& where) const {
  world::checkKeyRanges(markerKeys(), *this, where);
  if (!(range_max > range_min))
    throw std::invalid_argument(fmt::format("{}.range_max: out of range ({:g})", where, range_max));
}

MarkerTracker::MarkerTracker(const MarkerParams& params) : params_(params) { params_.validate(); }

Eigen::Isometry3d MarkerTracker::cameraPose(const Eigen::Vector2d& ugv,
                                            const Eigen::Vector3d& target) const {
  const double pan = std::atan2(target.y() - ugv.y(), target.x() - ugv.x());
  const Eigen::Vector3d z(std::cos(params_.tilt) * std::cos(pan),
                          std::cos(params_.tilt) * std::sin(pan), std::sin(params_.tilt));
  const Eigen::Vector3d x(std::sin(pan), -std::cos(pan), 0.0);  // right of the viewing direction
  const Eigen::Vector3d y = z.cross(x);                         // down in the image
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear().col(0) = x;
  pose.linear().col(1) = y;
  pose.linear().col(2) = z;
  pose.translation() = Eigen::Vector3d(ugv.x(), ugv.y(), params_.camera_height);
  return pose;
}

MarkerDetection MarkerTracker::geometry(const Eigen::Vector2d& ugv,
                                        const Eigen::Vector3d& marker_center, double mav_yaw,
                                        std::vector<world::Ray>* corner_rays) const {
  MarkerDetection detection;
  const Eigen::Isometry3d X_WC = cameraPose(ugv, marker_center);
  detection.camera_pose = X_WC;
  // Marker frame (mounts.hpp): z along its normal (down), x along the MAV's forward axis.
  const Eigen::Matrix3d R_WM = markerPose(planarPose(0.0, 0.0, 0.0, mav_yaw)).linear();
  const Eigen::Vector3d camera = X_WC.translation();
  const Eigen::Vector3d to_camera = camera - marker_center;
  detection.distance = to_camera.norm();
  detection.normal_angle =
      std::acos(std::clamp(R_WM.col(2).dot(to_camera) / detection.distance, -1.0, 1.0));
  detection.position = X_WC.inverse() * marker_center;
  detection.orientation = Eigen::Quaterniond(X_WC.rotation().transpose() * R_WM);
  if (corner_rays != nullptr) corner_rays->clear();
  if (detection.distance < params_.range_min || detection.distance > params_.range_max)
    return detection;
  if (detection.normal_angle >= params_.normal_limit) return detection;
  // All four corners in the field of view.
  const double half = 0.5 * params_.marker_size;
  for (const double sx : {-half, half}) {
    for (const double sy : {-half, half}) {
      const Eigen::Vector3d corner = marker_center + R_WM.col(0) * sx + R_WM.col(1) * sy;
      const Eigen::Vector3d in_camera = X_WC.inverse() * corner;
      if (in_camera.z() <= 0.0) return detection;
      if (std::abs(std::atan2(in_camera.x(), in_camera.z())) > 0.5 * params_.fov_horizontal)
        return detection;
      if (std::abs(std::atan2(in_camera.y(), in_camera.z())) > 0.5 * params_.fov_vertical)
        return detection;
      if (corner_rays != nullptr) {
        world::Ray ray;
        ray.origin = camera.cast<float>();
        const Eigen::Vector3d offset = corner - camera;
        ray.direction = offset.normalized().cast<float>();
        ray.range_max = static_cast<float>(offset.norm() - 1e-3);  // stop just short of it
        corner_rays->push_back(ray);
      }
    }
  }
  detection.visible = true;  // as far as geometry goes; the caller checks the line of sight
  return detection;
}

MarkerDetection MarkerTracker::observe(const world::RayCaster& caster, const Eigen::Vector2d& ugv,
                                       int ugv_body, const Eigen::Vector3d& marker_center,
                                       double mav_yaw, int marker_id) const {
  std::vector<world::Ray> rays;
  MarkerDetection detection = geometry(ugv, marker_center, mav_yaw, &rays);
  detection.id = marker_id;
  if (!detection.visible) return detection;
  detection.visible = false;
  // Each corner with a clear line of sight.
  std::vector<world::RayHit> hits;
  caster.cast(rays, hits, ugv_body);
  for (const world::RayHit& hit : hits) {
    if (hit.kind != world::HitKind::Miss) return detection;
  }
  detection.visible = true;
  detection.detected = true;
  detection.probability = 1.0;
  return detection;
}

MarkerDetection MarkerTracker::measure(const world::RayCaster& caster, const Eigen::Vector2d& ugv,
                                       int ugv_body, const Eigen::Vector3d& marker_center,
                                       double mav_yaw, int marker_id, world::Rng& rng) const {
  MarkerDetection detection = observe(caster, ugv, ugv_body, marker_center, mav_yaw, marker_id);
  if (!detection.visible || !params_.noise_enabled) return detection;
  const double ratio = detection.normal_angle / params_.normal_limit;
  detection.probability = std::clamp(
      1.0 - params_.probability_loss_per_m * std::max(0.0, detection.distance - params_.range_min) -
          params_.probability_loss_angle * ratio * ratio,
      0.0, 1.0);
  detection.detected = rng.bernoulli(detection.probability);
  const double position_sigma =
      params_.position_stddev + params_.position_stddev_per_m * detection.distance +
      params_.position_stddev_per_m2 * detection.distance * detection.distance;
  const double angle_sigma = params_.angle_stddev + params_.angle_stddev_per_m * detection.distance;
  for (int axis = 0; axis < 3; ++axis)
    detection.position[axis] += rng.gaussian(0.0, position_sigma);
  const Eigen::Vector3d rotation_vector(rng.gaussian(0.0, angle_sigma),
                                        rng.gaussian(0.0, angle_sigma),
                                        rng.gaussian(0.0, angle_sigma));
  if (rotation_vector.norm() > 0.0) {
    detection.orientation =
        (detection.orientation *
         Eigen::AngleAxisd(rotation_vector.norm(), rotation_vector.normalized()))
            .normalized();
  }
  return detection;
}

}  // namespace ugvmav::sensors
