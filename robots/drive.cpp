#include "robots/drive.hpp"

#include <algorithm>
#include <cmath>

#include "robots/mav.hpp"

namespace ugvmav::robots {

void DistanceMeter::add(const Eigen::Vector3d& position) {
  if (!started_) {
    started_ = true;
    last_ = position;
    return;
  }
  const double step = (position - last_).norm();
  if (step >= deadband_) {
    total_ += step;
    last_ = position;
  }
}

std::vector<CollisionEvent> CollisionMonitor::update(world::World& world, double time) {
  std::vector<std::pair<int, int>> now;
  for (const Contact& contact : robotContacts(world)) {
    if (contact.robot != robot_) continue;
    const std::pair<int, int> pair{contact.other_robot, contact.solid};
    if (std::find(now.begin(), now.end(), pair) == now.end()) now.push_back(pair);
  }
  std::vector<CollisionEvent> events;
  for (const auto& pair : now) {
    if (std::find(touching_.begin(), touching_.end(), pair) != touching_.end()) continue;
    events.push_back({time, robot_, pair.first, pair.second});
  }
  touching_ = now;
  return events;
}

DriveResult driveUgv(world::World& world, std::vector<std::unique_ptr<UgvBody>>& bodies,
                     std::size_t index, const std::vector<Eigen::Vector2d>& path,
                     const FollowerParams& follower_params, double max_time, double sample_rate) {
  UgvBody& robot = *bodies.at(index);
  PathFollower follower(follower_params, robot.params().max_speed, robot.params().max_turn_rate);
  const double dt = 1.0 / world.params().physics_rate;
  const double start = world.simTime();
  follower.setPath(path, start);
  DriveResult result;
  DistanceMeter meter;
  const long sample_every = std::max(1L, std::lround(world.params().physics_rate / sample_rate));
  CollisionMonitor monitor(robot.robotIndex());
  auto sample = [&]() {
    return TrajectorySample{world.simTime() - start, robot.pose().translation(), robot.yaw()};
  };
  long step = 0;
  meter.add(robot.pose().translation());
  result.trajectory.push_back(sample());
  while (world.simTime() - start < max_time) {
    const DriveCommand command = follower.update(robot.position(), robot.yaw(), world.simTime());
    if (follower.status() == FollowStatus::Arrived || follower.status() == FollowStatus::Stuck)
      break;
    robot.command(command.speed, command.turn_rate);
    for (auto& body : bodies) body->applyControl(dt);
    world.step(1);
    ++step;
    meter.add(robot.pose().translation());
    if (step % sample_every == 0) result.trajectory.push_back(sample());
    // A new contact of the driven robot is a collision: it stops and the drive ends.
    const std::vector<CollisionEvent> events = monitor.update(world, world.simTime() - start);
    result.collisions.insert(result.collisions.end(), events.begin(), events.end());
    const bool collided = !events.empty();
    if (collided) {
      robot.stop();
      break;
    }
  }
  result.status = follower.status();
  result.arrived = result.status == FollowStatus::Arrived;
  result.time = world.simTime() - start;
  result.distance = meter.total();
  result.final_pose = sample();
  if (result.trajectory.back().time != result.final_pose.time)
    result.trajectory.push_back(result.final_pose);
  return result;
}

DriveResult flyMav(world::World& world, std::vector<std::unique_ptr<MavBody>>& mavs,
                   std::vector<std::unique_ptr<UgvBody>>& ugvs, std::size_t index,
                   const std::vector<Eigen::Vector3d>& path, double max_time, double tolerance,
                   double sample_rate) {
  MavBody& mav = *mavs.at(index);
  const double dt = 1.0 / world.params().physics_rate;
  const double start = world.simTime();
  DriveResult result;
  DistanceMeter meter;
  CollisionMonitor monitor(mav.robotIndex());
  const long sample_every = std::max(1L, std::lround(world.params().physics_rate / sample_rate));
  auto yawOf = [](const Eigen::Isometry3d& pose) {
    return std::atan2(pose.linear()(1, 0), pose.linear()(0, 0));
  };
  auto sample = [&]() {
    const Eigen::Isometry3d pose = mav.pose();
    return TrajectorySample{world.simTime() - start, pose.translation(), yawOf(pose)};
  };
  std::size_t next = 0;
  const double start_yaw = yawOf(mav.pose());
  double best = 1e18, last_progress = start;
  long step = 0;
  meter.add(mav.pose().translation());
  result.trajectory.push_back(sample());
  result.status = FollowStatus::Following;
  while (world.simTime() - start < max_time && !path.empty()) {
    const Eigen::Vector3d position = mav.pose().translation();
    // Intermediate waypoints are passed within 0.3 m; the last one is hovered at.
    while (next + 1 < path.size() && (path[next] - position).norm() < 0.3) ++next;
    const double to_goal = (path.back() - position).norm();
    if (next + 1 == path.size() && to_goal <= tolerance && mav.velocity().norm() < 0.25) {
      result.status = FollowStatus::Arrived;
      break;
    }
    double left = (path[next] - position).norm();
    for (std::size_t i = next; i + 1 < path.size(); ++i) left += (path[i + 1] - path[i]).norm();
    if (left < best - 0.05) {
      best = left;
      last_progress = world.simTime();
    } else if (world.simTime() - last_progress > 10.0) {
      result.status = FollowStatus::Stuck;
      break;
    }
    mav.setTarget(path[next], start_yaw);
    for (auto& body : mavs) body->applyControl(dt);
    for (auto& body : ugvs) body->applyControl(dt);
    world.step(1);
    ++step;
    meter.add(mav.pose().translation());
    if (step % sample_every == 0) result.trajectory.push_back(sample());
    const std::vector<CollisionEvent> events = monitor.update(world, world.simTime() - start);
    result.collisions.insert(result.collisions.end(), events.begin(), events.end());
    if (!events.empty()) {
      mav.stop();
      break;
    }
  }
  result.arrived = result.status == FollowStatus::Arrived;
  result.time = world.simTime() - start;
  result.distance = meter.total();
  result.final_pose = sample();
  if (result.trajectory.back().time != result.final_pose.time)
    result.trajectory.push_back(result.final_pose);
  return result;
}

}  // namespace ugvmav::robots
