#include "robots/drive.hpp"

#include <algorithm>
#include <cmath>
#include <functional>

#include "robots/mav.hpp"
#include "world/numeric.hpp"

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
    auto last = std::find_if(last_touch_.begin(), last_touch_.end(),
                             [&](const auto& entry) { return entry.first == pair; });
    // A contact that began again within the rejoin time is the same collision (a robot pushed
    // back and forth against a door frame touches it many times in a second).
    const bool same = last != last_touch_.end() && time - last->second <= kRejoinTime;
    if (!same) events.push_back({time, robot_, pair.first, pair.second});
    if (last == last_touch_.end()) {
      last_touch_.emplace_back(pair, time);
    } else {
      last->second = time;
    }
  }
  return events;
}

namespace {

using world::yawOf;

// What both drives record while one robot moves: samples, distance, collisions.
class Recording {
 public:
  Recording(world::World& world, int robot, std::function<Eigen::Isometry3d()> pose,
            double sample_rate)
      : world_(world),
        pose_(std::move(pose)),
        start_(world.simTime()),
        sample_every_(std::max(1L, std::lround(world.params().physics_rate / sample_rate))),
        monitor_(robot) {
    meter_.add(pose_().translation());
    result_.trajectory.push_back(sample());
  }
  double elapsed() const { return world_.simTime() - start_; }
  /// After each physics step; true when the robot began touching something (a collision).
  bool afterStep() {
    ++steps_;
    meter_.add(pose_().translation());
    if (steps_ % sample_every_ == 0) result_.trajectory.push_back(sample());
    const std::vector<CollisionEvent> events = monitor_.update(world_, elapsed());
    result_.collisions.insert(result_.collisions.end(), events.begin(), events.end());
    return !events.empty();
  }
  DriveResult finish(FollowStatus status) {
    result_.status = status;
    result_.arrived = status == FollowStatus::Arrived;
    result_.time = elapsed();
    result_.distance = meter_.total();
    result_.final_pose = sample();
    if (result_.trajectory.back().time != result_.final_pose.time)
      result_.trajectory.push_back(result_.final_pose);
    return result_;
  }

 private:
  TrajectorySample sample() const {
    const Eigen::Isometry3d pose = pose_();
    return TrajectorySample{elapsed(), pose.translation(), yawOf(pose)};
  }

  world::World& world_;
  std::function<Eigen::Isometry3d()> pose_;
  double start_;
  long sample_every_;
  long steps_ = 0;
  DistanceMeter meter_;
  CollisionMonitor monitor_;
  DriveResult result_;
};

}  // namespace

DriveResult driveUgv(world::World& world, std::vector<std::unique_ptr<UgvBody>>& bodies,
                     std::size_t index, const std::vector<Eigen::Vector2d>& path,
                     const FollowerParams& follower_params, double max_time, double sample_rate) {
  UgvBody& robot = *bodies.at(index);
  PathFollower follower(follower_params, robot.params().max_speed, robot.params().max_turn_rate);
  const double dt = 1.0 / world.params().physics_rate;
  follower.setPath(path, world.simTime());
  Recording recording(
      world, robot.robotIndex(), [&] { return robot.pose(); }, sample_rate);
  while (recording.elapsed() < max_time) {
    const DriveCommand command = follower.update(robot.position(), robot.yaw(), world.simTime());
    if (follower.status() == FollowStatus::Arrived || follower.status() == FollowStatus::Stuck)
      break;
    robot.command(command.speed, command.turn_rate);
    for (auto& body : bodies) body->applyControl(dt);
    world.step(1);
    // A new contact of the driven robot is a collision: it stops and the drive ends.
    if (recording.afterStep()) {
      robot.stop();
      break;
    }
  }
  return recording.finish(follower.status());
}

DriveResult flyMav(world::World& world, std::vector<std::unique_ptr<MavBody>>& mavs,
                   std::vector<std::unique_ptr<UgvBody>>& ugvs, std::size_t index,
                   const std::vector<Eigen::Vector3d>& path, double max_time, double tolerance,
                   double sample_rate) {
  MavBody& mav = *mavs.at(index);
  const double dt = 1.0 / world.params().physics_rate;
  Recording recording(
      world, mav.robotIndex(), [&] { return mav.pose(); }, sample_rate);
  const double start_yaw = yawOf(mav.pose());
  std::size_t next = 0;
  double best = 1e18, last_progress = world.simTime();
  FollowStatus status = FollowStatus::Following;
  while (recording.elapsed() < max_time && !path.empty()) {
    const Eigen::Vector3d position = mav.pose().translation();
    // Intermediate waypoints are passed within 0.3 m; the last one is hovered at.
    while (next + 1 < path.size() && (path[next] - position).norm() < 0.3) ++next;
    const double to_goal = (path.back() - position).norm();
    if (next + 1 == path.size() && to_goal <= tolerance && mav.velocity().norm() < 0.25) {
      status = FollowStatus::Arrived;
      break;
    }
    double left = (path[next] - position).norm();
    for (std::size_t i = next; i + 1 < path.size(); ++i) left += (path[i + 1] - path[i]).norm();
    if (left < best - 0.05) {
      best = left;
      last_progress = world.simTime();
    } else if (world.simTime() - last_progress > 10.0) {
      status = FollowStatus::Stuck;
      break;
    }
    mav.setTarget(path[next], start_yaw);
    for (auto& body : mavs) body->applyControl(dt);
    for (auto& body : ugvs) body->applyControl(dt);
    world.step(1);
    if (recording.afterStep()) {
      mav.stop();
      break;
    }
  }
  return recording.finish(status);
}

}  // namespace ugvmav::robots
