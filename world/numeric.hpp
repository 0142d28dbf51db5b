// Small numeric helpers every layer shares: π and the degree, the yaw of a pose, the median of a
// list, elapsed wall-clock time.
#pragma once

#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <vector>

namespace ugvmav::world {

inline constexpr double kPi = 3.14159265358979323846;
/// Radians in one degree (scene files give angles in degrees, everything else in radians).
inline constexpr double kRadiansPerDegree = kPi / 180.0;

/// The heading of a pose about the world's z axis, rad in (-π, π]: the angle of its x axis in the
/// xy plane.
inline double yawOf(const Eigen::Isometry3d& pose) {
  return std::atan2(pose.linear()(1, 0), pose.linear()(0, 0));
}

/// The median of `values` (the mean of the two middle values for an even count); 0 when empty.
double median(std::vector<double> values);

/// The monotonic clock that compute times are measured with.
using WallClock = std::chrono::steady_clock;

/// Wall-clock time since `start`, ms.
inline double millisecondsSince(WallClock::time_point start) {
  return std::chrono::duration<double, std::milli>(WallClock::now() - start).count();
}

}  // namespace ugvmav::world
