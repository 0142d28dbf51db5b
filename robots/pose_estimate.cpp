#include "robots/pose_estimate.hpp"
#include "world/numeric.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

namespace ugvmav::robots {

const world::KeyTable<DriftParams>& driftKeys() {
  using K = world::KeyMaker<DriftParams>;
  using world::Range;
  static const world::KeyTable<DriftParams> keys = {
      K::number("position_walk", Range::closedOpen(0, 1), "m/sqrt(m)",
                "horizontal position random walk per metre flown (vertical: a third of it)",
                [](auto& s) -> auto& { return s.position_walk; }),
      K::number("scale_walk", Range::closedOpen(0, 1), "1/sqrt(m)",
                "relative error of the distances it sees",
                [](auto& s) -> auto& { return s.scale_walk; }),
      K::angle("yaw_walk_deg", Range::closedOpen(0, 45), "deg/sqrt(m)", "heading random walk",
               [](auto& s) -> auto& { return s.yaw_walk; }),
      K::number("altimeter_stddev", Range::below(1), "m",
                "noise of the altimeter holding the estimate's height; negative: no altimeter",
                [](auto& s) -> auto& { return s.altimeter_stddev; }),
  };
  return keys;
}

void DriftParams::validate() const {
  world::checkKeyRanges(driftKeys(), *this, "robots.mav.drift");
}

MavPoseEstimate::MavPoseEstimate(const DriftParams& params, const Eigen::Isometry3d& start,
                                 world::Rng rng)
    : params_(params), rng_(rng), estimate_(start), last_true_(start) {
  params_.validate();
}

void MavPoseEstimate::update(const Eigen::Isometry3d& true_pose) {
  const Eigen::Isometry3d motion = last_true_.inverse() * true_pose;  // in the last body frame
  last_true_ = true_pose;
  if (!params_.enabled) {
    estimate_ = true_pose;
    return;
  }
  const double step = motion.translation().norm();
  if (step > 0.0) {
    const double root = std::sqrt(step);
    scale_error_ += rng_.gaussian(0.0, params_.scale_walk * root);
    yaw_error_ += rng_.gaussian(0.0, params_.yaw_walk * root);
    since_fix_ += step;
  }
  // The estimate moves by the motion it believes: scaled, and turned by its yaw error.
  Eigen::Isometry3d believed = motion;
  believed.translation() *= 1.0 + scale_error_;
  estimate_ = estimate_ * believed;
  if (step > 0.0) {
    const double root = std::sqrt(step);
    estimate_.translation() +=
        Eigen::Vector3d(rng_.gaussian(0.0, params_.position_walk * root),
                        rng_.gaussian(0.0, params_.position_walk * root),
                        rng_.gaussian(0.0, params_.position_walk * root / 3.0));
  }
  if (params_.altimeter_stddev >= 0.0)
    estimate_.translation().z() =
        true_pose.translation().z() + rng_.gaussian(0.0, params_.altimeter_stddev);
  // Roll and pitch come from the IMU and stay true; only the heading drifts.
  estimate_.linear() = Eigen::AngleAxisd(yaw_error_, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                       true_pose.linear();
}

void MavPoseEstimate::correct(const Eigen::Isometry3d& measured_pose) {
  const double measured_yaw =
      world::yawOf(measured_pose);
  const double true_yaw = world::yawOf(last_true_);
  yaw_error_ = std::remainder(measured_yaw - true_yaw, 2.0 * M_PI);
  // The fix gives the position and the heading; roll and pitch stay the IMU's, the height the
  // altimeter's when there is one.
  const double height = estimate_.translation().z();
  estimate_.translation() = measured_pose.translation();
  if (params_.altimeter_stddev >= 0.0) estimate_.translation().z() = height;
  estimate_.linear() = Eigen::AngleAxisd(yaw_error_, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                       last_true_.linear();
  scale_error_ = 0.0;
  since_fix_ = 0.0;
}

void MavPoseEstimate::place(const Eigen::Isometry3d& pose) {
  since_fix_ += (pose.translation() - estimate_.translation()).norm();
  estimate_ = pose;
  last_true_ = pose;
  scale_error_ = 0.0;
  yaw_error_ = 0.0;
}

double MavPoseEstimate::positionStddev() const {
  if (!params_.enabled) return 0.0;
  const double walk = params_.position_walk * std::sqrt(since_fix_);
  const double path = (2.0 / 3.0) * std::pow(since_fix_, 1.5);
  const double heading = params_.yaw_walk * path, scale = params_.scale_walk * path;
  return std::sqrt(walk * walk + heading * heading + scale * scale);
}

double MavPoseEstimate::yawStddev() const {
  return params_.enabled ? params_.yaw_walk * std::sqrt(since_fix_) : 0.0;
}

Eigen::Isometry3d bodyPoseFromMarker(const sensors::MarkerDetection& detection,
                                     double body_height) {
  Eigen::Isometry3d X_CM = Eigen::Isometry3d::Identity();
  X_CM.linear() = detection.orientation.toRotationMatrix();
  X_CM.translation() = detection.position;
  // Marker frame: z along its normal (down from the body), x along the body's x axis.
  Eigen::Isometry3d X_MB = Eigen::Isometry3d::Identity();
  X_MB.linear() = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();
  X_MB.translation() = Eigen::Vector3d(0.0, 0.0, -0.5 * body_height);
  return detection.camera_pose * X_CM * X_MB;
}

}  // namespace ugvmav::robots
