// Pure-pursuit path following for a differential-drive UGV, with arrival and stuck detection.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "world/settings.hpp"

namespace ugvmav::robots {

/// Path-following settings. Lengths in m, times in s, speeds in m/s and rad/s.
struct FollowerParams {
  double lookahead = 0.4;            ///< pure-pursuit carrot distance along the path
  double goal_tolerance = 0.10;      ///< arrived within this of the last waypoint
  double turn_in_place_angle = 0.8;  ///< rad; a larger heading error turns on the spot first
  double stuck_time = 5.0;           ///< no progress for this long means stuck
  double progress = 0.05;            ///< m of remaining path that count as progress
  double backoff_distance = 0.3;     ///< a stuck robot reverses this far, then reports
  double backoff_speed = 0.2;
  void validate() const;
};

/// The scene keys of the path follower (robots.follower).
const world::KeyTable<FollowerParams>& followerKeys();

/// Where the follower is.
enum class FollowStatus { Idle, Following, Arrived, BackingOff, Stuck };

/// Speed and turn rate to command, m/s and rad/s.
struct DriveCommand {
  double speed = 0.0;
  double turn_rate = 0.0;
};

/// Follows a path of waypoints (world frame, m). Deterministic: a function of the poses and
/// times it is given.
class PathFollower {
 public:
  PathFollower(const FollowerParams& params, double max_speed, double max_turn_rate);
  /// Starts following `waypoints` from time `now` (s).
  void setPath(const std::vector<Eigen::Vector2d>& waypoints, double now);
  /// The command for a robot at `position` with heading `yaw` at time `now`.
  DriveCommand update(const Eigen::Vector2d& position, double yaw, double now);
  /// The robot waits on purpose (yielding) until `now`: waiting is not a lack of progress.
  void hold(double now) { last_progress_time_ = now; }
  /// Gives up (e.g. waited too long for another robot): the status becomes Stuck.
  void giveUp() { status_ = FollowStatus::Stuck; }
  /// Takes the robot as arrived where it is (its safety layer stopped it within reach of the
  /// goal: what it came to see is in view).
  void acceptArrival() { status_ = FollowStatus::Arrived; }
  /// The last waypoint (world, m); the origin while there is no path.
  Eigen::Vector2d goal() const { return path_.empty() ? Eigen::Vector2d::Zero() : path_.back(); }
  FollowStatus status() const { return status_; }

 private:
  FollowerParams params_;
  double max_speed_, max_turn_rate_;
  std::vector<Eigen::Vector2d> path_;
  FollowStatus status_ = FollowStatus::Idle;
  double remaining_ = 0.0;
  double best_remaining_ = 0.0;
  double last_progress_time_ = 0.0;
  Eigen::Vector2d backoff_start_ = Eigen::Vector2d::Zero();
};

}  // namespace ugvmav::robots
