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

// The centre of the cell set in `open` (row by row over `grid`) nearest to `point` within `radius`
// m; `point` itself when its own cell is set or no cell within reach is.
Eigen::Vector2d nearestOpen(const OccupancyGrid& grid, const std::vector<char>& open,
                            const Eigen::Vector2d& point, double radius) {
  int column = 0, row = 0;
  if (!grid.cellOf(point, column, row)) return point;
  if (open[static_cast<std::size_t>(row) * grid.width() + column]) return point;
  const int reach = static_cast<int>(std::ceil(radius / grid.resolution()));
  double best = std::numeric_limits<double>::infinity();
  Eigen::Vector2d found = point;
  for (int r = std::max(0, row - reach); r <= std::min(grid.height() - 1, row + reach); ++r) {
    for (int c = std::max(0, column - reach); c <= std::min(grid.width() - 1, column + reach);
         ++c) {
      if (!open[static_cast<std::size_t>(r) * grid.width() + c]) continue;
      const Eigen::Vector2d centre =
          grid.origin() + grid.resolution() * Eigen::Vector2d(c + 0.5, r + 0.5);
      const double distance = (centre - point).norm();
      if (distance <= radius && distance < best) {
        best = distance;
        found = centre;
      }
    }
  }
  return found;
}

// How far a MAV's planning position may be moved into its traversable space, m: a MAV hovering
// within the planner's clearance of a wall stands on a closed cell, from which nothing would be
// reachable (the margin is its radius plus kMavClearance).
constexpr double kMavSnapRadius = 0.6;

}  // namespace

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

// A target left out for a while after it got an agent stuck.
struct Cooldown {
  CandidateKind kind;
  Eigen::Vector2d position;
  double until;  // s
};

// A team: its agents, its own map and planning state (one team of everyone when centralized).
struct Exploration::Team {
  int id = 0;
  std::vector<int> members;  // fleet indices, scene order
  std::unique_ptr<TeamMap> map;
  std::vector<Cooldown> cooldowns;
  FrontierSet last_frontiers;
  bool done = false;            // its last iteration found no candidate
  double next_plan_time = 0.5;  // s: the first scans first
  double last_iteration_time = -1.0;
  bool someone_freed = true;
  double spread = 0.0;  // D of its UGVs when last computed, m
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
  config_.teams.validate();

  world_ = std::make_unique<world::World>(scene_);
  fleet_ = std::make_unique<robots::Fleet>(*world_, sensors_, backend, fleet_params_);
  Team first;
  first.map = std::make_unique<TeamMap>(scene_, config_.mapping,
                                        world::Rng::stream(scene_.seed, "team", "pose_noise"));
  const std::size_t agents = fleet_->agents().size();
  for (std::size_t i = 0; i < agents; ++i) first.members.push_back(static_cast<int>(i));
  team_of_.assign(agents, 0);
  last_partner_.assign(agents, -1);
  for (std::size_t i = 0; i < agents; ++i) last_partner_[i] = fleet_->agents()[i]->partner;
  const OccupancyGrid& grid = first.map->grid();
  teams_.push_back(std::move(first));
  tasks_.resize(agents);
  const std::size_t cells =
      static_cast<std::size_t>(grid.width()) * static_cast<std::size_t>(grid.height());
  observed_.assign(agents, std::vector<char>(cells, 0));
  const world::GroundTruth truth =
      TeamMap::truthFor(scene_, grid, sensors::groundTruthParams(sensors_, grid.resolution()));
  free_floor_.assign(cells, 0);
  elevated_truth_.assign(cells, 0);
  for (int row = 0; row < grid.height(); ++row) {
    for (int column = 0; column < grid.width(); ++column) {
      const std::size_t i = static_cast<std::size_t>(row) * grid.width() + column;
      const bool free = truth.freeFloor(column, row), elevated = truth.elevated(column, row);
      free_floor_[i] = free;
      elevated_truth_[i] = elevated;
      free_floor_total_ += free;
      elevated_total_ += elevated;
    }
  }
  fleet_->onMeasurement([this](const robots::Measurement& measurement) { observe(measurement); });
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
  TeamMap& map =
      *teams_[static_cast<std::size_t>(team_of_[static_cast<std::size_t>(measurement.agent)])].map;
  if (const auto* scan = std::get_if<sensors::LaserScan>(&measurement.data)) {
    // UGV poses are known (the paper's assumption; planner.pose_noise perturbs them).
    map.addScan(*scan, sensors::lrfPose(agent.pose(), agent.lrf->params()), &observed);
  } else if (const auto* sonar = std::get_if<sensors::SonarReading>(&measurement.data)) {
    // Sonar ranges are compared with the ground map cell by cell: only while the MAV's position
    // is fresh from a marker fix (a drifted position would show walls being passed over).
    if (agent.estimate->distanceSinceFix() <= config_.exploration.fresh_fix_distance)
      map.addSonar(*sonar, agent.sonar->params(), agent.estimate->pose().translation().head<2>());
  } else if (const auto* cloud = std::get_if<sensors::DepthCloud>(&measurement.data)) {
    // A MAV places its frames with its own (drifting) pose estimate.
    const Eigen::Isometry3d X_WC = sensors::depthOpticalPose(agent.estimate->pose());
    if (agent.role == robots::MavRole::Passive) {
      if (agent.estimate->distanceSinceFix() <= config_.exploration.fresh_fix_distance)
        map.addPassiveDepth(*cloud, X_WC);
    } else {
      map.addActiveDepth(*cloud, X_WC);
      const OccupancyGrid& grid = map.grid();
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
  const std::size_t cells = free_floor_.size();
  for (std::size_t i = 0; i < cells; ++i) {
    if (!free_floor_[i]) continue;
    for (const Team& team : teams_) {
      if (team.map->grid().states()[i] != CellState::Unknown) {
        ++known;
        break;
      }
    }
  }
  return free_floor_total_ ? static_cast<double>(known) / free_floor_total_ : 0.0;
}

MapQuality Exploration::quickQuality() const {
  // Over every team's map as if they were merged (TeamMap::mergeFrom): per cell the state of the
  // most certain log-odds, a top when any team has one.
  MapQuality quality;
  const OccupancyGrid& grid = teams_.front().map->grid();
  std::size_t free_known = 0, elevated_seen = 0, contradictions = 0;
  for (int row = 0; row < grid.height(); ++row) {
    for (int column = 0; column < grid.width(); ++column) {
      const std::size_t i = static_cast<std::size_t>(row) * grid.width() + column;
      const TeamMap* surest = teams_.front().map.get();
      bool top = false;
      for (const Team& team : teams_) {
        if (std::abs(team.map->grid().logOdds(column, row)) >
            std::abs(surest->grid().logOdds(column, row)))
          surest = team.map.get();
        top = top || team.map->aerial().hasTop(column, row);
      }
      if (elevated_truth_[i]) elevated_seen += top;
      const CellState state = surest->grid().state(column, row);
      if (state == CellState::Unknown) continue;
      ++quality.known_cells;
      free_known += free_floor_[i] != 0;
      contradictions += (state == CellState::Free) != (free_floor_[i] != 0);
    }
  }
  quality.coverage_F =
      free_floor_total_ ? static_cast<double>(free_known) / free_floor_total_ : 0.0;
  quality.coverage_A = elevated_total_ ? static_cast<double>(elevated_seen) / elevated_total_ : 0.0;
  quality.map_error_F =
      quality.known_cells ? static_cast<double>(contradictions) / quality.known_cells : 0.0;
  return quality;
}

const TeamMap& Exploration::map() const {
  if (teams_.size() == 1) return *teams_.front().map;
  merged_ = std::make_unique<TeamMap>(*teams_.front().map);
  for (std::size_t t = 1; t < teams_.size(); ++t) merged_->mergeFrom(*teams_[t].map);
  return *merged_;
}

std::vector<TeamView> Exploration::teams() const {
  std::vector<TeamView> views;
  for (const Team& team : teams_) views.push_back(TeamView{team.id, team.members, team.map.get()});
  return views;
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
    sample.team = teams_[static_cast<std::size_t>(team_of_[i])].id;
    trajectories_.push_back(sample);
  }
}

void Exploration::fail(int agent, const std::string& reason) {
  Task& task = tasks_[static_cast<std::size_t>(agent)];
  Team& team = teams_[static_cast<std::size_t>(team_of_[static_cast<std::size_t>(agent)])];
  if (task.kind == Task::Kind::Drive || task.kind == Task::Kind::Fly) {
    failures_.push_back(TargetFailure{fleet_->time(), agent, task.target, reason});
    if (task.target.frontier != kViewpoint) team.map->recordFailure(task.target, reason);
    team.cooldowns.push_back(Cooldown{task.target.kind, task.target.position,
                                      fleet_->time() + config_.exploration.stuck_cooldown});
  }
  task.kind = Task::Kind::None;
  team.someone_freed = true;
}

void Exploration::arrived(int agent) {
  Task& task = tasks_[static_cast<std::size_t>(agent)];
  // Reaching a target normally takes it away (the frontier is seen); one that is still offered
  // near there after max_failures visits is dropped (a top too close to the depth sensor, a
  // frontier the LRF cannot close from there).
  Team& team = teams_[static_cast<std::size_t>(team_of_[static_cast<std::size_t>(agent)])];
  if (task.target.frontier != kViewpoint)
    team.map->recordFailure(task.target, "reached, but it stayed a frontier");
  task.kind = Task::Kind::None;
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
      teams_[static_cast<std::size_t>(team_of_[i])].someone_freed = true;
    }
  }
}

bool Exploration::planningDue(const Team& team) const {
  const double now = fleet_->time();
  if (now + 1e-9 < team.next_plan_time) return false;
  bool any_free = false, all_free = true;
  for (const int i : team.members) {
    const bool free = tasks_[static_cast<std::size_t>(i)].kind == Task::Kind::None;
    any_free = any_free || free;
    all_free = all_free && free;
  }
  if (config_.exploration.replan == ReplanPolicy::AllArrived) return all_free;
  if (!any_free) return false;
  return team.someone_freed ||
         now - team.last_iteration_time >= config_.exploration.idle_wait - 1e-9;
}

void Exploration::addViewpoints(TeamMap& map, FrontierSet& offered,
                                const std::vector<AllocationAgent>& agents,
                                const VisibilityModel& visibility) {
  std::vector<Eigen::Vector2d> ugvs;
  for (const AllocationAgent& agent : agents) {
    if (agent.role == AgentRole::Ugv) ugvs.push_back(agent.position);
  }
  if (ugvs.empty()) return;
  const std::vector<char> traversable = map.ugvTraversable();
  const OccupancyGrid& grid = map.grid();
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

void Exploration::plan(Team& team) {
  const double now = fleet_->time();
  const auto& agents = fleet_->agents();
  const std::size_t n = agents.size();
  TeamMap& map = *team.map;
  IterationRecord record;
  record.index = static_cast<int>(iterations_.size());
  record.sim_time = now;
  record.times.mapping = mapping_ms_;
  mapping_ms_ = 0.0;
  record.times.partitioning = partitioning_ms_;
  partitioning_ms_ = 0.0;
  record.team = team.id;
  record.ugv_spread = team.spread;

  // Candidates from the team's positions (UGVs: true; MAVs: their estimates, moved into the MAV
  // traversable space when they hover within its margin of a wall).
  auto start = Clock::now();
  std::vector<Eigen::Vector2d> planning_position(n);
  std::vector<Eigen::Vector2d> ugv_positions, mav_positions;
  const std::vector<char> mav_space = map.mavTraversable();
  for (const int i : team.members) {
    Eigen::Vector2d position = estimatedPosition(i).head<2>();
    if (agents[static_cast<std::size_t>(i)]->mav)
      position = nearestOpen(map.grid(), mav_space, position, kMavSnapRadius);
    planning_position[static_cast<std::size_t>(i)] = position;
    (agents[static_cast<std::size_t>(i)]->mav ? mav_positions : ugv_positions).push_back(position);
  }
  FrontierSet frontiers = map.frontiers(ugv_positions, mav_positions);
  record.times.frontiers = millisecondsSince(start);
  record.frontiers_ugv_ms = frontiers.ugv_ms;
  record.frontiers_cloud_ms = frontiers.cloud_ms;
  record.frontiers_aerial_ms = frontiers.aerial_ms;
  record.ugv_candidates = frontiers.ugv.size();
  record.passive_mav_candidates = frontiers.passive_mav.size();
  record.mav_candidates = frontiers.mav.size();
  record.unreachable = frontiers.unreachable;
  team.last_frontiers = frontiers;
  team.done = frontiers.empty();
  completed_ = std::all_of(teams_.begin(), teams_.end(), [](const Team& t) { return t.done; });
  refreshLastFrontiers();
  if (team.done) record.status = completed_ ? "complete" : "team done";

  // Leave out targets in their cool-down and those reserved by the team's busy agents (the other
  // teams' are not known to it).
  std::vector<Cooldown>& cooldowns = team.cooldowns;
  cooldowns.erase(std::remove_if(cooldowns.begin(), cooldowns.end(),
                                 [&](const Cooldown& c) { return c.until <= now; }),
                  cooldowns.end());
  const double radius = config_.mapping.failure_radius;
  auto excluded = [&](const Candidate& candidate) {
    for (const Cooldown& c : cooldowns) {
      if (c.kind == candidate.kind && (c.position - candidate.position).norm() <= radius)
        return true;
    }
    for (const int i : team.members) {
      const Task& task = tasks_[static_cast<std::size_t>(i)];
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
  if (!team.done) {
    for (const int member : team.members) {
      const std::size_t i = static_cast<std::size_t>(member);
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
    a.position = planning_position[static_cast<std::size_t>(f)];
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
    const VisibilityModel visibility(map, sensors_.defaults.marker, config_.mapping.flight_altitude,
                                     fleet_params_.mav.height,
                                     config_.planning.assumed_elevated_height);
    start = Clock::now();
    const std::size_t before = offered.ugv.size();
    addViewpoints(map, offered, instance_agents, visibility);
    record.viewpoints = offered.ugv.size() - before;
    const double viewpoint_ms = millisecondsSince(start);
    PlanningTimes times;
    instance =
        buildInstance(map, instance_agents, offered, visibility, config_.planning, &times, &spaces);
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
  const bool anyone_busy = std::any_of(team.members.begin(), team.members.end(), [&](int i) {
    return tasks_[static_cast<std::size_t>(i)].kind != Task::Kind::None;
  });
  if (!team.done && record.sent == 0 && record.joins == 0) {
    if (!anyone_busy && !instance_agents.empty()) {
      for (const Candidate& candidate : candidates)
        map.recordFailure(candidate, "never allocated: no agent could take it");
    }
    team.next_plan_time = now + config_.exploration.idle_wait;
  } else if (team.done) {
    team.next_plan_time = now + config_.exploration.idle_wait;  // waits for the other teams
  } else {
    team.next_plan_time = now;
  }
  team.someone_freed = false;
  team.last_iteration_time = now;
  for (std::size_t i = 0; i < n; ++i) {
    if (agents[i]->mav && agents[i]->partner >= 0) last_partner_[i] = agents[i]->partner;
  }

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
  record.partition_events = partition_events_;
  record.merge_events = merge_events_;
  for (std::size_t i = 0; i < n; ++i)
    record.agent_teams.push_back(teams_[static_cast<std::size_t>(team_of_[i])].id);
  iterations_.push_back(record);
  for (const IterationObserver& observer : observers_)
    observer(iterations_.back(), instance, allocation, offered);
}

StopReason Exploration::run(const std::function<bool()>& should_stop,
                            const std::function<void()>& progress,
                            const std::function<void()>& after_step) {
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
      const auto per_agent = [&] {
        double total = 0.0;
        for (const auto& agent : fleet_->agents()) total += agent->distance.total();
        return fleet_->agents().empty() ? 0.0 : total / fleet_->agents().size();
      };
      if (!t90_ && coverage >= 0.90) {
        t90_ = fleet_->time();
        distance_at_90_ = per_agent();
      }
      if (!t99_ && coverage >= 0.99) {
        t99_ = fleet_->time();
        distance_at_99_ = per_agent();
      }
      next_coverage_step_ = step + coverage_steps;
    }
    if (progress && step % progress_steps == 0 && step > 0) progress();
    if (should_stop && should_stop()) return stop_reason_ = StopReason::Interrupted;
    updateTasks();
    if (std::any_of(teams_.begin(), teams_.end(),
                    [&](const Team& team) { return planningDue(team); })) {
      if (config_.teams.distributed) reorganize();
      for (std::size_t t = 0; t < teams_.size(); ++t) {
        if (planningDue(teams_[t])) plan(teams_[t]);
      }
      if (completed_) return stop_reason_ = StopReason::Completed;
    }
    if (step >= last_step) return stop_reason_ = StopReason::TimeLimit;
    fleet_->step();
    if (after_step) after_step();
  }
}

void Exploration::refreshLastFrontiers() {
  if (teams_.size() == 1) {
    last_frontiers_ = teams_.front().last_frontiers;
    return;
  }
  FrontierSet all;
  for (const Team& team : teams_) {
    const FrontierSet& f = team.last_frontiers;
    all.ugv.insert(all.ugv.end(), f.ugv.begin(), f.ugv.end());
    all.passive_mav.insert(all.passive_mav.end(), f.passive_mav.begin(), f.passive_mav.end());
    all.mav.insert(all.mav.end(), f.mav.begin(), f.mav.end());
    all.unreachable_targets.insert(all.unreachable_targets.end(), f.unreachable_targets.begin(),
                                   f.unreachable_targets.end());
    all.unreachable += f.unreachable;
  }
  last_frontiers_ = std::move(all);
}

UgvGraph Exploration::teamGraph(Team& team, const std::vector<int>& ugvs) const {
  std::vector<Eigen::Vector2d> positions;
  for (const int i : ugvs)
    positions.push_back(
        fleet_->agents()[static_cast<std::size_t>(i)]->pose().translation().head<2>());
  const PlanningGrid space =
      coarsen(team.map->grid(), team.map->ugvTraversable(), config_.planning.resolution);
  return ugvGraph(team.map->grid(), space, positions, config_.teams.max_ugv_distance);
}

std::vector<int> Exploration::ugvsOf(const Team& team) const {
  std::vector<int> ugvs;
  for (const int i : team.members) {
    if (fleet_->agents()[static_cast<std::size_t>(i)]->ugv) ugvs.push_back(i);
  }
  return ugvs;
}

void Exploration::reorganize() {
  const auto start = Clock::now();
  const auto& agents = fleet_->agents();
  // Teams that meet merge: two of their UGVs within comm_range by either team's map.
  const double range = config_.teams.comm_range;
  for (bool merged = config_.teams.merge_on_meet; merged;) {
    merged = false;
    for (std::size_t a = 0; a < teams_.size() && !merged; ++a) {
      for (std::size_t b = a + 1; b < teams_.size() && !merged; ++b) {
        const std::vector<int> first = ugvsOf(teams_[a]), second = ugvsOf(teams_[b]);
        // d_ij is never shorter than the straight line: only pairs within range on the floor
        // need the maps (either team's map showing them in range is enough).
        for (const int i : first) {
          for (const int j : second) {
            if (merged) break;
            if ((agents[static_cast<std::size_t>(i)]->pose().translation() -
                 agents[static_cast<std::size_t>(j)]->pose().translation())
                    .head<2>()
                    .norm() > range)
              continue;
            for (Team* team : {&teams_[a], &teams_[b]}) {
              if (!merged && teamGraph(*team, {i, j}).distance[0][1] <= range) merged = true;
            }
          }
        }
        if (!merged) continue;
        Team& kept = teams_[a];
        Team& gone = teams_[b];
        TeamEvent event;
        event.time = fleet_->time();
        event.kind = "merge";
        event.teams = {kept.id, gone.id};
        kept.map->mergeFrom(*gone.map);
        kept.members.insert(kept.members.end(), gone.members.begin(), gone.members.end());
        std::sort(kept.members.begin(), kept.members.end());
        // Cool-downs both inherited from the team they split from are kept once.
        for (const Cooldown& theirs : gone.cooldowns) {
          const bool known =
              std::any_of(kept.cooldowns.begin(), kept.cooldowns.end(), [&](const Cooldown& c) {
                return c.kind == theirs.kind && c.position == theirs.position &&
                       c.until == theirs.until;
              });
          if (!known) kept.cooldowns.push_back(theirs);
        }
        kept.id = std::min(kept.id, gone.id);
        kept.done = false;
        kept.someone_freed = true;
        kept.next_plan_time = std::max(kept.next_plan_time, gone.next_plan_time);
        event.members = {teams_[a].members};
        teams_.erase(teams_.begin() + static_cast<std::ptrdiff_t>(b));
        team_events_.push_back(event);
        ++merge_events_;
      }
    }
  }
  for (std::size_t t = 0; t < teams_.size(); ++t) {
    for (const int i : teams_[t].members)
      team_of_[static_cast<std::size_t>(i)] = static_cast<int>(t);
  }
  // Due teams whose UGVs dispersed split (the new teams are due as well).
  const std::size_t before = teams_.size();
  for (std::size_t t = 0; t < before; ++t) {
    if (planningDue(teams_[t])) maybeSplit(t);
  }
  partitioning_ms_ += millisecondsSince(start);
}

bool Exploration::maybeSplit(std::size_t index) {
  const auto& agents = fleet_->agents();
  const std::vector<int> ugvs = ugvsOf(teams_[index]);
  teams_[index].spread = 0.0;
  if (ugvs.size() < 2) return false;
  const UgvGraph graph = teamGraph(teams_[index], ugvs);
  teams_[index].spread = graph.spread();
  if (graph.spread() <= config_.teams.partition_threshold) return false;
  const TeamPartition partition = splitTeams(graph, config_.teams.comm_range);
  if (partition.teams < 2) return false;
  // The team of each agent: a UGV's part; a MAV goes with the UGV it follows or last followed.
  std::vector<int> part_of(agents.size(), -1);
  for (std::size_t u = 0; u < ugvs.size(); ++u)
    part_of[static_cast<std::size_t>(ugvs[u])] = partition.team[u];
  for (const int i : teams_[index].members) {
    const std::size_t m = static_cast<std::size_t>(i);
    if (!agents[m]->mav) continue;
    const int partner = agents[m]->partner >= 0 ? agents[m]->partner : last_partner_[m];
    if (partner >= 0 && part_of[static_cast<std::size_t>(partner)] >= 0) {
      part_of[m] = part_of[static_cast<std::size_t>(partner)];
      continue;
    }
    // No partner in the team: the part of the nearest UGV (the first UGV's if none is finite).
    part_of[m] = part_of[static_cast<std::size_t>(ugvs.front())];
    double best = std::numeric_limits<double>::infinity();
    for (const int u : ugvs) {
      const double d = (agents[m]->pose().translation() -
                        agents[static_cast<std::size_t>(u)]->pose().translation())
                           .head<2>()
                           .norm();
      if (d < best) {
        best = d;
        part_of[m] = part_of[static_cast<std::size_t>(u)];
      }
    }
  }
  Team& old = teams_[index];
  std::vector<Team> parts_made(static_cast<std::size_t>(partition.teams));
  for (std::size_t p = 0; p < parts_made.size(); ++p) {
    Team& made = parts_made[p];
    made.id = next_team_id_++;
    made.map = std::make_unique<TeamMap>(*old.map);  // from now on its own copy
    made.cooldowns = old.cooldowns;
    made.next_plan_time = old.next_plan_time;
    made.last_iteration_time = old.last_iteration_time;
    made.someone_freed = true;
  }
  for (const int i : old.members)
    parts_made[static_cast<std::size_t>(part_of[static_cast<std::size_t>(i)])].members.push_back(i);
  // Each part's D from the graph already made (same map, same positions).
  for (std::size_t u = 0; u < ugvs.size(); ++u) {
    for (std::size_t v = u + 1; v < ugvs.size(); ++v) {
      if (partition.team[u] == partition.team[v])
        parts_made[static_cast<std::size_t>(partition.team[u])].spread += graph.distance[u][v];
    }
  }
  teams_[index] = std::move(parts_made.front());
  for (std::size_t p = 1; p < parts_made.size(); ++p) teams_.push_back(std::move(parts_made[p]));
  for (std::size_t t = 0; t < teams_.size(); ++t) {
    for (const int i : teams_[t].members)
      team_of_[static_cast<std::size_t>(i)] = static_cast<int>(t);
  }
  TeamEvent event;
  event.time = fleet_->time();
  event.kind = "split";
  event.spread = graph.spread();
  event.cut = partition.cut;
  event.metis_cut = partition.metis_cut;
  event.metis_worse = partition.metis_worse;
  event.from_components = partition.from_components;
  for (std::size_t p = 0; p < parts_made.size(); ++p) {
    const Team& made = teams_[p == 0 ? index : teams_.size() - parts_made.size() + p];
    event.teams.push_back(made.id);
    event.members.push_back(made.members);
  }
  team_events_.push_back(event);
  ++partition_events_;
  return true;
}

ExplorationMetrics Exploration::metrics() {
  ExplorationMetrics metrics;
  metrics.completed = completed_;
  metrics.reason = stop_reason_;
  metrics.sim_time = fleet_->time();
  metrics.iterations = static_cast<int>(iterations_.size());
  // Distributed: the teams' maps merged, as when the robots are back and share what they have.
  TeamMap merged = map();
  const world::GroundTruth truth = TeamMap::truthFor(
      scene_, merged.grid(), sensors::groundTruthParams(sensors_, merged.grid().resolution()));
  metrics.quality = merged.quality(truth, world_->solids());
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
  metrics.distance_per_agent_at_90 = distance_at_90_;
  metrics.distance_per_agent_at_99 = distance_at_99_;
  std::size_t sum = 0, united = 0;
  const std::size_t cells = free_floor_.size();
  for (std::size_t c = 0; c < cells; ++c) {
    std::size_t count = 0;
    for (const std::vector<char>& mask : observed_) count += mask[c] != 0;
    sum += count;
    united += count > 0;
  }
  metrics.overlap_ratio = united ? static_cast<double>(sum) / united - 1.0 : 0.0;
  const std::vector<char> unmapped = merged.unmappedElevated();
  std::size_t unmapped_cells = 0;
  for (const char cell : unmapped) unmapped_cells += cell != 0;
  metrics.unmapped_elevated_area =
      unmapped_cells * merged.grid().resolution() * merged.grid().resolution();
  for (const DroppedTarget& dropped : merged.dropped())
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
  metrics.partition_events = partition_events_;
  metrics.merge_events = merge_events_;
  for (std::size_t i = 0; i < team_of_.size(); ++i)
    metrics.teams.push_back(teams_[static_cast<std::size_t>(team_of_[i])].id);
  metrics.team_events = team_events_;
  return metrics;
}

}  // namespace ugvmav::planner
