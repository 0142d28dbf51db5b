#include "planner/exploration.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "sensors/mounts.hpp"

namespace ugvmav::planner {
namespace {

using Clock = std::chrono::steady_clock;

double millisecondsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

double yawOf(const Eigen::Isometry3d& pose) {
  return std::atan2(pose.linear()(1, 0), pose.linear()(0, 0));
}

// A short path from `from` to `to` over `grid`: with two cells of margin from closed cells where
// there is one, else one, else none; empty when `to` is unreachable.
std::vector<Eigen::Vector2d> pathWithMargin(const PlanningGrid& grid, const Eigen::Vector2d& from,
                                            const Eigen::Vector2d& to) {
  const PlanningGrid one = erode(grid);
  const PlanningGrid two = erode(one);
  for (const PlanningGrid* space : {&two, &one, &grid}) {
    std::vector<Eigen::Vector2d> path =
        simplifyPath(*space, DistanceField(*space, from, {to}).pathTo(to));
    if (!path.empty()) return path;
  }
  return {};
}

// Gain of a viewpoint target, m²: next to nothing, so that it matters only through the MAV
// target it lets a UGV watch (and the greedy baseline, which takes moves of positive utility
// only, can take it once the MAV's move needs it).
constexpr double kViewpointGain = 0.01;
// Candidate::frontier of a viewpoint (it belongs to no frontier).
constexpr int kViewpoint = -2;

// Distance from another UGV's centre within which a UGV's path does not go, m (two radii and a
// margin).
constexpr double kUgvKeepOut = 0.6;

// Closes the cells of `grid` whose centres lie within `radius` of `centre` (world, m).
void closeDisc(PlanningGrid& grid, const Eigen::Vector2d& centre, double radius) {
  int column = 0, row = 0;
  grid.cellOf(centre, column, row);
  const int reach = static_cast<int>(std::ceil(radius / grid.resolution));
  for (int r = std::max(0, row - reach); r <= std::min(grid.height - 1, row + reach); ++r) {
    for (int c = std::max(0, column - reach); c <= std::min(grid.width - 1, column + reach); ++c) {
      const Eigen::Vector2d cell =
          grid.origin + grid.resolution * Eigen::Vector2d(c + 0.5, r + 0.5);
      if ((cell - centre).norm() <= radius)
        grid.open[static_cast<std::size_t>(r) * grid.width + c] = 0;
    }
  }
}

}  // namespace

void ExplorationParams::validate() const {
  auto check = [](bool ok, const char* name, double value) {
    if (!ok) throw std::invalid_argument(fmt::format("planner.{}: out of range ({})", name, value));
  };
  check(max_sim_time > 0.0 && max_sim_time <= 1e6, "max_sim_time", max_sim_time);
  check(iteration_timeout >= 1.0 && iteration_timeout <= 3600.0, "iteration_timeout",
        iteration_timeout);
  check(stuck_cooldown >= 0.0 && stuck_cooldown <= 3600.0, "stuck_cooldown", stuck_cooldown);
  check(idle_wait >= 0.1 && idle_wait <= 600.0, "idle_wait", idle_wait);
  check(mav_arrival_tolerance > 0.0 && mav_arrival_tolerance < 5.0, "mav_arrival_tolerance",
        mav_arrival_tolerance);
  check(trajectory_period > 0.0 && trajectory_period <= 60.0, "trajectory_period",
        trajectory_period);
  check(coverage_period > 0.0 && coverage_period <= 60.0, "coverage_period", coverage_period);
  check(fresh_fix_distance >= 0.0 && fresh_fix_distance <= 1e6, "fresh_fix_distance",
        fresh_fix_distance);
}

const char* toString(StopReason reason) {
  switch (reason) {
    case StopReason::Completed:
      return "completed";
    case StopReason::TimeLimit:
      return "time_limit";
    case StopReason::Interrupted:
      return "interrupted";
  }
  return "?";
}

// What an agent is doing for the planner.
struct Exploration::Task {
  enum class Kind { None, Drive, Fly, Join } kind = Kind::None;
  Candidate target;                                // Drive, Fly
  Eigen::Vector3d goal = Eigen::Vector3d::Zero();  // Fly: the true-frame end of the path
  double sent = 0.0;                               // s
  int collisions = 0;                              // the agent's collisions when sent
};

Exploration::Exploration(world::Scene scene, const sensors::SensorConfig& sensors,
                         const PlannerConfig& config, const robots::FleetParams& fleet_params,
                         world::RayCasterBackend backend)
    : scene_(std::move(scene)), sensors_(sensors), config_(config), fleet_params_(fleet_params) {
  config_.mapping = mappingForSensors(config_.mapping, sensors_);
  config_.exploration.validate();
  config_.mapping.validate();
  config_.planning.validate();
  config_.ip.validate();
  world_ = std::make_unique<world::World>(scene_);
  fleet_ = std::make_unique<robots::Fleet>(*world_, sensors_, backend, fleet_params_);
  map_ = std::make_unique<TeamMap>(scene_, config_.mapping,
                                   world::Rng::stream(scene_.seed, "team", "pose_noise"));
  const std::size_t agents = fleet_->agents().size();
  tasks_.resize(agents);
  const std::size_t cells = static_cast<std::size_t>(map_->grid().width()) *
                            static_cast<std::size_t>(map_->grid().height());
  observed_.assign(agents, std::vector<char>(cells, 0));
  const world::GroundTruth truth = TeamMap::truthFor(
      scene_, map_->grid(), sensors::groundTruthParams(sensors_, map_->grid().resolution()));
  free_floor_.assign(cells, 0);
  elevated_truth_.assign(cells, 0);
  for (int row = 0; row < map_->grid().height(); ++row) {
    for (int column = 0; column < map_->grid().width(); ++column) {
      const std::size_t i = static_cast<std::size_t>(row) * map_->grid().width() + column;
      const bool free = truth.freeFloor(column, row), elevated = truth.elevated(column, row);
      free_floor_[i] = free;
      elevated_truth_[i] = elevated;
      free_floor_total_ += free;
      elevated_total_ += elevated;
    }
  }
  fleet_->onMeasurement([this](const robots::Measurement& measurement) { observe(measurement); });
  next_plan_time_ = 0.5;  // the first scans first
}

Exploration::~Exploration() = default;

double Exploration::simTime() const { return fleet_->time(); }

Eigen::Vector3d Exploration::estimatedPosition(int agent) const {
  const robots::Agent& a = *fleet_->agents()[static_cast<std::size_t>(agent)];
  if (a.estimate) return a.estimate->pose().translation();
  return a.pose().translation();
}

void Exploration::observe(const robots::Measurement& measurement) {
  const auto start = Clock::now();
  const robots::Agent& agent = *fleet_->agents()[static_cast<std::size_t>(measurement.agent)];
  std::vector<char>& observed = observed_[static_cast<std::size_t>(measurement.agent)];
  if (const auto* scan = std::get_if<sensors::LaserScan>(&measurement.data)) {
    // UGV poses are known (the paper's assumption; planner.pose_noise perturbs them).
    map_->addScan(*scan, sensors::lrfPose(agent.pose(), agent.lrf->params()), &observed);
  } else if (const auto* sonar = std::get_if<sensors::SonarReading>(&measurement.data)) {
    // Sonar ranges are compared with the ground map cell by cell: only while the MAV's position
    // is fresh from a marker fix (a drifted position would show walls being passed over).
    if (agent.estimate->distanceSinceFix() <= config_.exploration.fresh_fix_distance)
      map_->addSonar(*sonar, agent.sonar->params(), agent.estimate->pose().translation().head<2>());
  } else if (const auto* cloud = std::get_if<sensors::DepthCloud>(&measurement.data)) {
    // A MAV places its frames with its own (drifting) pose estimate.
    const Eigen::Isometry3d X_WC = sensors::depthOpticalPose(agent.estimate->pose());
    if (agent.role == robots::MavRole::Passive) {
      if (agent.estimate->distanceSinceFix() <= config_.exploration.fresh_fix_distance)
        map_->addPassiveDepth(*cloud, X_WC);
    } else {
      map_->addActiveDepth(*cloud, X_WC);
      const OccupancyGrid& grid = map_->grid();
      const double floor_margin = config_.mapping.aerial.floor_margin;
      for (std::size_t i = 0; i < cloud->points.size(); ++i) {
        if (i < cloud->robot_hit.size() && cloud->robot_hit[i] >= 0) continue;
        const Eigen::Vector3d point = X_WC * cloud->points[i];
        int column = 0, row = 0;
        if (point.z() > floor_margin && grid.cellOf(point.head<2>(), column, row))
          observed[static_cast<std::size_t>(row) * grid.width() + column] = 1;
      }
    }
  }
  mapping_ms_ += millisecondsSince(start);
}

double Exploration::coverageF() const {
  std::size_t known = 0;
  const std::vector<CellState>& states = map_->grid().states();
  for (std::size_t i = 0; i < states.size(); ++i)
    known += free_floor_[i] && states[i] != CellState::Unknown;
  return free_floor_total_ ? static_cast<double>(known) / free_floor_total_ : 0.0;
}

MapQuality Exploration::quickQuality() const {
  MapQuality quality;
  const OccupancyGrid& grid = map_->grid();
  const std::vector<CellState>& states = grid.states();
  std::size_t free_known = 0, elevated_seen = 0, contradictions = 0;
  for (int row = 0; row < grid.height(); ++row) {
    for (int column = 0; column < grid.width(); ++column) {
      const std::size_t i = static_cast<std::size_t>(row) * grid.width() + column;
      if (elevated_truth_[i]) elevated_seen += map_->aerial().hasTop(column, row);
      if (states[i] == CellState::Unknown) continue;
      ++quality.known_cells;
      free_known += free_floor_[i] != 0;
      contradictions += (states[i] == CellState::Free) != (free_floor_[i] != 0);
    }
  }
  quality.coverage_F =
      free_floor_total_ ? static_cast<double>(free_known) / free_floor_total_ : 0.0;
  quality.coverage_A = elevated_total_ ? static_cast<double>(elevated_seen) / elevated_total_ : 0.0;
  quality.map_error_F =
      quality.known_cells ? static_cast<double>(contradictions) / quality.known_cells : 0.0;
  return quality;
}

void Exploration::sample() {
  const double now = fleet_->time();
  const auto& agents = fleet_->agents();
  for (std::size_t i = 0; i < agents.size(); ++i) {
    const robots::Agent& agent = *agents[i];
    TrajectorySample sample;
    sample.time = now;
    sample.agent = static_cast<int>(i);
    const Eigen::Isometry3d pose = agent.pose();
    sample.position = pose.translation();
    sample.yaw = yawOf(pose);
    if (agent.mav) {
      sample.role = agent.role == robots::MavRole::Active ? "active" : "passive";
      sample.estimate = agent.estimate->pose().translation();
      const double error = (sample.estimate - sample.position).norm();
      pose_error_sum_ += error;
      pose_error_max_ = std::max(pose_error_max_, error);
      ++pose_error_samples_;
    } else {
      sample.estimate = sample.position;
    }
    trajectories_.push_back(sample);
  }
}

void Exploration::fail(int agent, const std::string& reason) {
  Task& task = tasks_[static_cast<std::size_t>(agent)];
  if (task.kind == Task::Kind::Drive || task.kind == Task::Kind::Fly) {
    failures_.push_back(TargetFailure{fleet_->time(), agent, task.target, reason});
    if (task.target.frontier != kViewpoint) map_->recordFailure(task.target, reason);
    cooldowns_.push_back(Cooldown{task.target.kind, task.target.position,
                                  fleet_->time() + config_.exploration.stuck_cooldown});
  }
  task.kind = Task::Kind::None;
  someone_freed_ = true;
}

void Exploration::arrived(int agent) {
  Task& task = tasks_[static_cast<std::size_t>(agent)];
  // Reaching a target normally takes it away (the frontier is seen); one that is still offered
  // near there after max_failures visits is dropped (a top too close to the depth sensor, a
  // frontier the LRF cannot close from there).
  if (task.target.frontier != kViewpoint)
    map_->recordFailure(task.target, "reached, but it stayed a frontier");
  task.kind = Task::Kind::None;
  someone_freed_ = true;
}

void Exploration::updateTasks() {
  const double now = fleet_->time();
  const auto& agents = fleet_->agents();
  for (std::size_t i = 0; i < agents.size(); ++i) {
    robots::Agent& agent = *agents[i];
    Task& task = tasks_[i];
    if (task.kind == Task::Kind::None) continue;
    const int index = static_cast<int>(i);
    const bool late = now - task.sent > config_.exploration.iteration_timeout;
    if (task.kind == Task::Kind::Drive) {
      const robots::FollowStatus status = agent.follower->status();
      if (status == robots::FollowStatus::Arrived) {
        arrived(index);
      } else if (status == robots::FollowStatus::Stuck) {
        fail(index, "stuck");
      } else if (status == robots::FollowStatus::Idle) {
        fail(index, agent.collisions > task.collisions ? "collision" : "stopped");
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
        agent.flight_path.clear();  // it holds where it is
        arrived(index);
      } else if (agent.flight_path.empty()) {
        fail(index, agent.collisions > task.collisions ? "collision" : "stuck");
      } else if (late) {
        agent.flight_path.clear();
        fail(index, "timeout");
      }
      continue;
    }
    // Join: done once the approach is flown (or given up: it trails its UGV anyway).
    if (agent.flight_path.empty() || late) {
      agent.flight_path.clear();
      task.kind = Task::Kind::None;
      someone_freed_ = true;
    }
  }
}

bool Exploration::planningDue() const {
  const double now = fleet_->time();
  if (now + 1e-9 < next_plan_time_) return false;
  const auto& agents = fleet_->agents();
  bool any_free = false, all_free = true;
  for (std::size_t i = 0; i < agents.size(); ++i) {
    const bool free = tasks_[i].kind == Task::Kind::None;
    any_free = any_free || free;
    all_free = all_free && free;
  }
  if (config_.exploration.replan == ReplanPolicy::AllArrived) return all_free;
  if (!any_free) return false;
  return someone_freed_ || now - last_iteration_time_ >= config_.exploration.idle_wait - 1e-9;
}

void Exploration::addViewpoints(FrontierSet& offered, const std::vector<AllocationAgent>& agents,
                                const VisibilityModel& visibility) {
  std::vector<Eigen::Vector2d> ugvs;
  for (const AllocationAgent& agent : agents) {
    if (agent.role == AgentRole::Ugv) ugvs.push_back(agent.position);
  }
  if (ugvs.empty()) return;
  const std::vector<char> traversable = map_->ugvTraversable();
  const OccupancyGrid& grid = map_->grid();
  auto open = [&](const Eigen::Vector2d& point) {
    int column = 0, row = 0;
    return grid.cellOf(point, column, row) &&
           traversable[static_cast<std::size_t>(row) * grid.width() + column];
  };
  const std::vector<Candidate> frontier_ugv = offered.ugv;
  std::vector<Candidate> added;
  for (const auto* list : {&offered.passive_mav, &offered.mav}) {
    for (const Candidate& target : *list) {
      auto seen_from = [&](const Eigen::Vector2d& ugv) {
        return visibility.visible(ugv, target.position);
      };
      if (std::any_of(ugvs.begin(), ugvs.end(), seen_from)) continue;
      if (std::any_of(frontier_ugv.begin(), frontier_ugv.end(),
                      [&](const Candidate& c) { return seen_from(c.position); }))
        continue;
      if (std::any_of(added.begin(), added.end(),
                      [&](const Candidate& c) { return seen_from(c.position); }))
        continue;
      // The open, visible place on rings around the target nearest to a UGV.
      double best = std::numeric_limits<double>::infinity();
      Candidate viewpoint;
      for (const double radius : {0.9, 1.2, 1.5}) {
        for (int k = 0; k < 16; ++k) {
          const double angle = 2.0 * M_PI * k / 16.0;
          const Eigen::Vector2d place =
              target.position + radius * Eigen::Vector2d(std::cos(angle), std::sin(angle));
          if (!open(place) || !seen_from(place)) continue;
          double nearest = std::numeric_limits<double>::infinity();
          for (const Eigen::Vector2d& ugv : ugvs) nearest = std::min(nearest, (ugv - place).norm());
          if (nearest < best) {
            best = nearest;
            viewpoint.position = place;
            viewpoint.yaw = angle + M_PI;
          }
        }
      }
      if (!std::isfinite(best)) continue;
      viewpoint.kind = CandidateKind::Ugv;
      viewpoint.gain = kViewpointGain;
      viewpoint.frontier = kViewpoint;
      added.push_back(viewpoint);
    }
  }
  offered.ugv.insert(offered.ugv.end(), added.begin(), added.end());
}

void Exploration::plan() {
  const double now = fleet_->time();
  const auto& agents = fleet_->agents();
  const std::size_t n = agents.size();
  IterationRecord record;
  record.index = static_cast<int>(iterations_.size());
  record.sim_time = now;
  record.times.mapping = mapping_ms_;
  mapping_ms_ = 0.0;

  // Candidates from everyone's position (UGVs: true; MAVs: their estimates).
  auto start = Clock::now();
  std::vector<Eigen::Vector2d> ugv_positions, mav_positions;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d position = estimatedPosition(static_cast<int>(i)).head<2>();
    (agents[i]->mav ? mav_positions : ugv_positions).push_back(position);
  }
  FrontierSet frontiers = map_->frontiers(ugv_positions, mav_positions);
  record.times.frontiers = millisecondsSince(start);
  record.frontiers_ugv_ms = frontiers.ugv_ms;
  record.frontiers_cloud_ms = frontiers.cloud_ms;
  record.frontiers_aerial_ms = frontiers.aerial_ms;
  record.ugv_candidates = frontiers.ugv.size();
  record.passive_mav_candidates = frontiers.passive_mav.size();
  record.mav_candidates = frontiers.mav.size();
  record.unreachable = frontiers.unreachable;
  last_frontiers_ = frontiers;
  if (frontiers.empty()) {
    completed_ = true;
    record.status = "complete";
  }

  // Leave out targets in their cool-down and those reserved by busy agents.
  cooldowns_.erase(std::remove_if(cooldowns_.begin(), cooldowns_.end(),
                                  [&](const Cooldown& c) { return c.until <= now; }),
                   cooldowns_.end());
  const double radius = config_.mapping.failure_radius;
  auto excluded = [&](const Candidate& candidate) {
    for (const Cooldown& c : cooldowns_) {
      if (c.kind == candidate.kind && (c.position - candidate.position).norm() <= radius)
        return true;
    }
    for (std::size_t i = 0; i < n; ++i) {
      const Task& task = tasks_[i];
      if (task.kind != Task::Kind::Drive && task.kind != Task::Kind::Fly) continue;
      const bool mav_target = task.target.kind != CandidateKind::Ugv;
      const bool mav_candidate = candidate.kind != CandidateKind::Ugv;
      const double apart =
          mav_target ? config_.planning.min_distance_mav : config_.planning.min_distance_ugv;
      if (mav_target == mav_candidate && (task.target.position - candidate.position).norm() < apart)
        return true;
    }
    return false;
  };
  FrontierSet offered = frontiers;
  for (auto* list : {&offered.ugv, &offered.passive_mav, &offered.mav}) {
    list->erase(std::remove_if(list->begin(), list->end(), excluded), list->end());
  }

  // The free agents form the instance (all of them when replanning after all arrived).
  std::vector<int> instance_of(n, -1), fleet_of;
  if (!completed_) {
    for (std::size_t i = 0; i < n; ++i) {
      if (tasks_[i].kind != Task::Kind::None) continue;
      const robots::Agent& agent = *agents[i];
      if (agent.mav && agent.role == robots::MavRole::Passive &&
          (agent.partner < 0 ||
           tasks_[static_cast<std::size_t>(agent.partner)].kind != Task::Kind::None))
        continue;  // follows a busy UGV: busy too
      instance_of[i] = static_cast<int>(fleet_of.size());
      fleet_of.push_back(static_cast<int>(i));
    }
  }
  std::vector<AllocationAgent> instance_agents;
  for (const int f : fleet_of) {
    const robots::Agent& agent = *agents[static_cast<std::size_t>(f)];
    AllocationAgent a;
    a.name = agent.name;
    a.position = estimatedPosition(f).head<2>();
    if (agent.ugv) {
      a.role = AgentRole::Ugv;
    } else if (agent.role == robots::MavRole::Passive) {
      a.role = AgentRole::PassiveMav;
      a.partner = instance_of[static_cast<std::size_t>(agent.partner)];
    } else {
      a.role = AgentRole::ActiveMav;
    }
    instance_agents.push_back(a);
  }
  AllocationInstance instance;
  Allocation allocation;
  PlanningSpaces spaces;
  if (!instance_agents.empty() && !offered.empty()) {
    const VisibilityModel visibility(*map_, sensors_.defaults.marker,
                                     config_.mapping.flight_altitude, fleet_params_.mav.height,
                                     config_.planning.assumed_elevated_height);
    start = Clock::now();
    const std::size_t before = offered.ugv.size();
    addViewpoints(offered, instance_agents, visibility);
    record.viewpoints = offered.ugv.size() - before;
    const double viewpoint_ms = millisecondsSince(start);
    PlanningTimes times;
    instance = buildInstance(*map_, instance_agents, offered, visibility, config_.planning, &times,
                             &spaces);
    record.times.distances = times.distances_ms;
    record.times.visibility = times.visibility_ms + viewpoint_ms;
    start = Clock::now();
    allocation = config_.exploration.allocator == AllocatorKind::Ip ? solveIp(instance, config_.ip)
                                                                    : solveGreedy(instance);
    record.times.allocation = millisecondsSince(start);
    if (allocation.status == "fallback" || allocation.status == "infeasible") ++ip_fallbacks_;
    if (config_.exploration.check_allocations) {
      record.violations = static_cast<int>(violations(instance, allocation).size());
      violations_ += record.violations;
    }
    record.objective = objective(instance, allocation);
    record.status = allocation.status;
    record.nodes = allocation.nodes;
  } else {
    instance.agents = instance_agents;
    allocation = emptyAllocation(instance);
    if (record.status.empty()) record.status = instance_agents.empty() ? "busy" : "nothing";
  }
  record.agents = static_cast<int>(instance_agents.size());

  // Send the goals: first the MAVs that leave their UGVs, then the joins.
  const std::vector<Candidate> candidates = offered.all();
  const double altitude = config_.mapping.flight_altitude;
  for (std::size_t a = 0; a < instance_agents.size(); ++a) {
    const int f = fleet_of[a];
    const int target = allocation.target[a];
    if (target < 0) continue;
    const robots::Agent& agent = *agents[static_cast<std::size_t>(f)];
    Task& task = tasks_[static_cast<std::size_t>(f)];
    task.target = candidates[static_cast<std::size_t>(target)];
    task.sent = now;
    task.collisions = agent.collisions;
    const Eigen::Vector2d from = instance_agents[a].position;
    if (agent.ugv) {
      // A path with a cell of margin where there is one.
      // Round the other UGVs where they stand (their bodies are not in the map).
      PlanningGrid around = spaces.ugv;
      for (std::size_t other = 0; other < n; ++other) {
        if (static_cast<int>(other) == f || !agents[other]->ugv) continue;
        closeDisc(around, agents[other]->pose().translation().head<2>(), kUgvKeepOut);
      }
      std::vector<Eigen::Vector2d> path = pathWithMargin(around, from, task.target.position);
      if (path.empty()) path = pathWithMargin(spaces.ugv, from, task.target.position);
      if (path.empty()) {
        task.kind = Task::Kind::Drive;
        fail(f, "no path");
        continue;
      }
      path.front() = agent.pose().translation().head<2>();
      fleet_->driveTo(f, path);
      task.kind = Task::Kind::Drive;
    } else {
      std::vector<Eigen::Vector2d> path = pathWithMargin(spaces.mav, from, task.target.position);
      if (path.empty()) {
        task.kind = Task::Kind::Fly;
        fail(f, "no path");
        continue;
      }
      // The MAV flies its estimate's path: in the world it is off by its estimate's error.
      const Eigen::Vector3d offset = agent.pose().translation() - estimatedPosition(f);
      std::vector<Eigen::Vector3d> flight;
      for (std::size_t k = 1; k < path.size(); ++k)
        flight.push_back(Eigen::Vector3d(path[k].x(), path[k].y(), altitude) +
                         Eigen::Vector3d(offset.x(), offset.y(), 0.0));
      if (flight.empty()) flight.push_back(Eigen::Vector3d(from.x(), from.y(), altitude) + offset);
      task.goal = flight.back();
      fleet_->flyTo(f, flight);
      task.kind = Task::Kind::Fly;
    }
    ++record.sent;
  }
  for (std::size_t a = 0; a < instance_agents.size(); ++a) {
    const int f = fleet_of[a];
    const robots::Agent& agent = *agents[static_cast<std::size_t>(f)];
    if (!agent.mav || agent.role != robots::MavRole::Active || allocation.target[a] >= 0 ||
        allocation.helper[a] < 0)
      continue;
    const int ugv = fleet_of[static_cast<std::size_t>(allocation.helper[a])];
    const Eigen::Vector2d from = instance_agents[a].position;
    const Eigen::Vector2d to =
        agents[static_cast<std::size_t>(ugv)]->pose().translation().head<2>();
    std::vector<Eigen::Vector2d> path = pathWithMargin(spaces.mav, from, to);
    const Eigen::Vector3d offset = agent.pose().translation() - estimatedPosition(f);
    std::vector<Eigen::Vector3d> approach;
    for (std::size_t k = 1; k < path.size(); ++k)
      approach.push_back(Eigen::Vector3d(path[k].x(), path[k].y(), altitude) +
                         Eigen::Vector3d(offset.x(), offset.y(), 0.0));
    try {
      fleet_->joinPartner(f, ugv, approach);
    } catch (const std::invalid_argument&) {
      continue;  // the UGV has a follower after all: the MAV stays active
    }
    Task& task = tasks_[static_cast<std::size_t>(f)];
    task.kind = Task::Kind::Join;
    task.sent = now;
    task.collisions = agent.collisions;
    ++record.joins;
  }

  // Nothing sent although agents were free: each offered target counts a failure (it gets
  // dropped after max_failures such iterations), and the simulation runs on a while.
  const bool anyone_busy = std::any_of(
      tasks_.begin(), tasks_.end(), [](const Task& task) { return task.kind != Task::Kind::None; });
  if (!completed_ && record.sent == 0 && record.joins == 0) {
    if (!anyone_busy && !instance_agents.empty()) {
      for (const Candidate& candidate : candidates)
        map_->recordFailure(candidate, "never allocated: no agent could take it");
    }
    next_plan_time_ = now + config_.exploration.idle_wait;
  } else {
    next_plan_time_ = now;
  }
  someone_freed_ = false;
  last_iteration_time_ = now;

  const MapQuality quality = quickQuality();
  record.coverage_F = quality.coverage_F;
  record.coverage_A = quality.coverage_A;
  record.map_error_F = quality.map_error_F;
  double distance = 0.0, pose_error = 0.0;
  int mavs = 0;
  for (std::size_t i = 0; i < n; ++i) {
    distance += agents[i]->distance.total();
    if (agents[i]->mav) {
      pose_error +=
          (estimatedPosition(static_cast<int>(i)) - agents[i]->pose().translation()).norm();
      ++mavs;
    }
  }
  record.distance_total = distance;
  record.mav_pose_error = mavs ? pose_error / mavs : 0.0;
  record.collisions = static_cast<int>(fleet_->collisions().size());
  record.role_transitions = static_cast<int>(fleet_->transitions().size());
  record.ip_fallbacks = ip_fallbacks_;
  iterations_.push_back(record);
  for (const IterationObserver& observer : observers_)
    observer(iterations_.back(), instance, allocation, offered);
}

StopReason Exploration::run(const std::function<bool()>& should_stop,
                            const std::function<void()>& progress) {
  const double rate = world_->params().physics_rate;
  const long sample_steps = std::max(1L, std::lround(config_.exploration.trajectory_period * rate));
  const long coverage_steps = std::max(1L, std::lround(config_.exploration.coverage_period * rate));
  const long progress_steps = std::lround(rate);
  const long last_step = std::lround(config_.exploration.max_sim_time * rate);
  for (;;) {
    const long step = world_->stepCount();
    if (step >= next_sample_step_) {
      sample();
      next_sample_step_ = step + sample_steps;
    }
    if (step >= next_coverage_step_) {
      const double coverage = coverageF();
      if (!t90_ && coverage >= 0.90) t90_ = fleet_->time();
      if (!t99_ && coverage >= 0.99) t99_ = fleet_->time();
      next_coverage_step_ = step + coverage_steps;
    }
    if (progress && step % progress_steps == 0 && step > 0) progress();
    if (should_stop && should_stop()) return stop_reason_ = StopReason::Interrupted;
    updateTasks();
    if (planningDue()) {
      plan();
      if (completed_) return stop_reason_ = StopReason::Completed;
    }
    if (step >= last_step) return stop_reason_ = StopReason::TimeLimit;
    fleet_->step();
  }
}

ExplorationMetrics Exploration::metrics() {
  ExplorationMetrics metrics;
  metrics.completed = completed_;
  metrics.reason = stop_reason_;
  metrics.sim_time = fleet_->time();
  metrics.iterations = static_cast<int>(iterations_.size());
  const world::GroundTruth truth = TeamMap::truthFor(
      scene_, map_->grid(), sensors::groundTruthParams(sensors_, map_->grid().resolution()));
  metrics.quality = map_->quality(truth, world_->solids());
  metrics.mav_pose_error_mean = pose_error_samples_ ? pose_error_sum_ / pose_error_samples_ : 0.0;
  metrics.mav_pose_error_max = pose_error_max_;
  for (const auto& agent : fleet_->agents()) {
    metrics.distance.emplace_back(agent->name, agent->distance.total());
    metrics.distance_total += agent->distance.total();
  }
  metrics.mean_distance_per_agent =
      fleet_->agents().empty() ? 0.0 : metrics.distance_total / fleet_->agents().size();
  metrics.collisions = static_cast<int>(fleet_->collisions().size());
  metrics.role_transitions = static_cast<int>(fleet_->transitions().size());
  metrics.ip_fallbacks = ip_fallbacks_;
  metrics.violations = violations_;
  metrics.t90 = t90_;
  metrics.t99 = t99_;
  std::size_t sum = 0, united = 0;
  const std::size_t cells = free_floor_.size();
  for (std::size_t c = 0; c < cells; ++c) {
    std::size_t count = 0;
    for (const std::vector<char>& mask : observed_) count += mask[c] != 0;
    sum += count;
    united += count > 0;
  }
  metrics.overlap_ratio = united ? static_cast<double>(sum) / united - 1.0 : 0.0;
  const std::vector<char> unmapped = map_->unmappedElevated();
  std::size_t unmapped_cells = 0;
  for (const char cell : unmapped) unmapped_cells += cell != 0;
  metrics.unmapped_elevated_area =
      unmapped_cells * map_->grid().resolution() * map_->grid().resolution();
  for (const DroppedTarget& dropped : map_->dropped())
    metrics.leftover.push_back(LeftoverTarget{dropped.kind, dropped.position, 0.0, dropped.reason});
  for (const Candidate& candidate : last_frontiers_.unreachable_targets) {
    metrics.leftover.push_back(LeftoverTarget{candidate.kind, candidate.position, candidate.gain,
                                              "unreachable: no MAV can get there"});
  }
  if (!completed_) {
    for (const Candidate& candidate : last_frontiers_.all()) {
      metrics.leftover.push_back(LeftoverTarget{candidate.kind, candidate.position, candidate.gain,
                                                "not explored when the run ended"});
    }
  }
  return metrics;
}

}  // namespace ugvmav::planner
