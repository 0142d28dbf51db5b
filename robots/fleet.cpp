#include "robots/fleet.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

#include "robots/robot_config.hpp"
#include "sensors/mounts.hpp"

namespace ugvmav::robots {
namespace {

// Sensor slots per agent: UGV lrf, marker; MAV sonar, depth (active), depth (passive).
enum Slot { kLrf = 0, kMarker = 1, kSonar = 0, kDepthActive = 1, kDepthPassive = 2, kSlots = 3 };

// Physics steps per sample of a sensor at `rate` Hz; the rate must divide the physics rate.
long periodSteps(double physics_rate, double rate, const std::string& what) {
  const double steps = physics_rate / rate;
  const long rounded = std::lround(steps);
  if (rounded < 1 || std::abs(steps - static_cast<double>(rounded)) > 1e-9) {
    throw std::invalid_argument(fmt::format(
        "{}: {:g} Hz does not divide the {:g} Hz physics rate (sample times must be exact)", what,
        rate, physics_rate));
  }
  return rounded;
}

double yawOf(const Eigen::Isometry3d& pose) {
  return std::atan2(pose.linear()(1, 0), pose.linear()(0, 0));
}

}  // namespace

Eigen::Isometry3d Agent::pose() const { return ugv ? ugv->pose() : mav->pose(); }

void FleetParams::validate(double physics_rate, const sensors::SensorConfig& sensors,
                           const world::Scene& scene) const {
  ugv.validate();
  mav.validate();
  drift.validate();
  follower.validate();
  world::checkKeyRanges(fleetKeys(), *this, "robots");
  for (const world::RobotSpec& robot : scene.robots) {
    const sensors::SensorSet& set = sensors.forRobot(robot.name);
    const std::string where = "sensors.robots." + robot.name;
    if (robot.type == world::RobotType::Ugv) {
      periodSteps(physics_rate, set.lrf.rate, where + ".lrf.rate");
      periodSteps(physics_rate, set.marker.rate, where + ".marker.rate");
    } else {
      periodSteps(physics_rate, set.sonar.rate, where + ".sonar.rate");
      periodSteps(physics_rate, set.depth.rate_active, where + ".depth.rate_active");
      periodSteps(physics_rate, set.depth.rate_passive, where + ".depth.rate_passive");
    }
  }
}

Fleet::Fleet(world::World& world, const sensors::SensorConfig& sensors,
             world::RayCasterBackend backend, const FleetParams& params)
    : world_(world), params_(params), caster_(world::makeRayCaster(backend, world.scene())) {
  const world::Scene& scene = world.scene();
  const double physics_rate = world.params().physics_rate;
  params_.validate(physics_rate, sensors, scene);
  sensor_period_steps_.assign(scene.robots.size() * kSlots, 0);
  for (std::size_t i = 0; i < scene.robots.size(); ++i) {
    const world::RobotSpec& spec = scene.robots[i];
    const sensors::SensorSet& set = sensors.forRobot(spec.name);
    auto agent = std::make_unique<Agent>();
    agent->name = spec.name;
    agent->type = spec.type;
    agent->robot_index = static_cast<int>(i);
    long* periods = &sensor_period_steps_[i * kSlots];
    if (spec.type == world::RobotType::Ugv) {
      agent->ugv = std::make_unique<UgvBody>(world, params_.ugv, spec.position, spec.yaw,
                                             static_cast<int>(i));
      agent->streams = {world::Rng::stream(scene.seed, spec.name, "lrf"),
                        world::Rng::stream(scene.seed, spec.name, "marker")};
      agent->lrf.emplace(set.lrf, agent->streams[kLrf]);
      agent->marker.emplace(set.marker);
      agent->follower = std::make_unique<PathFollower>(params_.follower, params_.ugv.max_speed,
                                                       params_.ugv.max_turn_rate);
      periods[kLrf] = periodSteps(physics_rate, set.lrf.rate, "lrf");
      periods[kMarker] = periodSteps(physics_rate, set.marker.rate, "marker");
    } else {
      agent->mav = std::make_unique<MavBody>(world, params_.mav, spec.position, spec.yaw,
                                             static_cast<int>(i),
                                             world::Rng::stream(scene.seed, spec.name, "thrust"));
      agent->streams = {world::Rng::stream(scene.seed, spec.name, "sonar"),
                        world::Rng::stream(scene.seed, spec.name, "depth")};
      agent->sonar.emplace(set.sonar, agent->streams[kSonar]);
      agent->estimate.emplace(params_.drift, agent->mav->pose(),
                              world::Rng::stream(scene.seed, spec.name, "drift"));
      agent->depth.emplace(set.depth);
      periods[kSonar] = periodSteps(physics_rate, set.sonar.rate, "sonar");
      periods[kDepthActive] = periodSteps(physics_rate, set.depth.rate_active, "depth");
      periods[kDepthPassive] = periodSteps(physics_rate, set.depth.rate_passive, "depth");
    }
    agent->distance.add(agent->pose().translation());
    agents_.push_back(std::move(agent));
    trails_.push_back({spec.position});
    monitors_.emplace_back(static_cast<int>(i));
  }
  // Partners from the scene: every MAV starts passive behind the UGV it names.
  for (std::size_t i = 0; i < scene.robots.size(); ++i) {
    if (scene.robots[i].type != world::RobotType::Mav) continue;
    const int ugv = find(scene.robots[i].partner);
    agents_[i]->partner = ugv;
    agents_[static_cast<std::size_t>(ugv)]->partner = static_cast<int>(i);
  }
  updateRayCasterBodies();
}

Fleet::~Fleet() = default;

int Fleet::find(const std::string& name) const {
  for (std::size_t i = 0; i < agents_.size(); ++i) {
    if (agents_[i]->name == name) return static_cast<int>(i);
  }
  return -1;
}

void Fleet::driveTo(int agent, const std::vector<Eigen::Vector2d>& path) {
  Agent& ugv = *agents_.at(static_cast<std::size_t>(agent));
  if (!ugv.ugv) throw std::invalid_argument(ugv.name + " is not a UGV");
  ugv.follower->setPath(path, time());
}

void Fleet::flyTo(int agent, const std::vector<Eigen::Vector3d>& path) {
  Agent& mav = *agents_.at(static_cast<std::size_t>(agent));
  if (!mav.mav) throw std::invalid_argument(mav.name + " is not a MAV");
  if (mav.role == MavRole::Passive) {
    if (mav.partner >= 0) agents_[static_cast<std::size_t>(mav.partner)]->partner = -1;
    mav.partner = -1;
    mav.role = MavRole::Active;
    transitions_.push_back({time(), mav.name, MavRole::Passive, MavRole::Active, ""});
  }
  mav.flight_path = path;
  mav.flight_left = 0;
}

void Fleet::joinPartner(int mav_index, int ugv_index,
                        const std::vector<Eigen::Vector3d>& approach) {
  Agent& mav = *agents_.at(static_cast<std::size_t>(mav_index));
  Agent& ugv = *agents_.at(static_cast<std::size_t>(ugv_index));
  if (!mav.mav || !ugv.ugv) throw std::invalid_argument("joinPartner takes a MAV and a UGV");
  if (ugv.partner >= 0 && ugv.partner != mav_index) {
    throw std::invalid_argument(ugv.name + " is already followed by " +
                                agents_[static_cast<std::size_t>(ugv.partner)]->name);
  }
  const MavRole before = mav.role;
  mav.role = MavRole::Passive;
  mav.partner = ugv_index;
  ugv.partner = mav_index;
  mav.flight_path = approach;
  mav.flight_left = 0;
  // The trail starts where the UGV is now: the MAV met it there.
  trails_[static_cast<std::size_t>(ugv_index)] = {ugv.ugv->position()};
  transitions_.push_back({time(), mav.name, before, MavRole::Passive, ugv.name});
}

void Fleet::onMeasurement(std::function<void(const Measurement&)> observer) {
  observers_.push_back(std::move(observer));
}

double Fleet::time() const { return world_.simTime(); }

std::vector<world::RobotBody> Fleet::robotBodies() const {
  std::vector<world::RobotBody> bodies;
  for (const auto& agent : agents_) {
    bodies.push_back(agent->ugv ? rayBody(agent->type, agent->pose(), agent->ugv->params().radius,
                                          agent->ugv->params().height)
                                : rayBody(agent->type, agent->pose(), agent->mav->params().radius,
                                          agent->mav->params().height));
  }
  return bodies;
}

void Fleet::updateRayCasterBodies() { caster_->setRobotBodies(robotBodies()); }

Eigen::Vector3d Fleet::trailTarget(const Agent& mav) const {
  const double altitude = mav.mav->params().flight_altitude;
  const Eigen::Vector3d here = mav.pose().translation();
  if (mav.partner < 0) return Eigen::Vector3d(here.x(), here.y(), altitude);
  // Walk back along the UGV's own path (its trail, then its current position): the MAV goes
  // where the UGV has been, so it does not cut a corner into a wall. Its target is the point the
  // trail distance behind the UGV, or, when the MAV has fallen further behind, the point a short
  // lookahead ahead of its own place on the trail (it follows the trail instead of a chord).
  const auto& trail = trails_[static_cast<std::size_t>(mav.partner)];
  Eigen::Vector2d ahead = agents_[static_cast<std::size_t>(mav.partner)]->ugv->position();
  const Eigen::Vector2d position = here.head<2>();
  // The lookahead is what lets a MAV that fell behind catch up: its position controller asks for
  // position_gain (1.2/s) x the distance to the target, so 0.7 m ahead gives 0.84 m/s, more than
  // the UGV's 0.6 m/s (0.3 m gave 0.36 m/s: it fell 3-7 m behind in long corridors and drifted).
  const double lookahead = 0.7, search = params_.trail_distance + 6.0;  // m
  double arc = 0.0, nearest = (ahead - position).norm(), nearest_arc = 0.0;
  std::vector<std::pair<double, Eigen::Vector2d>> walked{{0.0, ahead}};
  for (auto point = trail.rbegin(); point != trail.rend() && arc < search; ++point) {
    arc += (ahead - *point).norm();
    ahead = *point;
    walked.emplace_back(arc, ahead);
    const double distance = (ahead - position).norm();
    if (distance < nearest) {
      nearest = distance;
      nearest_arc = arc;
    }
  }
  if (arc < params_.trail_distance) {
    // The UGV has not gone far enough yet: take off and wait where the MAV is.
    return Eigen::Vector3d(here.x(), here.y(), altitude);
  }
  const double wanted = std::max(params_.trail_distance, nearest_arc - lookahead);
  for (std::size_t k = 1; k < walked.size(); ++k) {
    if (walked[k].first < wanted) continue;
    const double length = walked[k].first - walked[k - 1].first;
    const double t = length > 0.0 ? (wanted - walked[k - 1].first) / length : 0.0;
    const Eigen::Vector2d target =
        walked[k - 1].second + t * (walked[k].second - walked[k - 1].second);
    return Eigen::Vector3d(target.x(), target.y(), altitude);
  }
  const Eigen::Vector2d last = walked.back().second;
  return Eigen::Vector3d(last.x(), last.y(), altitude);
}

bool Fleet::mustYield(std::size_t i) const {
  const Agent& agent = *agents_[i];
  const Eigen::Vector3d here = agent.pose().translation();
  for (std::size_t j = 0; j < i; ++j) {
    const Agent& other = *agents_[j];
    if (other.type != agent.type) continue;
    const Eigen::Vector3d there = other.pose().translation();
    if (agent.ugv) {
      const Eigen::Vector2d offset = (there - here).head<2>();
      const Eigen::Vector2d heading(std::cos(agent.ugv->yaw()), std::sin(agent.ugv->yaw()));
      const bool moving = other.follower->status() == FollowStatus::Following ||
                          other.follower->status() == FollowStatus::BackingOff;
      if (moving && offset.norm() < params_.yield_distance && offset.dot(heading) > 0.0)
        return true;
    } else if (agent.mav && (there - here).norm() < params_.mav_separation) {
      // A MAV holds while a MAV of higher priority is close and ahead on its way (an active one
      // towards its next waypoint, a passive one towards its trail point).
      const Eigen::Vector3d goal =
          !agent.flight_path.empty() ? agent.flight_path.front() : trailTarget(agent);
      const Eigen::Vector2d way = (goal - here).head<2>();
      if (way.norm() > 0.05 && way.dot((there - here).head<2>()) > 0.0) return true;
    }
  }
  return false;
}

void Fleet::step() {
  const double dt = 1.0 / world_.params().physics_rate;
  for (std::size_t i = 0; i < agents_.size(); ++i) {
    Agent* agent = agents_[i].get();
    // Traffic: wait for a robot of higher priority; past the wait limit, give up (stuck).
    const bool busy = agent->ugv ? agent->follower->status() == FollowStatus::Following
                                 : !agent->flight_path.empty() || agent->role == MavRole::Passive;
    const bool yielding = busy && mustYield(i);
    if (yielding) {
      if (agent->waiting_since < 0.0) agent->waiting_since = time();
      agent->waited += dt;
      if (time() - agent->waiting_since > params_.wait_limit) {
        if (agent->ugv) agent->follower->giveUp();
        agent->flight_path.clear();
        agent->waiting_since = -1.0;
      }
    } else {
      agent->waiting_since = -1.0;
    }
    if (agent->ugv) {
      DriveCommand command;
      if (yielding) {
        agent->follower->hold(time());
      } else {
        command = agent->follower->update(agent->ugv->position(), agent->ugv->yaw(), time());
      }
      agent->ugv->command(command.speed, command.turn_rate);
      agent->ugv->applyControl(dt);
      continue;
    }
    if (yielding) {
      agent->flight_best_time = time();  // waiting on purpose is not a lack of progress
      agent->mav->setTarget(agent->pose().translation(), yawOf(agent->pose()));
      agent->mav->applyControl(dt);
      continue;
    }
    MavBody& mav = *agent->mav;
    if (!agent->flight_path.empty()) {
      const Eigen::Vector3d here = mav.pose().translation();
      while (agent->flight_path.size() > 1 &&
             (agent->flight_path.front() - here).norm() < params_.waypoint_radius) {
        agent->flight_path.erase(agent->flight_path.begin());
      }
      // A passive MAV's approach ends at its last waypoint; then it trails its UGV.
      if (agent->role == MavRole::Passive && agent->flight_path.size() == 1 &&
          (agent->flight_path.front() - here).norm() < params_.waypoint_radius)
        agent->flight_path.clear();
    }
    if (!agent->flight_path.empty()) {
      // Pressed against something it cannot pass (a wall its drifting estimate put it into):
      // no progress towards the waypoint for the stuck time ends the flight.
      const double distance = (agent->flight_path.front() - mav.pose().translation()).norm();
      if (agent->flight_path.size() != agent->flight_left ||
          distance < agent->flight_best - params_.follower.progress) {
        agent->flight_left = agent->flight_path.size();
        agent->flight_best = distance;
        agent->flight_best_time = time();
      } else if (time() - agent->flight_best_time > params_.follower.stuck_time) {
        agent->flight_path.clear();
        agent->flight_left = 0;
        mav.stop();
      }
    }
    if (!agent->flight_path.empty()) {
      mav.setTarget(agent->flight_path.front(), yawOf(mav.pose()));
    } else if (agent->role == MavRole::Passive) {
      mav.setTarget(trailTarget(*agent), yawOf(mav.pose()));
    }
    mav.applyControl(dt);
  }
  world_.step(1);
  // The ray caster's robot bodies only matter when a sensor casts: they are moved then (each
  // move rebuilds the top-level BVH, and sensors fire at most every 20th step).
  const long step_now = world_.stepCount();
  bool casting = false;
  for (std::size_t i = 0; i < agents_.size() && !casting; ++i) {
    const long* periods = &sensor_period_steps_[i * kSlots];
    for (int slot = 0; slot < kSlots && !casting; ++slot)
      casting = periods[slot] > 0 && step_now % periods[slot] == 0;
  }
  if (casting) updateRayCasterBodies();
  for (std::size_t i = 0; i < agents_.size(); ++i) {
    Agent& agent = *agents_[i];
    const Eigen::Vector3d position = agent.pose().translation();
    agent.distance.add(position);
    if (agent.ugv && (position.head<2>() - trails_[i].back()).norm() >= 0.05)
      trails_[i].push_back(position.head<2>());
    if (agent.mav && position.z() > 0.2) agent.flight_time += dt;
    if (agent.estimate) agent.estimate->update(agent.pose());
    for (const CollisionEvent& event : monitors_[i].update(world_, time())) {
      collisions_.push_back(event);
      ++agent.collisions;
      if (agent.ugv) {
        agent.ugv->stop();
        agent.follower->setPath({}, time());  // the planner chooses again
      } else {
        agent.mav->stop();
        agent.flight_path.clear();
      }
    }
  }
  for (std::size_t i = 0; i < agents_.size(); ++i) fireSensors(*agents_[i], static_cast<int>(i));
}

void Fleet::fireSensors(Agent& agent, int index) {
  const long step = world_.stepCount();
  const long* periods = &sensor_period_steps_[static_cast<std::size_t>(index) * kSlots];
  const double stamp = time();
  const Eigen::Isometry3d X_WB = agent.pose();
  auto publish = [&](auto data) {
    Measurement measurement;
    measurement.stamp = stamp;
    measurement.agent = index;
    measurement.data = std::move(data);
    for (const auto& observer : observers_) observer(measurement);
  };
  if (agent.ugv) {
    if (step % periods[kLrf] == 0) {
      publish(agent.lrf->measure(*caster_, sensors::lrfPose(X_WB, agent.lrf->params()),
                                 agent.robot_index, agent.streams[kLrf]));
    }
    if (step % periods[kMarker] == 0) {
      int marker_id = 0;
      for (const auto& other : agents_) {
        if (!other->mav) continue;
        const Eigen::Isometry3d X_WM = other->pose();
        const sensors::MarkerDetection detection = agent.marker->measure(
            *caster_, X_WB.translation().head<2>(), agent.robot_index, sensors::markerCenter(X_WM),
            yawOf(X_WM), marker_id++, agent.streams[kMarker]);
        // A detection fixes the MAV's own pose estimate through Eq. 12.
        if (detection.detected && other->estimate) {
          other->estimate->correct(bodyPoseFromMarker(detection, other->mav->params().height));
          ++other->marker_fixes;
        }
        publish(detection);
      }
    }
    return;
  }
  if (step % periods[kSonar] == 0) {
    publish(agent.sonar->measure(*caster_, sensors::sonarPose(X_WB), agent.robot_index,
                                 agent.streams[kSonar]));
  }
  const long depth_period =
      agent.role == MavRole::Active ? periods[kDepthActive] : periods[kDepthPassive];
  if (step % depth_period == 0) {
    publish(agent.depth->measure(*caster_, sensors::depthOpticalPose(X_WB), agent.robot_index,
                                 agent.streams[kDepthActive]));
  }
}

void Fleet::run(double seconds) {
  const long steps = std::lround(seconds * world_.params().physics_rate);
  for (long i = 0; i < steps; ++i) step();
}

}  // namespace ugvmav::robots
