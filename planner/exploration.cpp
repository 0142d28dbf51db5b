#include "planner/exploration.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "planner/camera_aerial_source.hpp"
#include "planner/dispatch.hpp"
#include "sensors/mounts.hpp"
#include "world/numeric.hpp"
#include "world/thread_pool.hpp"

namespace ugvmav::planner {
namespace {

// An iteration less than this after one that held a long trip back (s of simulation) holds
// nothing back: the others' trips came to nothing (each arrived at once), and holding again
// would plan every step without the simulation moving on.
constexpr double kHoldAgainAfter = 0.1;

// The targets left when the run ended: dropped after failures (from `merged`, every team's map
// merged), unreachable, and, unless it completed, the candidates still open.
std::vector<LeftoverTarget> leftoverTargets(const TeamMap& merged, const FrontierSet& last,
                                            bool completed) {
  std::vector<LeftoverTarget> leftover;
  for (const DroppedTarget& dropped : merged.dropped())
    leftover.push_back(LeftoverTarget{dropped.kind, dropped.position, 0.0, dropped.reason});
  for (const Candidate& candidate : last.unreachable_targets) {
    leftover.push_back(LeftoverTarget{candidate.kind, candidate.position, candidate.gain,
                                      "unreachable: no MAV can get there"});
  }
  if (!completed) {
    for (const Candidate& candidate : last.all()) {
      leftover.push_back(LeftoverTarget{candidate.kind, candidate.position, candidate.gain,
                                        "not explored when the run ended"});
    }
  }
  return leftover;
}

}  // namespace

const char* toString(StopReason reason) {
  switch (reason) {
    case StopReason::Completed:
      return "completed";
    case StopReason::Exhausted:
      return "exhausted";
    case StopReason::TimeLimit:
      return "time_limit";
    case StopReason::Interrupted:
      return "interrupted";
  }
  return "?";
}

Exploration::Exploration(world::Scene scene, const sensors::SensorConfig& sensors,
                         const PlannerConfig& config, const robots::FleetParams& fleet_params,
                         world::RayCasterBackend backend)
    : scene_(std::move(scene)), sensors_(sensors), config_(config), fleet_params_(fleet_params) {
  config_.mapping = mappingForSensors(config_.mapping, sensors_);
  config_.exploration.validate();
  config_.mapping.validate();
  config_.planning.validate();
  config_.ip.validate();
  config_.teams.validate();

  world_ = std::make_unique<world::World>(scene_);
  fleet_ = std::make_unique<robots::Fleet>(*world_, sensors_, backend, fleet_params_);
  auto map = std::make_unique<TeamMap>(scene_, config_.mapping,
                                       world::Rng::stream(scene_.seed, "team", "pose_noise"));
  const std::size_t agents = fleet_->agents().size();
  std::vector<int> partners;
  for (std::size_t i = 0; i < agents; ++i) partners.push_back(fleet_->agents()[i]->state().partner);
  tasks_.resize(agents);
  rejoin_tried_.assign(agents, -std::numeric_limits<double>::infinity());
  idle_steps_.assign(agents, 0);
  free_since_.assign(agents, -1.0);
  continuation_.assign(agents, std::nullopt);
  fetcher_.assign(agents, -1);
  fetch_ended_.assign(agents, -std::numeric_limits<double>::infinity());
  lost_.assign(agents, 0);
  // The truth F and A over the map's cells.
  const OccupancyGrid& grid = map->grid();
  const world::GroundTruth truth =
      TeamMap::truthFor(scene_, grid, sensors::groundTruthParams(sensors_, grid.resolution()));
  const std::size_t cells =
      static_cast<std::size_t>(grid.width()) * static_cast<std::size_t>(grid.height());
  std::vector<char> free_floor(cells, 0), elevated(cells, 0);
  for (int row = 0; row < grid.height(); ++row) {
    for (int column = 0; column < grid.width(); ++column) {
      const std::size_t i = static_cast<std::size_t>(row) * grid.width() + column;
      free_floor[i] = truth.freeFloor(column, row);
      elevated[i] = truth.elevated(column, row);
    }
  }
  recorder_ = std::make_unique<RunRecorder>(std::move(free_floor), std::move(elevated), agents);
  teams_ = std::make_unique<TeamManager>(std::move(map), partners);
  if (config_.mapping.aerial_source == AerialSource::Camera) {
    try {
      camera_source_ = std::make_unique<CameraAerialSource>(scene_, sensors_, *fleet_,
                                                            CameraMappingParams{}, scene_.seed);
    } catch (const std::runtime_error& error) {
      throw std::invalid_argument(error.what());
    }
  }
  fleet_->onMeasurement([this](const robots::Measurement& measurement) { observe(measurement); });
  // A reversing UGV's safety layer also keeps clear of what its team has mapped behind it; a
  // MAV's, of what its team mapped that it cannot fly over (occupied cells outside the elevated
  // region, as its paths are planned: the region at most kFlightRegionAge old).
  mav_looks_.resize(agents);
  fleet_->setMappedObstacles([this](int agent, const Eigen::Vector2d& centre, double reach) {
    const TeamMap* map = teams_->teamOf(agent).map.get();
    if (fleet_->agents()[static_cast<std::size_t>(agent)]->kind() != robots::RobotKind::Mav) {
      settleGrids();
      return mappedObstacles(*map, centre, reach, nullptr);
    }
    // A MAV looks at every sonar reading: it is answered with the look taken at its previous
    // reading, and this reading's look is queued in the integrator's line (the maps as they are
    // once everything published before it is in them, on any number of threads), so that the
    // robots step on while the integrator catches up.
    MavLook& look = mav_looks_[static_cast<std::size_t>(agent)];
    waitFor(look.ticket);
    std::vector<robots::Obstacle> answer = std::move(look.obstacles);
    look.obstacles.clear();
    look.ticket = inOrder([this, map, centre, reach, time = fleet_->time(), slot = &look] {
      auto& [taken, cells] = flight_regions_[map];
      if (cells.empty() || time - taken >= kFlightRegionAge) {
        taken = time;
        cells = map->elevated().region(map->grid());
      }
      slot->obstacles = mappedObstacles(*map, centre, reach, &cells);
    });
    return answer;
  });
}

std::vector<robots::Obstacle> Exploration::mappedObstacles(const TeamMap& map,
                                                           const Eigen::Vector2d& centre,
                                                           double reach,
                                                           const std::vector<char>* region) {
  const OccupancyGrid& grid = map.grid();
  std::vector<robots::Obstacle> obstacles;
  for (const Eigen::Vector2d& cell : grid.occupiedWithin(centre, reach)) {
    int column = 0, row = 0;
    if (region != nullptr && grid.cellOf(cell, column, row)) {
      const std::size_t i = static_cast<std::size_t>(row) * grid.width() + column;
      if (i < region->size() && (*region)[i] != 0) continue;  // a MAV flies over it
    }
    obstacles.push_back({cell, 0.0});
  }
  return obstacles;
}

Exploration::~Exploration() = default;

double Exploration::simTime() const { return fleet_->time(); }

void Exploration::setThreads(int threads) {
  fleet_->setThreads(threads);
  settle();
  // Everything queued has run (settle): no ticket is waited for on the next worker.
  for (MavLook& look : mav_looks_) look.ticket = 0;
  if (threads > 1 && !integrator_) {
    integrator_ = std::make_unique<world::SerialWorker>();
    grid_ticket_ = 0;
  } else if (threads == 1) {
    integrator_.reset();
    grid_ticket_ = 0;
  }
}

void Exploration::settle() const {
  if (!integrator_) return;
  const auto start = world::WallClock::now();
  integrator_->wait();
  integration_wait_ += 1e-3 * world::millisecondsSince(start);
}

void Exploration::settleGrids() const { waitFor(grid_ticket_); }

void Exploration::waitFor(std::uint64_t ticket) const {
  if (!integrator_ || ticket == 0) return;
  const auto start = world::WallClock::now();
  integrator_->waitFor(ticket);
  integration_wait_ += 1e-3 * world::millisecondsSince(start);
}

void Exploration::observe(const robots::Measurement& measurement) {
  // What the integration needs of the fleet is taken now, as published (a marker fix published
  // before a MAV's frame moves the pose the frame is placed with); the integration itself only
  // touches the team's map and the agent's observed cells, in publishing order.
  const robots::Agent& agent = *fleet_->agents()[static_cast<std::size_t>(measurement.agent)];
  std::vector<char>* observed = &recorder_->observed(measurement.agent);
  TeamMap* map = teams_->teamOf(measurement.agent).map.get();
  // A MAV's pose is fresh from a marker fix: its sonar and depth frames may mark the elevated map.
  const bool fresh_fix =
      agent.kind() == robots::RobotKind::Mav &&
      agent.estimate().distanceSinceFix() <= config_.exploration.fresh_fix_distance;
  std::function<void()> integrate;
  if (const auto* scan = std::get_if<sensors::LaserScan>(&measurement.data)) {
    // UGV poses are known (the paper's assumption; planner.pose_noise perturbs them).
    integrate = [map, observed, scan = *scan,
                 X_WS = sensors::lrfPose(measurement.body_pose.value_or(agent.pose()),
                                         agent.lrf().params())] {
      map->addScan(scan, X_WS, observed);
    };
  } else if (const auto* sonar = std::get_if<sensors::SonarReading>(&measurement.data)) {
    // Sonar ranges are compared with the ground map cell by cell: only while the MAV's position
    // is fresh from a marker fix (a drifted position would show walls being passed over), each
    // reading weighed by the estimate's uncertainty.
    if (!fresh_fix) return;
    // The other MAVs' estimates: their echoes are no hits on the map.
    std::vector<Eigen::Vector2d> mavs;
    const auto& agents = fleet_->agents();
    for (std::size_t i = 0; i < agents.size(); ++i) {
      if (static_cast<int>(i) != measurement.agent && agents[i]->kind() == robots::RobotKind::Mav)
        mavs.push_back(agents[i]->estimate().pose().translation().head<2>());
    }
    // A real MAV's reading is placed with its odometry at the reading's stamp (body_pose).
    const Eigen::Isometry3d X_WB = measurement.body_pose.value_or(agent.estimate().pose());
    integrate = [map, reading = *sonar, params = &agent.sonar().params(),
                 position = Eigen::Vector2d(X_WB.translation().head<2>()),
                 position_stddev = agent.estimate().positionStddev(),
                 yaw_stddev = agent.estimate().yawStddev(), mavs = std::move(mavs)] {
      map->addSonar(reading, *params, position, position_stddev, yaw_stddev, mavs);
    };
  } else if (const auto* cloud = std::get_if<sensors::DepthCloud>(&measurement.data)) {
    // A MAV places its frames with its own (drifting) pose estimate; a real MAV's, with its
    // odometry at the frame's stamp (body_pose).
    const Eigen::Isometry3d X_WC =
        sensors::depthOpticalPose(measurement.body_pose.value_or(agent.estimate().pose()));
    // With the camera as the aerial source, an active simulated MAV's down camera is rendered
    // now instead (a real MAV's frames are its depth frames: the simulation has no camera of
    // it).
    const bool camera = camera_source_ && !measurement.body_pose;
    if (agent.state().role == robots::MavRole::Passive) {
      if (camera) camera_source_->pause(measurement.agent);
      if (!fresh_fix) return;
      integrate = [map, frame = *cloud, X_WC] { map->addPassiveDepth(frame, X_WC); };
    } else if (camera) {
      // The views split into their corners and samples (moved, not copied) for the map.
      CameraMapUpdate update = camera_source_->frame(*fleet_, measurement.agent, measurement.stamp);
      std::vector<std::array<Eigen::Vector2d, 4>> corners;
      std::vector<std::vector<Eigen::Vector3d>> samples;
      for (CameraFootprint& footprint : update.footprints) {
        corners.push_back(footprint.corners);
        samples.push_back(std::move(footprint.samples));
      }
      integrate = [map, observed, points = std::move(update.points), corners = std::move(corners),
                   samples = std::move(samples), floor_margin = config_.mapping.aerial.floor_margin,
                   fill_radius = camera_source_->params().surface_fill_radius] {
        map->addCameraMap(points, corners, samples, fill_radius);
        const OccupancyGrid& grid = map->grid();
        for (const Eigen::Vector3d& point : points) {
          int column = 0, row = 0;
          if (point.z() > floor_margin && grid.cellOf(point.head<2>(), column, row))
            (*observed)[static_cast<std::size_t>(row) * grid.width() + column] = 1;
        }
      };
    } else {
      integrate = [map, observed, frame = *cloud, X_WC, fresh_fix,
                   floor_margin = config_.mapping.aerial.floor_margin] {
        map->addActiveDepth(frame, X_WC, fresh_fix);
        const OccupancyGrid& grid = map->grid();
        for (std::size_t i = 0; i < frame.points.size(); ++i) {
          if (i < frame.robot_hit.size() && frame.robot_hit[i] >= 0) continue;
          const Eigen::Vector3d point = X_WC * frame.points[i];
          int column = 0, row = 0;
          if (point.z() > floor_margin && grid.cellOf(point.head<2>(), column, row))
            (*observed)[static_cast<std::size_t>(row) * grid.width() + column] = 1;
        }
      };
    }
  }
  if (!integrate) return;
  auto timed = [this, integrate = std::move(integrate)] {
    const auto start = world::WallClock::now();
    integrate();
    mapping_ms_ += world::millisecondsSince(start);
  };
  const std::uint64_t ticket = inOrder(std::move(timed));
  if (std::holds_alternative<sensors::LaserScan>(measurement.data)) grid_ticket_ = ticket;
}

std::uint64_t Exploration::inOrder(std::function<void()> task) {
  if (!integrator_) {
    task();
    return 0;
  }
  return integrator_->submit(std::move(task));
}

const std::vector<char>& Exploration::observedCells(int agent) const {
  settle();
  return recorder_->observed(agent);
}

double Exploration::coverageF() const {
  settle();
  return recorder_->coverageF(teams_->maps());
}

MapQuality Exploration::quickQuality() const {
  settle();
  return recorder_->quickQuality(teams_->maps());
}

const TeamMap& Exploration::map() const {
  settle();
  return teams_->map();
}

std::vector<TeamView> Exploration::teams() const {
  settle();
  std::vector<TeamView> views;
  for (const Team& team : teams_->teams())
    views.push_back(TeamView{team.id, team.members, team.map.get()});
  return views;
}

void Exploration::fail(int agent, const std::string& reason) {
  settle();
  Task& task = tasks_[static_cast<std::size_t>(agent)];
  Team& team = teams_->teamOf(agent);
  if (task.toTarget() && !task.fetch) {
    recorder_->addFailure(TargetFailure{fleet_->time(), agent, task.target, reason});
    if (task.target.frontier != kViewpoint) team.map->recordFailure(task.target, reason);
    team.cooldowns.push_back(Cooldown{task.target.kind, task.target.position,
                                      fleet_->time() + config_.exploration.stuck_cooldown});
  }
  task.kind = Task::Kind::None;
  task.fetch = false;
  team.someone_freed = true;
}

void Exploration::arrived(int agent) {
  settle();
  Task& task = tasks_[static_cast<std::size_t>(agent)];
  // Reaching a target normally takes it away (the frontier is seen); one that the team's next
  // iteration still finds offered near there counts a failure (a top too close to the depth
  // sensor, a frontier the LRF cannot close from there) and is dropped after max_failures.
  Team& team = teams_->teamOf(agent);
  if (task.target.frontier != kViewpoint) team.map->noteReached(task.target);
  task.kind = Task::Kind::None;
  task.fetch = false;
  team.someone_freed = true;
}

void Exploration::updateTasks() {
  const double now = fleet_->time();
  const auto& agents = fleet_->agents();
  for (std::size_t i = 0; i < agents.size(); ++i) {
    robots::Agent& agent = *agents[i];
    Task& task = tasks_[i];
    if (task.kind == Task::Kind::None) continue;
    const int index = static_cast<int>(i);
    const bool late = now - task.sent > config_.exploration.iteration_timeout + task.travel_time;
    if (task.kind == Task::Kind::Drive) {
      const robots::FollowStatus status = agent.follower().status();
      if (status == robots::FollowStatus::Arrived) {
        arrived(index);
      } else if (status == robots::FollowStatus::Stuck) {
        fail(index, "stuck");
      } else if (status == robots::FollowStatus::Idle) {
        fail(index, agent.state().collisions > task.collisions ? "collision" : "stopped");
      } else if (late) {
        fleet_->driveTo(index, {});
        fail(index, "timeout");
      }
      continue;
    }
    if (task.kind == Task::Kind::Fly) {
      const Eigen::Vector3d here = agent.pose().translation();
      const bool there = (here - task.goal).norm() < config_.exploration.mav_arrival_tolerance;
      if (there) {
        fleet_->clearFlightPath(index);  // it holds where it is
        arrived(index);
      } else if (agent.state().flight_path.empty()) {
        fail(index, agent.state().collisions > task.collisions ? "collision" : "stuck");
      } else if (late) {
        fleet_->clearFlightPath(index);
        fail(index, "timeout");
      }
      continue;
    }
    // Join: done once the approach is flown (or given up: it trails its UGV anyway).
    if (agent.state().flight_path.empty() || late) {
      fleet_->clearFlightPath(index);
      task.kind = Task::Kind::None;
      teams_->teamOf(index).someone_freed = true;
    }
  }
}

void Exploration::fetchDriftedMavs() {
  const double limit = config_.exploration.max_mav_position_stddev;
  if (limit <= 0.0) return;
  const double now = fleet_->time();
  const auto& agents = fleet_->agents();
  for (std::size_t i = 0; i < agents.size(); ++i) {
    const robots::Agent& mav = *agents[i];
    if (mav.kind() != robots::RobotKind::Mav || fleet_->isReal(i) || fleet_->isExternal(i) ||
        lost_[i] != 0)
      continue;
    const int index = static_cast<int>(i);
    const double error = mav.estimate().positionStddev();
    if (mav.state().held_for_fix && error <= limit) {
      // Fixed: it goes on (a passive one trails its UGV again; an active one is planned for).
      fleet_->holdForFix(index, false);
      fetcher_[i] = -1;
      teams_->teamOf(index).someone_freed = true;
      continue;
    }
    if (!mav.state().held_for_fix) {
      // Taking off, it climbs straight up; only at flight altitude is it held.
      if (error <= limit ||
          mav.pose().translation().z() < config_.mapping.flight_altitude - kRejoinHeightMargin)
        continue;
      // What it was doing is dropped, not failed: its target is still good.
      settle();
      tasks_[i].kind = Task::Kind::None;
      fleet_->holdForFix(index, true);
      fetcher_[i] = -1;
      fetch_ended_[i] = -std::numeric_limits<double>::infinity();
      teams_->teamOf(index).someone_freed = true;
    }
    // A UGV on its way to it: let it come. Its drive ended without a fix: try again after a while.
    if (fetcher_[i] >= 0) {
      const Task& drive = tasks_[static_cast<std::size_t>(fetcher_[i])];
      if (drive.kind == Task::Kind::Drive && drive.fetch) continue;
      fetcher_[i] = -1;
      fetch_ended_[i] = now;
    }
    if (now - fetch_ended_[i] < kFetchRetry) continue;
    // Its partner, else the team's simulated UGV nearest to its estimate not already fetching.
    const Eigen::Vector2d estimate = estimatedPosition(mav).head<2>();
    int ugv = -1;
    double nearest = std::numeric_limits<double>::infinity();
    for (const int member : teams_->teamOf(index).members) {
      const std::size_t j = static_cast<std::size_t>(member);
      const robots::Agent& candidate = *agents[j];
      if (candidate.kind() != robots::RobotKind::Ugv || fleet_->isReal(j) ||
          fleet_->isExternal(j) || lost_[j] != 0 || tasks_[j].fetch)
        continue;
      const double distance = mav.state().partner == member
                                  ? -1.0
                                  : (candidate.pose().translation().head<2>() - estimate).norm();
      if (distance < nearest) {
        nearest = distance;
        ugv = member;
      }
    }
    if (ugv < 0) continue;
    settle();
    TeamMap& map = *teams_->teamOf(index).map;
    const std::vector<char> open = map.ugvTraversable();
    // kFetchStandOff from its estimate on the UGV's side; each further try from a quarter turn
    // round (the first one's view blocked, or the MAV off its estimate on the far side).
    const Eigen::Vector2d from =
        agents[static_cast<std::size_t>(ugv)]->pose().translation().head<2>();
    const Eigen::Vector2d towards = from - estimate;
    const double bearing = (towards.norm() > 1e-6 ? std::atan2(towards.y(), towards.x()) : 0.0) +
                           0.5 * M_PI * mav.state().fetches;
    const Eigen::Vector2d stand =
        estimate + kFetchStandOff * Eigen::Vector2d(std::cos(bearing), std::sin(bearing));
    const Eigen::Vector2d to = nearestOpen(map.grid(), open, stand, kMavSnapRadius);
    Dispatcher dispatch(*fleet_, tasks_, config_.mapping.flight_altitude, now);
    fetch_ended_[i] = now;  // a failed send is retried after kFetchRetry too
    if (dispatch.fetch(ugv, to, coarsen(map.grid(), open, config_.planning.resolution))) {
      fetcher_[i] = ugv;
      fleet_->countFetch(index);
    }
    teams_->teamOf(index).someone_freed = true;
  }
}

void Exploration::rejoinLostFollowers() {
  const double now = fleet_->time();
  const auto& agents = fleet_->agents();
  for (std::size_t i = 0; i < agents.size(); ++i) {
    const robots::Agent& mav = *agents[i];
    if (mav.kind() != robots::RobotKind::Mav || mav.state().role != robots::MavRole::Passive ||
        mav.state().partner < 0 || mav.state().held_for_fix || !mav.state().flight_path.empty() ||
        tasks_[i].kind != Task::Kind::None || now - rejoin_tried_[i] < kRejoinRetry)
      continue;
    // Taking off (below flight altitude) it cannot hear what stands round it yet.
    if (mav.pose().translation().z() < config_.mapping.flight_altitude - kRejoinHeightMargin)
      continue;
    const Eigen::Vector2d estimate = estimatedPosition(mav).head<2>();
    const Eigen::Vector2d ugv =
        agents[static_cast<std::size_t>(mav.state().partner)]->pose().translation().head<2>();
    if ((estimate - ugv).norm() <= config_.exploration.rejoin_distance) continue;
    rejoin_tried_[i] = now;
    settle();
    const TeamMap& map = *teams_->teamOf(static_cast<int>(i)).map;
    const std::vector<char> space = map.mavTraversable();
    Dispatcher dispatch(*fleet_, tasks_, config_.mapping.flight_altitude, now);
    dispatch.rejoin(static_cast<int>(i), nearestOpen(map.grid(), space, estimate, kMavSnapRadius),
                    coarsen(map.grid(), space, config_.planning.resolution));
  }
}

std::vector<int> Exploration::planningMembers(const std::vector<int>& members) const {
  std::vector<int> taking_part;
  for (const int member : members) {
    const robots::Agent& agent = *fleet_->agents()[static_cast<std::size_t>(member)];
    if (lost_[static_cast<std::size_t>(member)] != 0) continue;
    if (agent.kind() == robots::RobotKind::Mav && agent.state().role == robots::MavRole::Passive &&
        agent.state().partner >= 0 && lost_[static_cast<std::size_t>(agent.state().partner)] != 0)
      continue;
    if (agent.kind() == robots::RobotKind::Mav && agent.state().held_for_fix) continue;
    taking_part.push_back(member);
  }
  return taking_part;
}

void Exploration::makeReal(int agent) {
  fleet_->makeReal(static_cast<std::size_t>(agent));
  setLost(agent, true);
}

void Exploration::setLost(int agent, bool lost) {
  const std::size_t i = static_cast<std::size_t>(agent);
  if ((lost_[i] != 0) == lost) return;
  lost_[i] = lost ? 1 : 0;
  Team& team = teams_->teamOf(agent);
  team.someone_freed = true;
  if (!lost) return;
  Task& task = tasks_[i];
  if (task.kind == Task::Kind::Drive) fleet_->driveTo(agent, {});
  if (task.kind == Task::Kind::Fly || task.kind == Task::Kind::Join)
    fleet_->clearFlightPath(agent);
  task.kind = Task::Kind::None;
  task.fetch = false;
}

bool Exploration::planningDue(const Team& team) const {
  const double now = fleet_->time();
  if (now + 1e-9 < team.next_plan_time) return false;
  bool any_free = false, all_free = true, waited = false;
  const double max_wait = config_.exploration.max_wait;
  for (const int i : planningMembers(team.members)) {
    const bool free = tasks_[static_cast<std::size_t>(i)].kind == Task::Kind::None;
    any_free = any_free || free;
    all_free = all_free && free;
    // (free_since_ is set after each step: an agent freed this step has not waited yet.)
    const double since = free_since_[static_cast<std::size_t>(i)];
    waited = waited || (free && max_wait > 0.0 && since >= 0.0 &&
                        now - std::max(since, team.last_iteration_time) >= max_wait - 1e-9);
  }
  if (config_.exploration.replan == ReplanPolicy::AllArrived) return all_free || waited;
  if (!any_free) return false;
  return team.someone_freed ||
         now - team.last_iteration_time >= config_.exploration.idle_wait - 1e-9;
}

void Exploration::plan(Team& team) {
  const double now = fleet_->time();
  IterationRecord record = startRecord(team, now);
  TeamMap& map = *team.map;

  // Candidates from the team's positions (UGVs: true; MAVs: their estimates; each moved into its
  // traversable space when it stands within its margin of an obstacle).
  const auto start = world::WallClock::now();
  const PlanningPositions positions = planningPositions(map, *fleet_, team.members);
  const FrontierSet frontiers = map.frontiers(positions.ugvs, positions.mavs);
  record.times.frontiers = world::millisecondsSince(start);
  noteCandidates(team, frontiers, record);

  // Leave out targets in their cool-down and those reserved by the team's busy agents (the other
  // teams' are not known to it).
  dropExpired(team.cooldowns, now);
  FrontierSet offered = withoutExcluded(
      frontiers,
      Exclusion{team.cooldowns, heldTargets(tasks_, team.members), config_.mapping.failure_radius,
                config_.planning.min_distance_ugv, config_.planning.min_distance_mav});

  // The free agents form the instance (all of them when replanning after all arrived).
  const std::vector<int> fleet_of =
      team.done ? std::vector<int>{} : freeAgents(*fleet_, tasks_, planningMembers(team.members));
  std::vector<AllocationAgent> agents = allocationAgents(*fleet_, fleet_of, positions.of);
  for (std::size_t a = 0; a < agents.size(); ++a)
    agents[a].continuation = continuation_[static_cast<std::size_t>(fleet_of[a])];
  TeamAllocation allocated = allocate(map, offered, agents, config_, sensors_.defaults.marker,
                                      world::kMavDimensions.height, record, fleet_->threadPool());
  if (config_.exploration.replan == ReplanPolicy::AllArrived &&
      !(team.last_held_back && now - team.last_iteration_time < kHoldAgainAfter))
    record.held_back =
        holdBackLongTrips(allocated.instance, allocated.allocation, config_.exploration.long_trip,
                          config_.exploration.long_trip_ratio);
  team.last_held_back = record.held_back > 0;
  // The commitment: where each agent's route goes next (none once it got something else).
  for (std::size_t a = 0; a < fleet_of.size(); ++a) {
    auto& next = continuation_[static_cast<std::size_t>(fleet_of[a])];
    next.reset();
    const Allocation& chosen = allocated.allocation;
    if (a < chosen.route.size() && chosen.target[a] >= 0 && chosen.route[a].size() > 1)
      next = allocated.instance.targets[static_cast<std::size_t>(chosen.route[a][1])].position;
  }
  recorder_->countAllocation(allocated.allocation.status, record.violations);

  // Send the goals: first the agents sent to targets (MAVs leave their UGVs), then the joins.
  const std::vector<Candidate> candidates = offered.all();
  Dispatcher dispatch(*fleet_, tasks_, config_.mapping.flight_altitude, now);
  record.sent =
      dispatch.toTargets(fleet_of, agents, allocated.allocation, candidates, allocated.spaces,
                         [this](int agent, const std::string& reason) { fail(agent, reason); });
  record.joins = dispatch.joins(fleet_of, agents, allocated.allocation, allocated.spaces);

  scheduleNext(team, record, candidates, !agents.empty());
  teams_->rememberPartners(*fleet_);
  finishIteration(std::move(record), allocated, offered);
}

IterationRecord Exploration::startRecord(const Team& team, double now) {
  IterationRecord record;
  record.index = static_cast<int>(recorder_->iterations().size());
  record.sim_time = now;
  record.times.mapping = mapping_ms_;
  mapping_ms_ = 0.0;
  record.times.partitioning = teams_->takePartitioningMs();
  record.team = team.id;
  record.ugv_spread = team.spread;
  return record;
}

void Exploration::noteCandidates(Team& team, const FrontierSet& frontiers,
                                 IterationRecord& record) {
  record.frontiers_ugv_ms = frontiers.ugv_ms;
  record.frontiers_cloud_ms = frontiers.cloud_ms;
  record.frontiers_aerial_ms = frontiers.aerial_ms;
  record.ugv_candidates = frontiers.ugv.size();
  record.passive_mav_candidates = frontiers.passive_mav.size();
  record.mav_candidates = frontiers.mav.size();
  record.unreachable = frontiers.unreachable;
  team.last_frontiers = frontiers;
  // Nothing reachable: done unless an active MAV may leave a pocket (nothingLeft), and then once
  // that has lasted planner.unreachable_wait (it may never leave it).
  const double now = fleet_->time();
  if (!frontiers.empty()) {
    team.nothing_reachable_since = -1.0;
  } else if (team.nothing_reachable_since < 0.0) {
    team.nothing_reachable_since = now;
  }
  team.done = nothingLeft(frontiers, *fleet_, team.members) ||
              (frontiers.empty() &&
               now - team.nothing_reachable_since >= config_.exploration.unreachable_wait - 1e-9);
  completed_ = teams_->allDone();
  last_frontiers_ = teams_->lastFrontiers();
  if (team.done) record.status = completed_ ? "complete" : "team done";
}

void Exploration::scheduleNext(Team& team, const IterationRecord& record,
                               const std::vector<Candidate>& candidates, bool had_agents) {
  // Nothing sent although agents were free: each offered target counts a failure (it gets
  // dropped after max_failures such iterations), and the simulation runs on a while.
  const double now = record.sim_time;
  const bool anyone_busy = std::any_of(team.members.begin(), team.members.end(), [&](int i) {
    return tasks_[static_cast<std::size_t>(i)].kind != Task::Kind::None;
  });
  if (!team.done && record.sent == 0 && record.joins == 0) {
    if (!anyone_busy && had_agents) {
      for (const Candidate& candidate : candidates)
        team.map->recordFailure(candidate, "never allocated: no agent could take it");
    }
    team.next_plan_time = now + config_.exploration.idle_wait;
  } else if (team.done) {
    team.next_plan_time = now + config_.exploration.idle_wait;  // waits for the other teams
  } else {
    team.next_plan_time = now;
  }
  team.someone_freed = false;
  team.last_iteration_time = now;
}

void Exploration::finishIteration(IterationRecord record, const TeamAllocation& allocated,
                                  const FrontierSet& offered) {
  record.partition_events = teams_->partitionEvents();
  record.merge_events = teams_->mergeEvents();
  record.agent_teams = teams_->teamIds();
  const IterationRecord& kept = recorder_->addIteration(std::move(record), *fleet_, quickQuality());
  for (const IterationObserver& observer : observers_)
    observer(kept, allocated.instance, allocated.allocation, offered);
}

StopReason Exploration::run(const std::function<bool()>& should_stop,
                            const std::function<void()>& progress,
                            const std::function<void()>& after_step) {
  const StopReason reason = runSteps(should_stop, progress, after_step);
  settle();
  if (camera_source_) camera_source_->pauseAll();  // the open segments join the totals
  return reason;
}

StopReason Exploration::runSteps(const std::function<bool()>& should_stop,
                                 const std::function<void()>& progress,
                                 const std::function<void()>& after_step) {
  const double rate = world_->params().physics_rate;
  const long sample_steps = std::max(1L, std::lround(config_.exploration.trajectory_period * rate));
  const long coverage_steps = std::max(1L, std::lround(config_.exploration.coverage_period * rate));
  const long progress_steps = std::lround(rate);
  const long last_step = std::lround(config_.exploration.max_sim_time * rate);
  const auto due = [this](const Team& team) { return planningDue(team); };
  for (;;) {
    const long step = world_->stepCount();
    recordStep(step, sample_steps, coverage_steps);
    // (What progress reads of the maps, it reads through the accessors, which settle.)
    if (progress && step % progress_steps == 0 && step > 0) progress();
    if (should_stop && should_stop()) return stop_reason_ = StopReason::Interrupted;
    updateTasks();
    if (step % progress_steps == 0) {
      fetchDriftedMavs();
      rejoinLostFollowers();
    }
    std::vector<Team>& teams = teams_->teams();
    if (std::any_of(teams.begin(), teams.end(), due)) {
      settle();
      if (config_.teams.distributed)
        teams_->reorganize(*fleet_, config_.teams, config_.planning.resolution, due);
      for (std::size_t t = 0; t < teams.size(); ++t) {
        if (planningDue(teams[t])) plan(teams[t]);
      }
      if (completed_) {
        // Nothing left worth exploring: explored only when the truth's F is covered.
        return stop_reason_ = coverageF() >= config_.exploration.explored_coverage
                                  ? StopReason::Completed
                                  : StopReason::Exhausted;
      }
    }
    if (step >= last_step) return stop_reason_ = StopReason::TimeLimit;
    for (const Team& team : teams) {
      const std::vector<int> free = freeAgents(*fleet_, tasks_, team.members);
      for (const int i : team.members) {
        double& since = free_since_[static_cast<std::size_t>(i)];
        if (std::find(free.begin(), free.end(), i) == free.end()) {
          since = -1.0;
          continue;
        }
        ++idle_steps_[static_cast<std::size_t>(i)];
        if (since < 0.0) since = fleet_->time();
      }
    }
    fleet_->step();
    if (after_step) {
      settle();
      after_step();
    }
  }
}

void Exploration::recordStep(long step, long sample_steps, long coverage_steps) {
  if (step >= next_sample_step_) {
    recorder_->sampleFleet(*fleet_, teams_->teamIds());
    next_sample_step_ = step + sample_steps;
  }
  if (step >= next_coverage_step_) {
    // Coverage of F as the maps stand after this step's measurements: with an integrator, its
    // next task in line (the fleet's part taken now), so the robots need not wait for it.
    auto sample = [this, time = fleet_->time(), distance = meanDistancePerAgent(*fleet_)] {
      recorder_->recordCoverage(time, recorder_->coverageF(teams_->maps()), distance);
    };
    inOrder(std::move(sample));
    next_coverage_step_ = step + coverage_steps;
  }
}

ExplorationMetrics Exploration::metrics() {
  settle();
  ExplorationMetrics metrics;
  metrics.completed = stop_reason_ == StopReason::Completed;
  metrics.reason = stop_reason_;
  metrics.sim_time = fleet_->time();
  metrics.iterations = static_cast<int>(recorder_->iterations().size());
  // Distributed: the teams' maps merged, as when the robots are back and share what they have.
  TeamMap merged = map();
  const world::GroundTruth truth = TeamMap::truthFor(
      scene_, merged.grid(), sensors::groundTruthParams(sensors_, merged.grid().resolution()));
  metrics.quality = merged.quality(truth, world_->solids());
  metrics.mav_pose_error_mean = recorder_->poseErrorMean();
  metrics.mav_pose_error_max = recorder_->poseErrorMax();
  for (const auto& agent : fleet_->agents()) {
    metrics.distance.emplace_back(agent->name(), agent->state().distance.total());
    metrics.distance_total += agent->state().distance.total();
  }
  metrics.mean_distance_per_agent =
      fleet_->agents().empty() ? 0.0 : metrics.distance_total / fleet_->agents().size();
  double longest = 0.0;
  for (const auto& [name, metres] : metrics.distance) longest = std::max(longest, metres);
  if (longest > 0.0)
    metrics.work_balance = metrics.distance_total / (metrics.distance.size() * longest);
  const double step_time = 1.0 / world_->params().physics_rate;
  for (std::size_t i = 0; i < fleet_->agents().size(); ++i) {
    const double idle = static_cast<double>(idle_steps_[i]) * step_time;
    metrics.idle_time.emplace_back(fleet_->agents()[i]->name(), idle);
    metrics.mean_idle_time += idle / static_cast<double>(fleet_->agents().size());
  }
  metrics.collisions = static_cast<int>(fleet_->collisions().size());
  metrics.role_transitions = static_cast<int>(fleet_->transitions().size());
  metrics.ip_fallbacks = recorder_->ipFallbacks();
  metrics.violations = recorder_->violations();
  metrics.t90 = recorder_->t90();
  metrics.t99 = recorder_->t99();
  metrics.distance_per_agent_at_90 = recorder_->distancePerAgentAt90();
  metrics.distance_per_agent_at_99 = recorder_->distancePerAgentAt99();
  metrics.overlap_ratio = recorder_->overlapRatio();
  const std::vector<char> unmapped = merged.unmappedElevated();
  std::size_t unmapped_cells = 0;
  for (const char cell : unmapped) unmapped_cells += cell != 0;
  metrics.unmapped_elevated_area =
      unmapped_cells * merged.grid().resolution() * merged.grid().resolution();
  metrics.leftover = leftoverTargets(merged, last_frontiers_, completed_);
  metrics.partition_events = teams_->partitionEvents();
  metrics.merge_events = teams_->mergeEvents();
  metrics.teams = teams_->teamIds();
  metrics.team_events = teams_->events();
  return metrics;
}

}  // namespace ugvmav::planner
