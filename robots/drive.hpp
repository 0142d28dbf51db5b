// Driving one UGV along a path in the physics world, with the others standing still: what
// `ugvmav drive` runs, and the controller tests.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "robots/path_follower.hpp"
#include "robots/ugv.hpp"

namespace ugvmav::robots {

/// Path length of a moving body with a deadband: a step counts only once the body has moved
/// `deadband` m from the last counted point, so 200 Hz jitter does not add up (the paper's
/// distance metric).
class DistanceMeter {
 public:
  explicit DistanceMeter(double deadband = 0.01) : deadband_(deadband) {}
  void add(const Eigen::Vector3d& position);
  double total() const { return total_; }

 private:
  double deadband_;
  bool started_ = false;
  Eigen::Vector3d last_ = Eigen::Vector3d::Zero();
  double total_ = 0.0;
};

/// A robot touching a wall, an object or another robot (never the floor).
struct CollisionEvent {
  double time = 0.0;  ///< s
  int robot = -1;
  int other_robot = -1;  ///< -1: static geometry
  int solid = -1;        ///< the solid touched (static geometry)
};

/// Turns contacts into collision events: a contact pair counts once, when it begins, and a
/// contact of the same pair that begins again within kRejoinTime of the last one is the same
/// collision.
class CollisionMonitor {
 public:
  static constexpr double kRejoinTime = 1.0;  ///< s
  explicit CollisionMonitor(int robot) : robot_(robot) {}
  /// The collisions of the robot that began in the last physics step (`time`, s).
  std::vector<CollisionEvent> update(world::World& world, double time);

 private:
  int robot_;
  /// (other robot or -1, solid) and the last time, s, they touched.
  std::vector<std::pair<std::pair<int, int>, double>> last_touch_;
};

/// One trajectory sample: time (s), body position (m) and yaw (rad).
struct TrajectorySample {
  double time = 0.0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double yaw = 0.0;
};

/// How a drive ended.
struct DriveResult {
  bool arrived = false;
  FollowStatus status = FollowStatus::Idle;
  double time = 0.0;      ///< s of simulation
  double distance = 0.0;  ///< m, with the deadband
  std::vector<CollisionEvent> collisions;
  TrajectorySample final_pose;
  std::vector<TrajectorySample> trajectory;  ///< at `sample_rate`
};

class MavBody;

/// Flies `mavs[index]` along 3D `path` (world, m; the first point is usually straight above the
/// start at flight altitude) until it hovers at the last point (within `tolerance` m and
/// 0.25 m/s), makes no progress for 10 s, collides (it stops and hovers) or `max_time` s pass.
/// `ugvs` stand still.
DriveResult flyMav(world::World& world, std::vector<std::unique_ptr<MavBody>>& mavs,
                   std::vector<std::unique_ptr<UgvBody>>& ugvs, std::size_t index,
                   const std::vector<Eigen::Vector3d>& path, double max_time,
                   double tolerance = 0.15, double sample_rate = 10.0);

/// Drives `bodies[index]` along `path` until it arrives, is stuck, collides (it then stops: a
/// collision ends the drive) or `max_time` s pass. The other bodies stand still.
DriveResult driveUgv(world::World& world, std::vector<std::unique_ptr<UgvBody>>& bodies,
                     std::size_t index, const std::vector<Eigen::Vector2d>& path,
                     const FollowerParams& follower_params, double max_time,
                     double sample_rate = 10.0);

}  // namespace ugvmav::robots
