#include "planner/iteration.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "world/numeric.hpp"

namespace ugvmav::planner {
namespace {

// Gain of a viewpoint target, m²: next to nothing, so that it matters only through the MAV
// target it lets a UGV watch (and the greedy baseline, which takes moves of positive utility
// only, can take it once the MAV's move needs it).
constexpr double kViewpointGain = 0.01;

}  // namespace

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
      const Eigen::Vector2d centre = grid.centre(c, r);
      const double distance = (centre - point).norm();
      if (distance <= radius && distance < best) {
        best = distance;
        found = centre;
      }
    }
  }
  return found;
}

namespace {

constexpr int kSteps[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};

// Whether the 4-connected component of `open` holding cell `start` has at least `wanted` cells
// (the flood stops there). `visited` (grid-sized, all 0) is left all 0; `cells` gets the cells
// flooded (the whole component when it is smaller).
bool largeComponent(const OccupancyGrid& grid, const std::vector<char>& open, int start,
                    std::size_t wanted, std::vector<char>& visited, std::vector<int>& cells) {
  const int width = grid.width(), height = grid.height();
  cells.assign(1, start);
  std::vector<int> stack{start};
  visited[static_cast<std::size_t>(start)] = 1;
  while (!stack.empty() && cells.size() < wanted) {
    const int cell = stack.back();
    stack.pop_back();
    const int column = cell % width, row = cell / width;
    for (const auto& step : kSteps) {
      const int c = column + step[0], r = row + step[1];
      if (c < 0 || r < 0 || c >= width || r >= height) continue;
      const int next = r * width + c;
      if (visited[static_cast<std::size_t>(next)] || !open[static_cast<std::size_t>(next)])
        continue;
      visited[static_cast<std::size_t>(next)] = 1;
      cells.push_back(next);
      stack.push_back(next);
    }
  }
  for (const int cell : cells) visited[static_cast<std::size_t>(cell)] = 0;
  return cells.size() >= wanted;
}

}  // namespace

Eigen::Vector2d ugvPlanningPosition(const OccupancyGrid& grid, const std::vector<char>& open,
                                    const Eigen::Vector2d& position, double radius) {
  const Eigen::Vector2d snapped = nearestOpen(grid, open, position, kUgvSnapRadii * radius);
  int column = 0, row = 0;
  if (!grid.cellOf(snapped, column, row) ||
      !open[static_cast<std::size_t>(row) * grid.width() + column])
    return snapped;
  const auto wanted = static_cast<std::size_t>(
      std::ceil(kUgvMinIslandArea / (grid.resolution() * grid.resolution())));
  std::vector<char> visited(open.size(), 0);
  std::vector<int> island;
  if (largeComponent(grid, open, row * grid.width() + column, wanted, visited, island))
    return snapped;
  // In a small island: the nearest cell of a large one within the escape radius that the UGV
  // can get to over free cells (the inflated strip it came in by; never through a wall or
  // unknown space), nearest first, ties in row order.
  const double escape = kUgvEscapeRadii * radius;
  if (!grid.cellOf(position, column, row)) return snapped;
  const int width = grid.width(), height = grid.height();
  const std::vector<CellState>& states = grid.states();
  std::vector<char> reached(open.size(), 0);
  std::vector<std::pair<double, int>> around;
  std::vector<int> stack{row * width + column};
  reached[static_cast<std::size_t>(stack.front())] = 1;
  while (!stack.empty()) {
    const int cell = stack.back();
    stack.pop_back();
    const int cell_column = cell % width, cell_row = cell / width;
    if (open[static_cast<std::size_t>(cell)])
      around.emplace_back((grid.centre(cell_column, cell_row) - position).norm(), cell);
    for (const auto& step : kSteps) {
      const int c = cell_column + step[0], r = cell_row + step[1];
      if (c < 0 || r < 0 || c >= width || r >= height) continue;
      const int next = r * width + c;
      if (reached[static_cast<std::size_t>(next)] ||
          states[static_cast<std::size_t>(next)] != CellState::Free ||
          (grid.centre(c, r) - position).norm() > escape)
        continue;
      reached[static_cast<std::size_t>(next)] = 1;
      stack.push_back(next);
    }
  }
  std::sort(around.begin(), around.end());
  std::vector<char> small(open.size(), 0);  // cells known to lie in a small island
  for (const int cell : island) small[static_cast<std::size_t>(cell)] = 1;
  std::vector<int> cells;
  for (const auto& [distance, i] : around) {
    if (small[static_cast<std::size_t>(i)]) continue;
    if (largeComponent(grid, open, i, wanted, visited, cells))
      return grid.centre(i % width, i / width);
    for (const int cell : cells) small[static_cast<std::size_t>(cell)] = 1;  // flooded once
  }
  return snapped;
}

PlanningPositions planningPositions(TeamMap& map, const robots::Fleet& fleet,
                                    const std::vector<int>& members) {
  const auto& agents = fleet.agents();
  PlanningPositions positions;
  positions.of.assign(agents.size(), Eigen::Vector2d::Zero());
  const std::vector<char> mav_space = map.mavTraversable();
  std::vector<char> ugv_space;  // made when a UGV needs it
  const double ugv_radius = map.params().frontiers.robot_radius;
  for (const int i : members) {
    const robots::Agent& agent = *agents[static_cast<std::size_t>(i)];
    Eigen::Vector2d position = estimatedPosition(agent).head<2>();
    if (agent.kind() == robots::RobotKind::Mav) {
      position = nearestOpen(map.grid(), mav_space, position, kMavSnapRadius);
    } else {
      if (ugv_space.empty()) ugv_space = map.ugvTraversable();
      position = ugvPlanningPosition(map.grid(), ugv_space, position, ugv_radius);
    }
    positions.of[static_cast<std::size_t>(i)] = position;
    (agent.kind() == robots::RobotKind::Mav ? positions.mavs : positions.ugvs).push_back(position);
  }
  return positions;
}

int holdBackLongTrips(const AllocationInstance& instance, Allocation& allocation, double long_trip,
                      double ratio) {
  const std::size_t n = instance.agents.size();
  // Each agent's trip this iteration, m (negative: sent nowhere).
  std::vector<double> trip(n, -1.0);
  for (std::size_t a = 0; a < n; ++a) {
    const int target = allocation.target[a], helper = allocation.helper[a];
    if (target >= 0) {
      trip[a] = instance.distance[a][static_cast<std::size_t>(target)];
    } else if (helper >= 0 && instance.agents[a].role == AgentRole::ActiveMav) {
      trip[a] = instance.agent_distance[a][static_cast<std::size_t>(helper)];
    }
  }
  const Allocation allotted = allocation;
  int held = 0;
  auto holdBack = [&](std::size_t a) {
    allocation.target[a] = -1;
    allocation.helper[a] = -1;
    ++held;
  };
  for (std::size_t a = 0; a < n; ++a) {
    if (allotted.target[a] < 0 || !(trip[a] > long_trip)) continue;
    double others = -1.0;
    for (std::size_t b = 0; b < n; ++b) {
      if (b != a) others = std::max(others, trip[b]);
    }
    if (others >= 0.0 && trip[a] > ratio * others) holdBack(a);
  }
  if (held == 0) return 0;
  // A MAV whose target a held UGV was to watch from its own target is held too (one at a time,
  // in agent order, while that removes a violation; a held UGV stays, which may let it watch
  // from where it stands instead).
  std::size_t left = violations(instance, allocation).size();
  for (std::size_t a = 0; a < n && left > 0; ++a) {
    if (instance.agents[a].role == AgentRole::Ugv || allocation.target[a] < 0) continue;
    const int target = allocation.target[a], helper = allocation.helper[a];
    allocation.target[a] = -1;
    allocation.helper[a] = -1;
    const std::size_t now_left = violations(instance, allocation).size();
    if (now_left < left) {
      left = now_left;
      ++held;
    } else {
      allocation.target[a] = target;
      allocation.helper[a] = helper;
    }
  }
  // Keep the solver's allocation if a row is still violated (fewer y and z never break one) or
  // nobody would be sent anywhere (the iteration would count every target a failure).
  bool sent = false;
  for (std::size_t a = 0; a < n; ++a)
    sent = sent || allocation.target[a] >= 0 ||
           (allocation.helper[a] >= 0 && instance.agents[a].role == AgentRole::ActiveMav);
  if (left > 0 || !sent) {
    allocation = allotted;
    return 0;
  }
  return held;
}

bool nothingLeft(const FrontierSet& frontiers, const robots::Fleet& fleet,
                 const std::vector<int>& members) {
  if (!frontiers.empty()) return false;
  if (frontiers.unreachable == 0) return true;
  return std::none_of(members.begin(), members.end(), [&](int i) {
    const robots::Agent& agent = *fleet.agents()[static_cast<std::size_t>(i)];
    return agent.kind() == robots::RobotKind::Mav &&
           agent.state().role == robots::MavRole::Active;
  });
}

bool Exclusion::excludes(const Candidate& candidate) const {
  for (const Cooldown& c : cooldowns) {
    if (c.kind == candidate.kind && (c.position - candidate.position).norm() <= failure_radius)
      return true;
  }
  for (const Candidate& target : held) {
    const bool mav_target = target.kind != CandidateKind::Ugv;
    const bool mav_candidate = candidate.kind != CandidateKind::Ugv;
    const double apart = mav_target ? min_distance_mav : min_distance_ugv;
    if (mav_target == mav_candidate && (target.position - candidate.position).norm() < apart)
      return true;
  }
  return false;
}

void dropExpired(std::vector<Cooldown>& cooldowns, double now) {
  cooldowns.erase(std::remove_if(cooldowns.begin(), cooldowns.end(),
                                 [&](const Cooldown& c) { return c.until <= now; }),
                  cooldowns.end());
}

std::vector<Candidate> heldTargets(const std::vector<Task>& tasks,
                                   const std::vector<int>& members) {
  std::vector<Candidate> held;
  for (const int i : members) {
    const Task& task = tasks[static_cast<std::size_t>(i)];
    if (task.toTarget()) held.push_back(task.target);
  }
  return held;
}

FrontierSet withoutExcluded(const FrontierSet& frontiers, const Exclusion& exclusion) {
  FrontierSet offered = frontiers;
  auto excluded = [&](const Candidate& candidate) { return exclusion.excludes(candidate); };
  for (auto* list : {&offered.ugv, &offered.passive_mav, &offered.mav}) {
    list->erase(std::remove_if(list->begin(), list->end(), excluded), list->end());
  }
  return offered;
}

std::vector<int> freeAgents(const robots::Fleet& fleet, const std::vector<Task>& tasks,
                            const std::vector<int>& members) {
  std::vector<int> fleet_of;
  for (const int member : members) {
    const std::size_t i = static_cast<std::size_t>(member);
    if (tasks[i].kind != Task::Kind::None) continue;
    const robots::Agent& agent = *fleet.agents()[i];
    if (agent.kind() == robots::RobotKind::Mav && agent.state().role == robots::MavRole::Passive &&
        (agent.state().partner < 0 ||
         tasks[static_cast<std::size_t>(agent.state().partner)].kind != Task::Kind::None))
      continue;  // follows a busy UGV: busy too
    fleet_of.push_back(member);
  }
  return fleet_of;
}

std::vector<AllocationAgent> allocationAgents(const robots::Fleet& fleet,
                                              const std::vector<int>& fleet_of,
                                              const std::vector<Eigen::Vector2d>& positions) {
  const auto& agents = fleet.agents();
  std::vector<int> instance_of(agents.size(), -1);
  for (std::size_t a = 0; a < fleet_of.size(); ++a)
    instance_of[static_cast<std::size_t>(fleet_of[a])] = static_cast<int>(a);
  std::vector<AllocationAgent> instance_agents;
  for (const int f : fleet_of) {
    const robots::Agent& agent = *agents[static_cast<std::size_t>(f)];
    AllocationAgent a;
    a.name = agent.name();
    a.position = positions[static_cast<std::size_t>(f)];
    if (agent.kind() == robots::RobotKind::Ugv) {
      a.role = AgentRole::Ugv;
    } else if (agent.state().role == robots::MavRole::Passive) {
      a.role = AgentRole::PassiveMav;
      a.partner = instance_of[static_cast<std::size_t>(agent.state().partner)];
    } else {
      a.role = AgentRole::ActiveMav;
    }
    instance_agents.push_back(a);
  }
  return instance_agents;
}

void addViewpoints(TeamMap& map, FrontierSet& offered, const std::vector<AllocationAgent>& agents,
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

TeamAllocation allocate(TeamMap& map, FrontierSet& offered,
                        const std::vector<AllocationAgent>& agents, const PlannerConfig& config,
                        const sensors::MarkerParams& marker, double mav_body_height,
                        IterationRecord& record, world::ThreadPool* pool) {
  TeamAllocation result;
  record.agents = static_cast<int>(agents.size());
  // With no candidate left an active MAV still has a choice: to join a UGV (the ha term).
  const bool active_mav = std::any_of(agents.begin(), agents.end(), [](const AllocationAgent& a) {
    return a.role == AgentRole::ActiveMav;
  });
  if (agents.empty() || (offered.empty() && !active_mav)) {
    result.instance.agents = agents;
    result.allocation = emptyAllocation(result.instance);
    if (record.status.empty()) record.status = agents.empty() ? "busy" : "nothing";
    return result;
  }
  const VisibilityModel visibility(map, marker, config.mapping.flight_altitude, mav_body_height,
                                   config.planning.assumed_elevated_height);
  auto start = world::WallClock::now();
  const std::size_t before = offered.ugv.size();
  addViewpoints(map, offered, agents, visibility);
  record.viewpoints = offered.ugv.size() - before;
  const double viewpoint_ms = world::millisecondsSince(start);
  PlanningTimes times;
  result.instance = buildInstance(map, agents, offered, visibility, config.planning, &times,
                                  &result.spaces, pool);
  record.times.distances = times.distances_ms;
  record.times.visibility = times.visibility_ms + viewpoint_ms;
  start = world::WallClock::now();
  switch (config.exploration.allocator) {
    case AllocatorKind::Ip:
      result.allocation = solveIp(result.instance, config.ip);
      break;
    case AllocatorKind::Routes:
      result.allocation = solveRoutes(result.instance, config.routes, config.ip);
      break;
    case AllocatorKind::Greedy:
      if (config.exploration.greedy_spacing) {
        result.allocation = solveGreedy(result.instance);
      } else {
        AllocationInstance unspaced = result.instance;
        unspaced.min_distance_ugv = unspaced.min_distance_mav = 0.0;
        result.allocation = solveGreedy(unspaced);
      }
      break;
  }
  record.times.allocation = world::millisecondsSince(start);
  if (config.exploration.check_allocations)
    record.violations = static_cast<int>(violations(result.instance, result.allocation).size());
  record.objective = objective(result.instance, result.allocation);
  record.status = result.allocation.status;
  record.nodes = result.allocation.nodes;
  return result;
}

}  // namespace ugvmav::planner
