#include "robots/path_follower.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ugvmav::robots {

const world::KeyTable<FollowerParams>& followerKeys() {
  using K = world::KeyMaker<FollowerParams>;
  using world::Range;
  static const world::KeyTable<FollowerParams> keys = {
      K::number("lookahead", Range::open(0, 10), "m",
                "a UGV's pure-pursuit carrot distance along its path",
                [](auto& s) -> auto& { return s.lookahead; }),
      K::number("goal_tolerance", Range::open(0, 5), "m",
                "a UGV has arrived within this of its last waypoint",
                [](auto& s) -> auto& { return s.goal_tolerance; }),
      K::angle("turn_in_place_angle_deg", Range::openClosed(0, 180), "deg",
               "a larger heading error turns a UGV on the spot first",
               [](auto& s) -> auto& { return s.turn_in_place_angle; }),
      K::number("stuck_time", Range::above(0), "s",
                "a UGV or a flying MAV that made no progress for this long is stuck",
                [](auto& s) -> auto& { return s.stuck_time; }),
      K::number("progress", Range::open(0, 5), "m", "of remaining path that count as progress",
                [](auto& s) -> auto& { return s.progress; }),
      K::number("backoff_distance", Range::closedOpen(0, 5), "m",
                "a stuck UGV reverses this far, then reports",
                [](auto& s) -> auto& { return s.backoff_distance; }),
      K::number("backoff_speed", Range::open(0, 5), "m/s", "while it reverses",
                [](auto& s) -> auto& { return s.backoff_speed; }),
  };
  return keys;
}

void FollowerParams::validate() const {
  world::checkKeyRanges(followerKeys(), *this, "robots.follower");
}

PathFollower::PathFollower(const FollowerParams& params, double max_speed, double max_turn_rate)
    : params_(params), max_speed_(max_speed), max_turn_rate_(max_turn_rate) {
  params_.validate();
}

void PathFollower::setPath(const std::vector<Eigen::Vector2d>& waypoints, double now) {
  path_ = waypoints;
  status_ = path_.empty() ? FollowStatus::Idle : FollowStatus::Following;
  remaining_ = best_remaining_ = 1e18;
  last_progress_time_ = now;
}

DriveCommand PathFollower::update(const Eigen::Vector2d& position, double yaw, double now) {
  if (status_ == FollowStatus::Idle || status_ == FollowStatus::Arrived ||
      status_ == FollowStatus::Stuck) {
    return {};
  }
  if (status_ == FollowStatus::BackingOff) {
    if ((position - backoff_start_).norm() >= params_.backoff_distance) {
      status_ = FollowStatus::Stuck;
      return {};
    }
    return {-params_.backoff_speed, 0.0};
  }
  // The closest point of the path (from the robot's current segment on), and what is left.
  std::size_t segment = 0;
  double best = 1e18;
  Eigen::Vector2d closest = path_.front();
  for (std::size_t i = 0; i + 1 < path_.size() || i == 0; ++i) {
    const Eigen::Vector2d a = path_[i];
    const Eigen::Vector2d b = path_.size() > 1 ? path_[i + 1] : path_[i];
    const Eigen::Vector2d ab = b - a;
    const double length_squared = ab.squaredNorm();
    const double t =
        length_squared > 0.0 ? std::clamp((position - a).dot(ab) / length_squared, 0.0, 1.0) : 0.0;
    const Eigen::Vector2d point = a + t * ab;
    const double distance = (position - point).norm();
    if (distance < best) best = distance, segment = i, closest = point;
    if (path_.size() == 1) break;
  }
  remaining_ = (path_.size() > 1 ? (path_[segment + 1] - closest).norm() : 0.0);
  for (std::size_t i = segment + 1; i + 1 < path_.size(); ++i)
    remaining_ += (path_[i + 1] - path_[i]).norm();
  const Eigen::Vector2d goal = path_.back();
  const double to_goal = (goal - position).norm();
  if (to_goal <= params_.goal_tolerance) {
    status_ = FollowStatus::Arrived;
    return {};
  }
  const double measure = remaining_ + best;
  if (measure < best_remaining_ - params_.progress) {
    best_remaining_ = measure;
    last_progress_time_ = now;
  } else if (now - last_progress_time_ > params_.stuck_time) {
    status_ = FollowStatus::BackingOff;
    backoff_start_ = position;
    return {-params_.backoff_speed, 0.0};
  }
  // Carrot: lookahead metres along the path from the closest point (or the goal).
  Eigen::Vector2d carrot = goal;
  double left = params_.lookahead;
  Eigen::Vector2d from = closest;
  for (std::size_t i = segment + 1; i < path_.size(); ++i) {
    const double length = (path_[i] - from).norm();
    if (length >= left) {
      carrot = from + (path_[i] - from) * (left / length);
      break;
    }
    left -= length;
    from = path_[i];
  }
  const Eigen::Vector2d offset = carrot - position;
  const double heading_error = std::remainder(std::atan2(offset.y(), offset.x()) - yaw, 2.0 * M_PI);
  DriveCommand command;
  if (std::abs(heading_error) > params_.turn_in_place_angle) {
    command.turn_rate = std::copysign(max_turn_rate_, heading_error);
    return command;
  }
  // Slow down near the goal and in tight turns; curvature 2 sin(alpha) / L.
  const double distance = std::max(offset.norm(), 1e-6);
  command.speed = std::min(max_speed_, 1.5 * to_goal) *
                  (1.0 - 0.5 * std::abs(heading_error) / params_.turn_in_place_angle);
  command.turn_rate = std::clamp(2.0 * command.speed * std::sin(heading_error) / distance +
                                     1.5 * heading_error * (command.speed < 0.05 ? 1.0 : 0.0),
                                 -max_turn_rate_, max_turn_rate_);
  return command;
}

}  // namespace ugvmav::robots
