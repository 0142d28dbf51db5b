// Small pose helpers shared by the sensors (REP-103 frames, SI units).
#pragma once

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace ugvmav::sensors {

/// The pose at (x, y, z) m turned by yaw rad about +z.
inline Eigen::Isometry3d planarPose(double x, double y, double z, double yaw) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translate(Eigen::Vector3d(x, y, z));
  pose.rotate(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  return pose;
}

/// [x, y, z, roll, pitch, yaw] of a pose (m, rad; roll-pitch-yaw applied Z-Y-X).
inline Eigen::Matrix<double, 6, 1> xyzRollPitchYaw(const Eigen::Isometry3d& pose) {
  const Eigen::Matrix3d r = pose.rotation();
  Eigen::Matrix<double, 6, 1> result;
  result.head<3>() = pose.translation();
  result[3] = std::atan2(r(2, 1), r(2, 2));
  result[4] = std::asin(std::clamp(-r(2, 0), -1.0, 1.0));
  result[5] = std::atan2(r(1, 0), r(0, 0));
  return result;
}

/// An angle wrapped into (-pi, pi].
inline double wrapAngle(double angle) {
  const double wrapped = std::remainder(angle, 2.0 * M_PI);
  return wrapped <= -M_PI ? wrapped + 2.0 * M_PI : wrapped;
}

}  // namespace ugvmav::sensors
