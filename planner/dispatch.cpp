#include "planner/dispatch.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "planner/iteration.hpp"

namespace ugvmav::planner {

std::vector<Eigen::Vector2d> pathWithMargin(const PlanningGrid& grid, const Eigen::Vector2d& from,
                                            const Eigen::Vector2d& to) {
  return clearPath(grid, from, to);
}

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

std::vector<Eigen::Vector3d> flightWaypoints(const std::vector<Eigen::Vector2d>& path,
                                             double altitude, const Eigen::Vector3d& offset) {
  std::vector<Eigen::Vector3d> flight;
  for (std::size_t k = 1; k < path.size(); ++k)
    flight.push_back(Eigen::Vector3d(path[k].x(), path[k].y(), altitude) +
                     Eigen::Vector3d(offset.x(), offset.y(), 0.0));
  return flight;
}

namespace {

// The length of a polyline, m.
template <typename Point>
double polylineLength(const std::vector<Point>& path) {
  double length = 0.0;
  for (std::size_t k = 1; k < path.size(); ++k) length += (path[k] - path[k - 1]).norm();
  return length;
}

}  // namespace

Dispatcher::Dispatcher(robots::Fleet& fleet, std::vector<Task>& tasks, double flight_altitude,
                       double now)
    : fleet_(fleet), tasks_(tasks), altitude_(flight_altitude), now_(now) {}

Eigen::Vector3d Dispatcher::estimateOffset(int agent) const {
  const robots::Agent& a = *fleet_.agents()[static_cast<std::size_t>(agent)];
  return a.pose().translation() - estimatedPosition(a);
}

std::vector<Eigen::Vector2d> Dispatcher::pathToUgv(int ugv, const Eigen::Vector2d& from,
                                                   const PlanningGrid& space) const {
  const Eigen::Vector2d to =
      fleet_.agents()[static_cast<std::size_t>(ugv)]->pose().translation().head<2>();
  return pathWithMargin(space, from, to);
}

int Dispatcher::toTargets(const std::vector<int>& fleet_of,
                          const std::vector<AllocationAgent>& agents, const Allocation& allocation,
                          const std::vector<Candidate>& candidates, const PlanningSpaces& spaces,
                          const Failure& failure) {
  int sent = 0;
  for (std::size_t a = 0; a < agents.size(); ++a) {
    const int f = fleet_of[a];
    const int target = allocation.target[a];
    if (target < 0) continue;
    const robots::Agent& agent = *fleet_.agents()[static_cast<std::size_t>(f)];
    Task& task = tasks_[static_cast<std::size_t>(f)];
    task.target = candidates[static_cast<std::size_t>(target)];
    task.fetch = false;
    task.sent = now_;
    task.collisions = agent.state().collisions;
    const bool ugv = agent.kind() == robots::RobotKind::Ugv;
    const bool went =
        ugv ? drive(f, agents[a].position, spaces.ugv) : fly(f, agents[a].position, spaces.mav);
    task.kind = ugv ? Task::Kind::Drive : Task::Kind::Fly;
    if (!went) {
      failure(f, "no path");
      continue;
    }
    ++sent;
  }
  return sent;
}

bool Dispatcher::drive(int f, const Eigen::Vector2d& from, const PlanningGrid& space) {
  const auto& agents = fleet_.agents();
  const Eigen::Vector2d to = tasks_[static_cast<std::size_t>(f)].target.position;
  // A path with a cell of margin where there is one, round the other UGVs where they stand
  // (their bodies are not in the map).
  PlanningGrid around = space;
  for (std::size_t other = 0; other < agents.size(); ++other) {
    if (static_cast<int>(other) == f || agents[other]->kind() != robots::RobotKind::Ugv) continue;
    closeDisc(around, agents[other]->pose().translation().head<2>(), kUgvKeepOut);
  }
  std::vector<Eigen::Vector2d> path = pathWithMargin(around, from, to);
  if (path.empty()) path = pathWithMargin(space, from, to);
  if (path.empty()) return false;
  path.front() = agents[static_cast<std::size_t>(f)]->pose().translation().head<2>();
  tasks_[static_cast<std::size_t>(f)].travel_time =
      polylineLength(path) / agents[static_cast<std::size_t>(f)]->ugvBody().params().max_speed;
  fleet_.driveTo(f, path);
  return true;
}

bool Dispatcher::fly(int f, const Eigen::Vector2d& from, const PlanningGrid& space) {
  Task& task = tasks_[static_cast<std::size_t>(f)];
  const std::vector<Eigen::Vector2d> path = pathWithMargin(space, from, task.target.position);
  if (path.empty()) return false;
  // The MAV flies its estimate's path: in the world it is off by its estimate's error.
  const Eigen::Vector3d offset = estimateOffset(f);
  std::vector<Eigen::Vector3d> flight = flightWaypoints(path, altitude_, offset);
  if (flight.empty()) flight.push_back(Eigen::Vector3d(from.x(), from.y(), altitude_) + offset);
  task.goal = flight.back();
  const robots::Agent& agent = *fleet_.agents()[static_cast<std::size_t>(f)];
  std::vector<Eigen::Vector3d> legs = {agent.pose().translation()};
  legs.insert(legs.end(), flight.begin(), flight.end());
  task.travel_time = polylineLength(legs) / agent.mavBody().params().max_speed;
  fleet_.flyTo(f, flight);
  return true;
}

int Dispatcher::joins(const std::vector<int>& fleet_of, const std::vector<AllocationAgent>& agents,
                      const Allocation& allocation, const PlanningSpaces& spaces) {
  int joins = 0;
  for (std::size_t a = 0; a < agents.size(); ++a) {
    const int f = fleet_of[a];
    const robots::Agent& agent = *fleet_.agents()[static_cast<std::size_t>(f)];
    if (agent.kind() != robots::RobotKind::Mav || agent.state().role != robots::MavRole::Active ||
        allocation.target[a] >= 0 || allocation.helper[a] < 0)
      continue;
    const int ugv = fleet_of[static_cast<std::size_t>(allocation.helper[a])];
    const std::vector<Eigen::Vector2d> path = pathToUgv(ugv, agents[a].position, spaces.mav);
    try {
      fleet_.joinPartner(f, ugv, flightWaypoints(path, altitude_, estimateOffset(f)));
    } catch (const std::invalid_argument&) {
      continue;  // the UGV has a follower after all: the MAV stays active
    }
    Task& task = tasks_[static_cast<std::size_t>(f)];
    task.kind = Task::Kind::Join;
    task.sent = now_;
    task.travel_time = 0.0;
    task.collisions = agent.state().collisions;
    ++joins;
  }
  return joins;
}

bool Dispatcher::fetch(int ugv, const Eigen::Vector2d& to, const PlanningGrid& space) {
  const robots::Agent& agent = *fleet_.agents()[static_cast<std::size_t>(ugv)];
  Task& task = tasks_[static_cast<std::size_t>(ugv)];
  task.target = Candidate{};
  task.target.kind = CandidateKind::Ugv;
  task.target.position = to;
  task.target.frontier = kViewpoint;
  task.fetch = true;
  task.sent = now_;
  task.collisions = agent.state().collisions;
  task.kind = Task::Kind::Drive;
  if (drive(ugv, agent.pose().translation().head<2>(), space)) return true;
  fleet_.driveTo(ugv, {});
  task.kind = Task::Kind::None;
  task.fetch = false;
  return false;
}

bool Dispatcher::rejoin(int agent, const Eigen::Vector2d& from, const PlanningGrid& space) {
  const robots::Agent& mav = *fleet_.agents()[static_cast<std::size_t>(agent)];
  const int ugv = mav.state().partner;
  if (ugv < 0) return false;
  const std::vector<Eigen::Vector2d> path = pathToUgv(ugv, from, space);
  if (path.empty()) return false;
  fleet_.rejoinPartner(agent, flightWaypoints(path, altitude_, estimateOffset(agent)));
  return true;
}

}  // namespace ugvmav::planner
