#include "robots/path_follower.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ugvmav::robots {

void FollowerParams::validate() const {
  auto check = [](bool ok, const char* name, double value) {
    if (!ok)
      throw std::invalid_argument(
          fmt::format("robots.follower.{}: out of range ({})", name, value));
  };
  check(lookahead > 0.0 && lookahead < 10.0, "lookahead", lookahead);
  check(goal_tolerance > 0.0 && goal_tolerance < 5.0, "goal_tolerance", goal_tolerance);
  check(turn_in_place_angle > 0.0 && turn_in_place_angle <= M_PI, "turn_in_place_angle",
        turn_in_place_angle);
  check(stuck_time > 0.0 && std::isfinite(stuck_time), "stuck_time", stuck_time);
  check(progress > 0.0 && progress < 5.0, "progress", progress);
  check(backoff_distance >= 0.0 && backoff_distance < 5.0, "backoff_distance", backoff_distance);
  check(backoff_speed > 0.0 && backoff_speed < 5.0, "backoff_speed", backoff_speed);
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
