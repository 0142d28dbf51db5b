// Where each sensor sits on its robot's body. X_WB is the body pose: for a UGV its reference
// point on the floor under its centre, for a MAV its body centre (REP-103, m, rad).
#pragma once

#include <Eigen/Geometry>

#include "sensors/depth.hpp"
#include "sensors/lrf.hpp"
#include "world/scene.hpp"

namespace ugvmav::sensors {

/// The LRF: mount_height above the UGV's reference point, looking along the body's x axis.
inline Eigen::Isometry3d lrfPose(const Eigen::Isometry3d& X_WB, const LrfParams& params) {
  return X_WB * Eigen::Translation3d(0.0, 0.0, params.mount_height);
}

/// The sonar ring: at the MAV's body centre, transducer 0 along the body's x axis.
inline Eigen::Isometry3d sonarPose(const Eigen::Isometry3d& X_WB) { return X_WB; }

/// The downward depth sensor's optical frame: at the body centre, looking down, image up = body x.
inline Eigen::Isometry3d depthOpticalPose(const Eigen::Isometry3d& X_WB) {
  Eigen::Isometry3d pose = X_WB;
  pose.linear() = X_WB.linear() * DepthSensor::bodyToOptical();
  return pose;
}

/// The centre of the AR marker on a MAV's underside (world, m): half a body height below its
/// centre.
inline Eigen::Vector3d markerCenter(const Eigen::Isometry3d& X_WB) {
  return X_WB * Eigen::Vector3d(0.0, 0.0, -0.5 * world::defaultBodyHeight(world::RobotType::Mav));
}

/// The AR marker's frame on a MAV's underside (MarkerTracker's: x along the body's x, z down
/// towards a viewer below, y = z x x), at markerCenter: what T_Marker^UGVcam is the pose of.
inline Eigen::Isometry3d markerPose(const Eigen::Isometry3d& X_WB) {
  Eigen::Matrix3d R_BM;
  R_BM.col(0) = Eigen::Vector3d::UnitX();
  R_BM.col(2) = -Eigen::Vector3d::UnitZ();
  R_BM.col(1) = R_BM.col(2).cross(R_BM.col(0));
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = X_WB.linear() * R_BM;
  pose.translation() = markerCenter(X_WB);
  return pose;
}

}  // namespace ugvmav::sensors
