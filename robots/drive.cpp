#include "robots/drive.hpp"

#include <cmath>
#include <set>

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
  std::set<std::pair<int, int>> touching;  // (other robot or -1, solid) pairs of the last step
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
    std::set<std::pair<int, int>> now;
    for (const Contact& contact : robotContacts(world)) {
      if (contact.robot == robot.robotIndex()) now.insert({contact.other_robot, contact.solid});
    }
    bool collided = false;
    for (const auto& pair : now) {
      if (touching.count(pair)) continue;
      result.collisions.push_back(
          {world.simTime() - start, robot.robotIndex(), pair.first, pair.second});
      collided = true;
    }
    touching = now;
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

}  // namespace ugvmav::robots
