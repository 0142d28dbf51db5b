#include "robots/fleet.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <set>
#include <stdexcept>

#include "robots/robot_config.hpp"
#include "sensors/camera.hpp"
#include "sensors/mounts.hpp"
#include "sensors/vision_marker_tracker.hpp"
#include "world/numeric.hpp"
#include "world/renderer.hpp"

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

using world::yawOf;

// How long a UGV's safety layer remembers its scans (its LRF sees only ahead: the memory covers
// its sides and back when it turns or reverses), s, and how far round it, m.
constexpr double kScanMemory = 1.5, kScanReach = 2.0;
// The rear memory (used while reversing): one point per cell of this size, m, kept while within
// kRearReach + kRearSlack m of the robot, from echoes within kRearReach m (the world's geometry
// does not move; other robots are not in it).
constexpr double kRearCell = 0.05, kRearReach = 4.0, kRearSlack = 1.0;
// A yielding UGV backs away from the robot it yields to while that one heads for it this close,
// m (its safety layer stops it about 0.8 m short).
constexpr double kMakeRoomDistance = 1.3;
// How far ahead of a MAV that makes room its hover point is moved sideways each step, m (it
// moves at the position controller's pace until it no longer yields; its safety layer limits it).
constexpr double kMakeRoomStep = 0.5;
// m: how far round a reversing UGV its team's map is searched for obstacles (it reverses at
// 0.2 m/s; this is several seconds of reversing and more than the dynamic window looks ahead).
constexpr double kMappedReach = 1.5;
// m: how far round a MAV its team's map is searched when it hears its sonar (10 times a second:
// at its 1 m/s, 0.1 m between two searches; its safety layer looks 0.15 s ahead).
constexpr double kMavMappedReach = 1.0;
// m: a trail point within this of the nearest one's distance from a trailing MAV, on another
// stretch of the trail, counts as passed as near it (trailTarget takes the latest such pass).
constexpr double kTrailPassTolerance = 0.25;
// A UGV its safety layer stops this close to its goal, m, has arrived.
constexpr double kArrivalReach = 0.4;

// The rear memory's cell (integer coordinates, kRearCell m cells) holding a world point (m).
std::pair<long, long> rearCellOf(const Eigen::Vector2d& point) {
  return {static_cast<long>(std::floor(point.x() / kRearCell)),
          static_cast<long>(std::floor(point.y() / kRearCell))};
}

// The part of a robot the other kind has not: its name in the message.
template <typename Part>
const Part& partOf(const Part* part, const AgentSpec& spec, const char* what) {
  if (part == nullptr)
    throw std::logic_error(
        fmt::format("{} has no {} (it is a {})", spec.name, what, world::toString(spec.kind)));
  return *part;
}

template <typename Part>
const Part* pointer(const std::optional<Part>& part) {
  return part ? &*part : nullptr;
}

}  // namespace

AgentSpec agentSpec(const world::Scene& scene, std::size_t index,
                    const sensors::SensorConfig& config) {
  const world::RobotSpec& robot = scene.robots.at(index);
  AgentSpec spec;
  spec.name = robot.name;
  spec.kind = robot.type;
  spec.robot_index = static_cast<int>(index);
  spec.start = robot.position;
  spec.start_yaw = robot.yaw;
  spec.partner = robot.partner;
  spec.sensors = config.forRobot(robot.name);
  spec.dimensions = world::robotDimensions(robot.type);
  return spec;
}

Agent::Agent(world::World& world, AgentSpec spec, const FleetParams& params, std::uint64_t seed)
    : spec_(std::move(spec)) {
  const sensors::SensorSet& set = spec_.sensors;
  if (spec_.kind == RobotKind::Ugv) {
    ugv_ = std::make_unique<UgvBody>(world, params.ugv, spec_.start, spec_.start_yaw,
                                     spec_.robot_index);
    streams_ = {world::Rng::stream(seed, spec_.name, "lrf"),
                world::Rng::stream(seed, spec_.name, "marker")};
    lrf_.emplace(set.lrf, streams_[kLrf]);
    marker_.emplace(set.marker);
    if (set.marker.model == sensors::MarkerModel::Vision)
      vision_marker_ = std::make_unique<sensors::VisionMarkerTracker>(set.marker, set.kinect);
    follower_ = std::make_unique<PathFollower>(params.follower, params.ugv.max_speed,
                                               params.ugv.max_turn_rate);
  } else {
    mav_ = std::make_unique<MavBody>(world, params.mav, spec_.start, spec_.start_yaw,
                                     spec_.robot_index,
                                     world::Rng::stream(seed, spec_.name, "thrust"));
    streams_ = {world::Rng::stream(seed, spec_.name, "sonar"),
                world::Rng::stream(seed, spec_.name, "depth")};
    sonar_.emplace(set.sonar, streams_[kSonar]);
    estimate_.emplace(params.drift, mav_->pose(), world::Rng::stream(seed, spec_.name, "drift"));
    depth_.emplace(set.depth);
  }
  state_.distance.add(pose().translation());
}

Agent::~Agent() = default;

Eigen::Isometry3d Agent::pose() const {
  return spec_.kind == RobotKind::Ugv ? ugv_->pose() : mav_->pose();
}

const UgvBody& Agent::ugvBody() const { return partOf(ugv_.get(), spec_, "UGV body"); }
const PathFollower& Agent::follower() const {
  return partOf(follower_.get(), spec_, "path follower");
}
const sensors::Lrf& Agent::lrf() const { return partOf(pointer(lrf_), spec_, "LRF"); }
const sensors::MarkerTracker& Agent::marker() const {
  return partOf(pointer(marker_), spec_, "marker tracker");
}
const MavBody& Agent::mavBody() const { return partOf(mav_.get(), spec_, "MAV body"); }
const MavPoseEstimate& Agent::estimate() const {
  return partOf(pointer(estimate_), spec_, "pose estimate");
}
const sensors::Sonar& Agent::sonar() const { return partOf(pointer(sonar_), spec_, "sonar"); }
const sensors::DepthSensor& Agent::depth() const {
  return partOf(pointer(depth_), spec_, "depth sensor");
}

void FleetParams::validate(double physics_rate, const sensors::SensorConfig& sensors,
                           const world::Scene& scene) const {
  ugv.validate();
  mav.validate();
  drift.validate();
  follower.validate();
  safety.validate();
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
    auto agent = std::make_unique<Agent>(world, agentSpec(scene, i, sensors), params_, scene.seed);
    const sensors::SensorSet& set = agent->spec().sensors;
    long* periods = &sensor_period_steps_[i * kSlots];
    if (agent->kind() == RobotKind::Ugv) {
      periods[kLrf] = periodSteps(physics_rate, set.lrf.rate, "lrf");
      periods[kMarker] = periodSteps(physics_rate, set.marker.rate, "marker");
    } else {
      periods[kSonar] = periodSteps(physics_rate, set.sonar.rate, "sonar");
      periods[kDepthActive] = periodSteps(physics_rate, set.depth.rate_active, "depth");
      periods[kDepthPassive] = periodSteps(physics_rate, set.depth.rate_passive, "depth");
    }
    trails_.push_back({agent->spec().start});
    agents_.push_back(std::move(agent));
    monitors_.emplace_back(static_cast<int>(i));
  }
  // The vision marker trackers' frames: one renderer for the fleet.
  const bool vision = std::any_of(agents_.begin(), agents_.end(), [](const auto& agent) {
    return agent->vision_marker_ != nullptr;
  });
  if (vision) {
    render_robots_ = sensors::renderRobots(scene, sensors, robotBodies());
    try {
      renderer_ = std::make_unique<world::Renderer>(scene);
    } catch (const world::RenderError& error) {
      throw std::runtime_error(std::string("sensors.marker.model: vision renders the Kinect "
                                           "frames, and no renderer could be made: ") +
                               error.what());
    }
  }
  // Partners from the scene: every MAV starts passive behind the UGV it names.
  for (std::size_t i = 0; i < agents_.size(); ++i) {
    Agent& mav = *agents_[i];
    if (mav.kind() != RobotKind::Mav) continue;
    const int ugv = find(mav.spec().partner);
    mav.state_.partner = ugv;
    agents_[static_cast<std::size_t>(ugv)]->state_.partner = static_cast<int>(i);
  }
  updateRayCasterBodies();
}

Fleet::~Fleet() = default;

int Fleet::find(const std::string& name) const {
  for (std::size_t i = 0; i < agents_.size(); ++i) {
    if (agents_[i]->name() == name) return static_cast<int>(i);
  }
  return -1;
}

void Fleet::driveTo(int agent, const std::vector<Eigen::Vector2d>& path) {
  Agent& ugv = *agents_.at(static_cast<std::size_t>(agent));
  if (ugv.kind() != RobotKind::Ugv) throw std::invalid_argument(ugv.name() + " is not a UGV");
  ugv.follower_->setPath(path, time());
}

void Fleet::flyTo(int agent, const std::vector<Eigen::Vector3d>& path) {
  Agent& mav = *agents_.at(static_cast<std::size_t>(agent));
  if (mav.kind() != RobotKind::Mav) throw std::invalid_argument(mav.name() + " is not a MAV");
  if (mav.state_.role == MavRole::Passive) {
    if (mav.state_.partner >= 0)
      agents_[static_cast<std::size_t>(mav.state_.partner)]->state_.partner = -1;
    mav.state_.partner = -1;
    mav.state_.role = MavRole::Active;
    transitions_.push_back({time(), mav.name(), MavRole::Passive, MavRole::Active, ""});
  }
  mav.state_.flight_path = path;
  mav.state_.flight_left = 0;
}

void Fleet::clearFlightPath(int agent) {
  Agent& mav = *agents_.at(static_cast<std::size_t>(agent));
  if (mav.kind() != RobotKind::Mav) throw std::invalid_argument(mav.name() + " is not a MAV");
  mav.state_.flight_path.clear();
}

void Fleet::joinPartner(int mav_index, int ugv_index,
                        const std::vector<Eigen::Vector3d>& approach) {
  Agent& mav = *agents_.at(static_cast<std::size_t>(mav_index));
  Agent& ugv = *agents_.at(static_cast<std::size_t>(ugv_index));
  if (mav.kind() != RobotKind::Mav || ugv.kind() != RobotKind::Ugv)
    throw std::invalid_argument("joinPartner takes a MAV and a UGV");
  if (ugv.state_.partner >= 0 && ugv.state_.partner != mav_index) {
    throw std::invalid_argument(ugv.name() + " is already followed by " +
                                agents_[static_cast<std::size_t>(ugv.state_.partner)]->name());
  }
  const MavRole before = mav.state_.role;
  mav.state_.role = MavRole::Passive;
  mav.state_.partner = ugv_index;
  ugv.state_.partner = mav_index;
  mav.state_.flight_path = approach;
  mav.state_.flight_left = 0;
  // The trail starts where the UGV is now: the MAV met it there.
  trails_[static_cast<std::size_t>(ugv_index)] = {ugv.ugv_->position()};
  transitions_.push_back({time(), mav.name(), before, MavRole::Passive, ugv.name()});
}

void Fleet::rejoinPartner(int mav_index, const std::vector<Eigen::Vector3d>& approach) {
  Agent& mav = *agents_.at(static_cast<std::size_t>(mav_index));
  if (mav.kind() != RobotKind::Mav || mav.state_.role != MavRole::Passive || mav.state_.partner < 0)
    throw std::invalid_argument(mav.name() + " is not a passive MAV with a UGV to rejoin");
  const Agent& ugv = *agents_[static_cast<std::size_t>(mav.state_.partner)];
  mav.state_.flight_path = approach;
  mav.state_.flight_left = 0;
  ++mav.state_.rejoins;
  trails_[static_cast<std::size_t>(mav.state_.partner)] = {ugv.ugv_->position()};
}

void Fleet::holdForFix(int mav_index, bool hold) {
  Agent& mav = *agents_.at(static_cast<std::size_t>(mav_index));
  if (mav.kind() != RobotKind::Mav) throw std::invalid_argument(mav.name() + " is not a MAV");
  mav.state_.held_for_fix = hold;
  if (hold) {
    mav.state_.flight_path.clear();
    mav.state_.flight_left = 0;
  }
}

void Fleet::countFetch(int mav_index) {
  Agent& mav = *agents_.at(static_cast<std::size_t>(mav_index));
  if (mav.kind() != RobotKind::Mav) throw std::invalid_argument(mav.name() + " is not a MAV");
  ++mav.state_.fetches;
}

void Fleet::onMeasurement(std::function<void(const Measurement&)> observer) {
  observers_.push_back(std::move(observer));
}

void Fleet::setMappedObstacles(MappedObstacles source) { mapped_obstacles_ = std::move(source); }

double Fleet::time() const { return world_.simTime(); }

std::vector<world::RobotBody> Fleet::robotBodies() const {
  std::vector<world::RobotBody> bodies;
  for (const auto& agent : agents_) {
    bodies.push_back(rayBody(agent->kind(), agent->pose(), agent->spec().dimensions.radius,
                             agent->spec().dimensions.height));
  }
  return bodies;
}

void Fleet::updateRayCasterBodies() { caster_->setRobotBodies(robotBodies()); }

Eigen::Vector3d Fleet::trailTarget(const Agent& mav) const {
  const double altitude = mav.mav_->params().flight_altitude;
  const Eigen::Vector3d here = mav.pose().translation();
  if (mav.state_.partner < 0) return Eigen::Vector3d(here.x(), here.y(), altitude);
  // Walk back along the UGV's own path (its trail, then its current position): the MAV goes
  // where the UGV has been, so it does not cut a corner into a wall. Its target is the point the
  // trail distance behind the UGV, or, when the MAV has fallen further behind, the point a short
  // lookahead ahead of its own place on the trail (it follows the trail instead of a chord).
  const auto& trail = trails_[static_cast<std::size_t>(mav.state_.partner)];
  Eigen::Vector2d ahead = agents_[static_cast<std::size_t>(mav.state_.partner)]->ugv_->position();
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
  // Where the UGV turned back and passed the MAV again (out of a dead end, a room it only looked
  // into), the MAV's place on the trail is that later pass: of the points about as near it as
  // the nearest, one on another stretch of the trail (more arc before the nearest than the
  // distances allow on one stretch), the latest.
  const double near_enough = nearest + kTrailPassTolerance;
  for (const auto& [at, point] : walked) {
    if (at >= nearest_arc - 2.0 * near_enough) break;
    if ((point - position).norm() <= near_enough) {
      nearest_arc = at;
      break;
    }
  }
  if (arc < params_.trail_distance) {
    // The UGV has not gone far enough yet: take off and wait where the MAV is.
    return Eigen::Vector3d(here.x(), here.y(), altitude);
  }
  // Never back along the trail from its place: a MAV its UGV came back to (nearer along the
  // trail than trail_distance) hovers where it is until the UGV is trail_distance on.
  if (nearest_arc < params_.trail_distance) return Eigen::Vector3d(here.x(), here.y(), altitude);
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

Eigen::Vector3d Fleet::nextPoint(const Agent& mav) const {
  return !mav.state_.flight_path.empty() ? mav.state_.flight_path.front() : trailTarget(mav);
}

int Fleet::mustYield(std::size_t i) const {
  const Agent& agent = *agents_[i];
  const Eigen::Vector3d here = agent.pose().translation();
  for (std::size_t j = 0; j < i; ++j) {
    const Agent& other = *agents_[j];
    if (other.kind() != agent.kind()) continue;
    const Eigen::Vector3d there = other.pose().translation();
    if (agent.kind() == RobotKind::Ugv) {
      const Eigen::Vector2d offset = (there - here).head<2>();
      const Eigen::Vector2d heading(std::cos(agent.ugv_->yaw()), std::sin(agent.ugv_->yaw()));
      const bool moving = other.follower_->status() == FollowStatus::Following ||
                          other.follower_->status() == FollowStatus::BackingOff;
      if (moving && offset.norm() < params_.yield_distance && offset.dot(heading) > 0.0)
        return static_cast<int>(j);
    } else if (agent.kind() == RobotKind::Mav && (there - here).norm() < params_.mav_separation) {
      // A MAV holds while a MAV of higher priority is close and ahead on its way (an active one
      // towards its next waypoint, a passive one towards its trail point).
      const Eigen::Vector2d way = (nextPoint(agent) - here).head<2>();
      if (way.norm() > 0.05 && way.dot((there - here).head<2>()) > 0.0) return static_cast<int>(j);
    }
  }
  return -1;
}

Eigen::Vector2d Fleet::makeRoom(std::size_t i, std::size_t j) const {
  const Agent& agent = *agents_[i];
  const Agent& other = *agents_[j];
  const Eigen::Vector3d there = other.pose().translation();
  const Eigen::Vector2d way = (nextPoint(other) - there).head<2>();
  const Eigen::Vector2d to_me = (agent.pose().translation() - there).head<2>();
  // Only in its way: close, and ahead of it on its way to its next point.
  if (way.norm() < 0.05 || to_me.norm() >= kMakeRoomDistance || way.dot(to_me) <= 0.0)
    return Eigen::Vector2d::Zero();
  const Eigen::Vector2d along = way.normalized();
  Eigen::Vector2d side(-along.y(), along.x());  // its left
  if (side.dot(to_me) < 0.0) side = -side;      // the side of its line this MAV is on
  return kMakeRoomStep * side;
}

namespace {

// Seconds since `since`, and `since` moved to now.
double lap(std::chrono::steady_clock::time_point& since) {
  const auto now = std::chrono::steady_clock::now();
  const double seconds = std::chrono::duration<double>(now - since).count();
  since = now;
  return seconds;
}

}  // namespace

void Fleet::step() {
  const double dt = 1.0 / world_.params().physics_rate;
  auto clock = std::chrono::steady_clock::now();
  for (std::size_t i = 0; i < agents_.size(); ++i) {
    Agent* agent = agents_[i].get();
    AgentState& state = agent->state_;
    // Traffic: wait for a robot of higher priority; past the wait limit, give up (stuck).
    const bool busy = agent->kind() == RobotKind::Ugv
                          ? agent->follower_->status() == FollowStatus::Following
                          : !state.flight_path.empty() || state.role == MavRole::Passive;
    const int yield_to = busy && !agent->external_ && !agent->real_ ? mustYield(i) : -1;
    const bool yielding = yield_to >= 0;
    agent->yielding_to_ = yield_to;
    if (yielding) {
      if (state.waiting_since < 0.0) {
        state.waiting_since = time();
        ++state.yields;
      }
      state.waited += dt;
      if (time() - state.waiting_since > params_.wait_limit) {
        if (agent->kind() == RobotKind::Ugv) agent->follower_->giveUp();
        state.flight_path.clear();
        state.waiting_since = -1.0;
      }
    } else {
      state.waiting_since = -1.0;
    }
    if (agent->kind() == RobotKind::Ugv) {
      DriveCommand command;
      if (agent->real_) {
        // A real robot stands where its odometry put it (placeReal); the follower keeps track
        // of the planner's path from there (arrival, lack of progress).
        agent->follower_->update(agent->ugv_->position(), agent->ugv_->yaw(), time());
      } else if (yielding) {
        agent->follower_->hold(time());
        // Yielding in the way of the robot it yields to (close by and coming on, e.g. head-on
        // in a doorway): back away to make room, as far as its own safety layer lets it.
        const Agent& other = *agents_[static_cast<std::size_t>(yield_to)];
        const Eigen::Vector2d offset =
            (other.pose().translation() - agent->pose().translation()).head<2>();
        const Eigen::Vector2d heading(std::cos(other.ugv_->yaw()), std::sin(other.ugv_->yaw()));
        if (offset.norm() < kMakeRoomDistance && heading.dot(offset) < 0.0)
          command = safeCommand(i, DriveCommand{-params_.follower.backoff_speed, 0.0});
      } else if (agent->external_) {
        // The follower keeps track of the planner's path (its command is not used).
        agent->follower_->update(agent->ugv_->position(), agent->ugv_->yaw(), time());
        command = safeCommand(i, agent->external_command_);
      } else {
        command = safeCommand(
            i, agent->follower_->update(agent->ugv_->position(), agent->ugv_->yaw(), time()));
      }
      // A path given up (no progress, blocked, waited too long): the planner re-routes it.
      const FollowStatus status = agent->follower_->status();
      if (status == FollowStatus::Stuck && agent->last_status_ != FollowStatus::Stuck)
        ++state.reroutes;
      agent->last_status_ = status;
      if (!agent->real_) {
        agent->ugv_->command(command.speed, command.turn_rate);
        agent->ugv_->applyControl(dt);
      }
      continue;
    }
    if (!agent->real_) limitMav(i);
    // Yielding, or held for a fix (its estimate too uncertain to fly by): it stops and hovers
    // where it comes to rest.
    if (yielding || (state.held_for_fix && !agent->real_ && !agent->external_)) {
      state.flight_best_time = time();  // waiting on purpose is not a lack of progress
      Eigen::Vector3d hold = agent->pose().translation();
      if (yielding) hold.head<2>() += makeRoom(i, static_cast<std::size_t>(yield_to));
      agent->mav_->setTarget(hold, yawOf(agent->pose()));
      agent->mav_->applyControl(dt);
      continue;
    }
    MavBody& mav = *agent->mav_;
    if (!state.flight_path.empty()) {
      const Eigen::Vector3d here = mav.pose().translation();
      while (state.flight_path.size() > 1 &&
             (state.flight_path.front() - here).norm() < params_.waypoint_radius) {
        state.flight_path.erase(state.flight_path.begin());
      }
      // A passive MAV's approach ends at its last waypoint; then it trails its UGV.
      if (state.role == MavRole::Passive && state.flight_path.size() == 1 &&
          (state.flight_path.front() - here).norm() < params_.waypoint_radius)
        state.flight_path.clear();
    }
    if (!state.flight_path.empty()) {
      // Pressed against something it cannot pass (a wall its drifting estimate put it into):
      // no progress towards the waypoint for the stuck time ends the flight.
      const double distance = (state.flight_path.front() - mav.pose().translation()).norm();
      if (state.flight_path.size() != state.flight_left ||
          distance < state.flight_best - params_.follower.progress) {
        state.flight_left = state.flight_path.size();
        state.flight_best = distance;
        state.flight_best_time = time();
      } else if (time() - state.flight_best_time > params_.follower.stuck_time) {
        state.flight_path.clear();
        state.flight_left = 0;
        mav.stop();
        ++state.reroutes;
      }
    }
    if (agent->real_) {
      // A real MAV hovers where its odometry put it (placeReal holds it there); its waypoints are
      // ticked off above as it passes them.
    } else if (agent->external_) {
      // Asked a velocity from outside: the position controller is given the point that makes it
      // ask exactly that velocity (clamped to the MAV's limits; the safety caps still apply),
      // and a heading that turns at the asked rate.
      const MavParams& limits = mav.params();
      const FlightCommand& asked = agent->external_flight_;
      const double yaw = yawOf(mav.pose());
      Eigen::Vector3d velocity = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * asked.velocity;
      const double horizontal = velocity.head<2>().norm();
      if (horizontal > limits.max_speed) velocity.head<2>() *= limits.max_speed / horizontal;
      velocity.z() =
          std::clamp(velocity.z(), -limits.max_vertical_speed, limits.max_vertical_speed);
      agent->external_yaw_ += std::clamp(asked.yaw_rate, -kMaxMavYawRate, kMaxMavYawRate) * dt;
      mav.setTarget(mav.pose().translation() + velocity / limits.position_gain,
                    agent->external_yaw_);
    } else if (!state.flight_path.empty()) {
      mav.setTarget(state.flight_path.front(), yawOf(mav.pose()));
    } else if (state.role == MavRole::Passive) {
      mav.setTarget(trailTarget(*agent), yawOf(mav.pose()));
    }
    mav.applyControl(dt);
    noteHeldBack(*agent, mav.heldBack());
  }
  timing_.control += lap(clock);
  world_.step(1);
  // The ray caster's robot bodies only matter when a sensor casts: they are moved then (each
  // move rebuilds the top-level BVH, and sensors fire at most every 20th step).
  const long step_now = world_.stepCount();
  bool casting = false;
  for (std::size_t i = 0; i < agents_.size() && !casting; ++i) {
    if (agents_[i]->real_) continue;  // measures nothing here
    const long* periods = &sensor_period_steps_[i * kSlots];
    for (int slot = 0; slot < kSlots && !casting; ++slot)
      casting = periods[slot] > 0 && step_now % periods[slot] == 0;
  }
  if (casting) updateRayCasterBodies();
  for (std::size_t i = 0; i < agents_.size(); ++i) {
    Agent& agent = *agents_[i];
    const Eigen::Vector3d position = agent.pose().translation();
    agent.state_.distance.add(position);
    if (agent.kind() == RobotKind::Ugv && (position.head<2>() - trails_[i].back()).norm() >= 0.05)
      trails_[i].push_back(position.head<2>());
    if (agent.kind() == RobotKind::Mav && position.z() > 0.2) agent.state_.flight_time += dt;
    // A real MAV's estimate is what it reports (placeReal).
    if (agent.kind() == RobotKind::Mav && !agent.real_) agent.estimate_->update(agent.pose());
    for (const CollisionEvent& event : monitors_[i].update(world_, time())) {
      collisions_.push_back(event);
      ++agent.state_.collisions;
      if (agent.kind() == RobotKind::Ugv) {
        agent.ugv_->stop();
        agent.follower_->setPath({}, time());  // the planner chooses again
      } else {
        agent.mav_->stop();
        agent.state_.flight_path.clear();
      }
    }
  }
  timing_.physics += lap(clock);
  fireSensors();
}


void Fleet::rememberScan(Agent& agent, const sensors::LaserScan& scan,
                         const Eigen::Isometry3d& X_WS, double stamp) {
  // Echoes of static geometry only (other robots are known by their positions), no misses:
  // those within kScanReach for the recent scans, within kRearReach for the rear memory.
  std::vector<Eigen::Vector2d> points, far_points;
  for (std::size_t k = 0; k < scan.ranges.size(); ++k) {
    const double range = scan.ranges[k];
    if (range >= scan.range_max || range > kRearReach ||
        (k < scan.robot_hit.size() && scan.robot_hit[k] >= 0))
      continue;
    const double angle = scan.angle_min + static_cast<double>(k) * scan.angle_increment;
    const Eigen::Vector3d point =
        X_WS * Eigen::Vector3d(range * std::cos(angle), range * std::sin(angle), 0.0);
    (range <= kScanReach ? points : far_points).push_back(point.head<2>());
  }
  auto& memory = agent.recent_scans_;
  memory.erase(std::remove_if(memory.begin(), memory.end(),
                              [&](const auto& entry) { return stamp - entry.first > kScanMemory; }),
               memory.end());
  // The rear memory: the points within reach of the robot, the first one seen in each cell.
  const Eigen::Vector2d here = X_WS.translation().head<2>();
  auto& rear = agent.rear_points_;
  auto& cells = agent.rear_cells_;
  rear.erase(std::remove_if(rear.begin(), rear.end(),
                            [&](const Eigen::Vector2d& point) {
                              if ((point - here).norm() <= kRearReach + kRearSlack) return false;
                              cells.erase(rearCellOf(point));
                              return true;
                            }),
             rear.end());
  for (const auto* list : {&points, &far_points}) {
    for (const Eigen::Vector2d& point : *list) {
      if (cells.insert(rearCellOf(point)).second) rear.push_back(point);
    }
  }
  std::vector<Obstacle> recent;
  recent.reserve(points.size());
  for (const Eigen::Vector2d& point : points) recent.push_back({point, 0.0});
  memory.emplace_back(stamp, ObstacleIndex(std::move(recent)));
}

std::vector<Obstacle> Fleet::robotObstacles(std::size_t i) const {
  const Agent& agent = *agents_[i];
  std::vector<Obstacle> obstacles;
  const Eigen::Vector3d here = agent.pose().translation();
  for (std::size_t j = 0; j < agents_.size(); ++j) {
    if (j == i) continue;
    const Agent& other = *agents_[j];
    const Eigen::Vector3d there = other.pose().translation();
    // Robots that share a height band: UGVs with UGVs and landed MAVs; MAVs in the air with MAVs.
    const bool ugv_band = agent.kind() == RobotKind::Ugv
                              ? (other.kind() == RobotKind::Ugv || there.z() < 0.8)
                              : (other.kind() == RobotKind::Mav && std::abs(there.z() - here.z()) < 0.35);
    if (!ugv_band) continue;
    obstacles.push_back({there.head<2>(), other.spec().dimensions.radius + params_.safety.robot_margin});
  }
  return obstacles;
}

std::vector<Obstacle> Fleet::rearObstacles(std::size_t i, double reach) const {
  const Agent& agent = *agents_[i];
  const Eigen::Vector3d here = agent.pose().translation();
  const Eigen::Vector2d centre = agent.ugv_->position();
  // Those a hair beyond reach are kept too (the safety layer's own test is the exact one); the
  // list keeps its order.
  const double kept = reach + 1e-6;
  std::vector<Obstacle> obstacles;
  for (const Eigen::Vector2d& point : agent.rear_points_) {
    if ((point - centre).norm() <= kept) obstacles.push_back({point, 0.0});
  }
  if (mapped_obstacles_) {
    // Only what its own memory has no echo of (within two of its cells): where it has one, the
    // echo is the surface (the map's cells are coarser and would stop it short of it).
    for (const Obstacle& cell :
         mapped_obstacles_(static_cast<int>(i), here.head<2>(), std::min(kMappedReach, kept))) {
      if ((cell.centre - centre).norm() > kept) continue;
      const auto [column, row] = rearCellOf(cell.centre);
      bool echoed = false;
      for (long dy = -2; dy <= 2 && !echoed; ++dy) {
        for (long dx = -2; dx <= 2 && !echoed; ++dx)
          echoed = agent.rear_cells_.count({column + dx, row + dy}) > 0;
      }
      if (!echoed) obstacles.push_back(cell);
    }
  }
  return obstacles;
}

void Fleet::noteHeldBack(Agent& agent, bool held) {
  // One stop is one episode: holds less than a second apart (a robot edging past a door frame
  // is stopped and let go many times a second) count once.
  if (held && time() - agent.last_held_ > 1.0) ++agent.state_.safety_stops;
  if (held && agent.held_since_ < 0.0) agent.held_since_ = time();
  if (!held) agent.held_since_ = -1.0;
  if (held) agent.last_held_ = time();
  agent.held_back_ = held;
}

DriveCommand Fleet::safeCommand(std::size_t i, const DriveCommand& wanted) {
  Agent& agent = *agents_[i];
  const ObstacleIndex robots(robotObstacles(i));
  const ObstacleIndex rear(
      wanted.speed < 0.0
          ? rearObstacles(
                i, ugvSafetyReach(wanted.speed, agent.spec().dimensions.radius, params_.safety))
          : std::vector<Obstacle>{});
  // The other robots, the recent scans oldest first, the rear memory: one list in this order.
  std::vector<const ObstacleIndex*> sets;
  sets.reserve(agent.recent_scans_.size() + 2);
  sets.push_back(&robots);
  for (const auto& entry : agent.recent_scans_) sets.push_back(&entry.second);
  sets.push_back(&rear);
  const SafeDrive safe = safeUgvCommand(wanted.speed, wanted.turn_rate, agent.ugv_->position(),
                                        agent.ugv_->yaw(), agent.spec().dimensions.radius, sets,
                                        params_.safety, agent.ugv_->params().max_turn_rate);
  noteHeldBack(agent, safe.stopped);
  // Stopped short of an obstacle next to its goal (a frontier target close to a wall): it has
  // arrived as far as it safely can.
  PathFollower& follower = *agent.follower_;
  if (safe.stopped && wanted.speed > 0.0 && follower.status() == FollowStatus::Following &&
      (follower.goal() - agent.ugv_->position()).norm() < kArrivalReach)
    follower.acceptArrival();
  // Held too long: its path is blocked; it gives the path up and the planner re-routes it. Not
  // while a robot yields to it: that one is making room.
  const bool made_room = std::any_of(agents_.begin(), agents_.end(), [&](const auto& other) {
    return other->yielding_to_ == static_cast<int>(i);
  });
  if (made_room && agent.held_since_ >= 0.0) agent.held_since_ = time();
  if (safe.stopped && follower.status() == FollowStatus::Following &&
      time() - agent.held_since_ >= params_.safety.blocked_time)
    follower.giveUp();
  return DriveCommand{safe.speed, safe.turn_rate};
}

void Fleet::limitMav(std::size_t i) {
  Agent& agent = *agents_[i];
  MavBody& mav = *agent.mav_;
  if (!params_.safety.enabled) return;
  const Eigen::Vector3d here = mav.pose().translation();
  static const std::vector<double> kNoRanges;
  const std::vector<double>& ranges = agent.last_sonar_ ? agent.last_sonar_->ranges : kNoRanges;
  const double range_max = agent.last_sonar_ ? agent.last_sonar_->range_max : 0.0;
  const double uncertainty = params_.drift.enabled
                                 ? params_.drift.position_walk *
                                       std::sqrt(agent.estimate_->distanceSinceFix())
                                 : 0.0;
  // Landed or taking off, the MAV climbs straight up: no horizontal motion until it is at half
  // its flight altitude, where its sonar ring sees what stands round it (a passive MAV set off
  // towards its UGV's trail while climbing touched door frames it could not yet hear).
  if (here.z() < 0.5 * mav.params().flight_altitude) {
    mav.setVelocityLimits({{Eigen::Vector2d::UnitX(), 0.0},
                           {-Eigen::Vector2d::UnitX(), 0.0},
                           {Eigen::Vector2d::UnitY(), 0.0},
                           {-Eigen::Vector2d::UnitY(), 0.0}});
    return;
  }
  // What its team mapped that it cannot fly over, where its ring does not hear (between two
  // beams), relative to its estimate now.
  std::vector<Eigen::Vector2d> mapped;
  const Eigen::Vector2d estimate = agent.estimate_->pose().translation().head<2>();
  const double beam_width = agent.sonar_ ? agent.sonar_->params().beam_width : 0.0;
  for (const Eigen::Vector2d& cell : agent.mapped_near_) {
    const Eigen::Vector2d offset = cell - estimate;
    if (inBlindSector(offset, agent.sonar_caps_, beam_width))
      mapped.push_back(here.head<2>() + offset);
  }
  mav.setVelocityLimits(mavVelocityLimits(ranges, agent.sonar_caps_, range_max, robotObstacles(i),
                                          here.head<2>(), mav.velocity().head<2>(),
                                          agent.spec().dimensions.radius, uncertainty,
                                          params_.safety, mapped));
}

Fleet::SensorOutput Fleet::measureSensors(Agent& agent, int index) const {
  // Only what the agent's own sensors see of the world as it is now, drawn from its own streams:
  // agents measure independently of each other (and may do so at once).
  const long step = world_.stepCount();
  const long* periods = &sensor_period_steps_[static_cast<std::size_t>(index) * kSlots];
  const Eigen::Isometry3d X_WB = agent.pose();
  SensorOutput output;
  if (agent.kind() == RobotKind::Ugv) {
    if (step % periods[kLrf] == 0) {
      output.X_WS = sensors::lrfPose(X_WB, agent.lrf_->params());
      output.scan =
          agent.lrf_->measure(*caster_, output.X_WS, agent.spec_.robot_index, agent.streams_[kLrf]);
    }
    if (step % periods[kMarker] == 0) {
      int marker_id = 0;
      for (std::size_t j = 0; j < agents_.size(); ++j) {
        const Agent& other = *agents_[j];
        if (other.kind() != RobotKind::Mav) continue;
        const Eigen::Isometry3d X_WM = other.pose();
        if (agent.vision_marker_) {
          if (rendered_step_ != step) {
            // The robots where they are now (their markers as set up).
            std::vector<world::RenderRobot> robots = render_robots_;
            const std::vector<world::RobotBody> bodies = robotBodies();
            for (std::size_t k = 0; k < robots.size(); ++k) robots[k].body = bodies[k];
            renderer_->setRobots(robots);
            rendered_step_ = step;
          }
          output.detections.emplace_back(
              j, agent.vision_marker_->measure(*renderer_, X_WB.translation().head<2>(),
                                               agent.spec_.robot_index, sensors::markerCenter(X_WM),
                                               marker_id++, agent.streams_[kMarker]));
          continue;
        }
        output.detections.emplace_back(
            j, agent.marker_->measure(*caster_, X_WB.translation().head<2>(),
                                      agent.spec_.robot_index, sensors::markerCenter(X_WM),
                                      yawOf(X_WM), marker_id++, agent.streams_[kMarker]));
      }
    }
    return output;
  }
  if (step % periods[kSonar] == 0) {
    output.sonar = agent.sonar_->measure(*caster_, sensors::sonarPose(X_WB),
                                         agent.spec_.robot_index, agent.streams_[kSonar]);
  }
  const long depth_period =
      agent.state_.role == MavRole::Active ? periods[kDepthActive] : periods[kDepthPassive];
  if (step % depth_period == 0) {
    output.depth = agent.depth_->measure(*caster_, sensors::depthOpticalPose(X_WB),
                                         agent.spec_.robot_index, agent.streams_[kDepthActive]);
  }
  return output;
}

void Fleet::publishSensors(Agent& agent, int index, SensorOutput output) {
  const double stamp = time();
  auto publish = [&](auto data) {
    auto clock = std::chrono::steady_clock::now();
    Measurement measurement;
    measurement.stamp = stamp;
    measurement.agent = index;
    measurement.data = std::move(data);
    for (const auto& observer : observers_) observer(measurement);
    timing_.observers[measurement.data.index()] += lap(clock);
  };
  if (output.scan) {
    rememberScan(agent, *output.scan, output.X_WS, stamp);
    publish(std::move(*output.scan));
  }
  for (auto& [j, detection] : output.detections) {
    // A detection fixes the MAV's own pose estimate through Eq. 12; not a real MAV's (its body
    // stands where its estimate put it: the detection would only confirm the estimate).
    Agent& other = *agents_[j];
    if (detection.detected && !other.real_) {
      other.estimate_->correct(bodyPoseFromMarker(detection, other.spec().dimensions.height));
      ++other.state_.marker_fixes;
    }
    publish(detection);
  }
  if (output.sonar) {
    agent.last_sonar_ = std::move(output.sonar);
    agent.sonar_caps_ = sonarCapDirections(agent.last_sonar_->angles,
                                           agent.sonar_ ? agent.sonar_->params().beam_width : 0.0);
    // What its team mapped round it (the safety layer keeps clear of it between the beams).
    agent.mapped_near_.clear();
    if (mapped_obstacles_ && params_.safety.enabled) {
      for (const Obstacle& cell : mapped_obstacles_(
               index, agent.estimate_->pose().translation().head<2>(), kMavMappedReach))
        agent.mapped_near_.push_back(cell.centre);
    }
    publish(*agent.last_sonar_);
  }
  if (output.depth) publish(std::move(*output.depth));
}

void Fleet::fireSensors() {
  // The agents' sensors measure in parallel; what they measured is then used and published in
  // agent order, as if each had measured in turn (the same results on any number of threads).
  std::vector<SensorOutput> outputs(agents_.size());
  std::vector<std::size_t> due;  // agents with a sensor due this step
  const long step = world_.stepCount();
  for (std::size_t i = 0; i < agents_.size(); ++i) {
    if (agents_[i]->real_) continue;  // its data come from the robot (publishReal)
    const long* periods = &sensor_period_steps_[i * kSlots];
    bool any = false;
    for (int slot = 0; slot < kSlots && !any; ++slot)
      any = periods[slot] > 0 && step % periods[slot] == 0;
    if (any) due.push_back(i);
  }
  // A UGV whose vision marker tracker renders measures here, on the stepping thread (the
  // renderer's GL context is current on it); the others on the pool.
  std::vector<std::size_t> without_vision;
  if (renderer_)
    for (const std::size_t i : due)
      if (agents_[i]->vision_marker_ == nullptr) without_vision.push_back(i);
  const std::vector<std::size_t>& pooled = renderer_ ? without_vision : due;
  auto clock = std::chrono::steady_clock::now();
  auto measure = [&](std::size_t k) {
    const std::size_t i = pooled[k];
    outputs[i] = measureSensors(*agents_[i], static_cast<int>(i));
  };
  if (pool_ && pooled.size() > 1) {
    pool_->parallelFor(pooled.size(), measure);
  } else {
    for (std::size_t k = 0; k < pooled.size(); ++k) measure(k);
  }
  if (renderer_)
    for (const std::size_t i : due)
      if (agents_[i]->vision_marker_ != nullptr)
        outputs[i] = measureSensors(*agents_[i], static_cast<int>(i));
  timing_.sensing += lap(clock);
  for (const std::size_t i : due)
    publishSensors(*agents_[i], static_cast<int>(i), std::move(outputs[i]));
}

void Fleet::driveExternally(std::size_t index) {
  Agent& agent = *agents_.at(index);
  if (agent.real_)
    throw std::invalid_argument(agent.name() + ": a real robot cannot also be driven externally");
  agent.external_ = true;
  agent.external_command_ = DriveCommand{};
  agent.external_flight_ = FlightCommand{};
  agent.external_yaw_ = yawOf(agent.pose());
}

void Fleet::commandFlight(std::size_t index, const FlightCommand& command) {
  Agent& agent = *agents_.at(index);
  if (!agent.external_ || agent.kind() != RobotKind::Mav)
    throw std::logic_error(agent.name() + ": commandFlight on a MAV not driven from outside");
  agent.external_flight_ = command;
}

void Fleet::makeReal(std::size_t index) {
  Agent& agent = *agents_.at(index);
  if (agent.external_)
    throw std::invalid_argument(agent.name() + ": a real robot cannot also be driven externally");
  agent.real_ = true;
  if (agent.kind() == RobotKind::Ugv) {
    agent.ugv_->stop();
  } else {
    agent.mav_->place(agent.pose());  // it stands where it is until its odometry comes
    agent.estimate_->place(agent.pose());
    agent.mav_->setVelocityLimits({});
  }
}

void Fleet::placeReal(std::size_t index, const Eigen::Isometry3d& X_WB) {
  Agent& agent = *agents_.at(index);
  if (!agent.real_) throw std::logic_error(agent.name() + ": placeReal on a simulated robot");
  if (agent.kind() == RobotKind::Ugv) {
    agent.ugv_->place(X_WB.translation().head<2>(), yawOf(X_WB));
    return;
  }
  agent.mav_->place(X_WB);
  agent.estimate_->place(X_WB);
}

std::optional<Eigen::Vector3d> Fleet::flightGoal(std::size_t index) const {
  const Agent& agent = *agents_.at(index);
  if (agent.kind() != RobotKind::Mav)
    throw std::logic_error(agent.name() + ": flightGoal of a UGV");
  if (!agent.state_.flight_path.empty()) return agent.state_.flight_path.back();
  if (agent.state_.role == MavRole::Passive) return trailTarget(agent);
  return std::nullopt;
}

void Fleet::publishReal(const Measurement& measurement) {
  const Agent& agent = *agents_.at(static_cast<std::size_t>(measurement.agent));
  if (!agent.real_) throw std::logic_error(agent.name() + ": publishReal for a simulated robot");
  if (const auto* detection = std::get_if<sensors::MarkerDetection>(&measurement.data)) {
    // A real UGV's detection fixes the MAV of that marker id (the id-th MAV) through Eq. 12,
    // as a simulated UGV's does.
    int id = 0;
    for (const auto& other : agents_) {
      if (other->kind() != RobotKind::Mav) continue;
      if (id++ != detection->id || !detection->detected) continue;
      other->estimate_->correct(bodyPoseFromMarker(*detection, other->spec().dimensions.height));
      ++other->state_.marker_fixes;
    }
  }
  for (const auto& observer : observers_) observer(measurement);
}

void Fleet::commandExternal(std::size_t index, const DriveCommand& command) {
  Agent& agent = *agents_.at(index);
  if (!agent.external_ || agent.kind() != RobotKind::Ugv)
    throw std::logic_error(agent.name() + ": commandExternal on a robot not driven from outside");
  agent.external_command_ = command;
}

void Fleet::setThreads(int threads) {
  if (threads < 1) throw std::invalid_argument("Fleet::setThreads: threads must be at least 1");
  if (threads == 1) {
    pool_.reset();
  } else if (!pool_ || pool_->threads() != threads) {
    pool_ = std::make_unique<world::ThreadPool>(threads);
  }
}

int Fleet::threads() const { return pool_ ? pool_->threads() : 1; }

void Fleet::run(double seconds) {
  const long steps = std::lround(seconds * world_.params().physics_rate);
  for (long i = 0; i < steps; ++i) step();
}

}  // namespace ugvmav::robots
