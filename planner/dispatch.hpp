// Turning one iteration's allocation into goals: a UGV sent to a target drives a path round the
// other UGVs, a MAV sent to a target flies its estimate's path at flight altitude, an active MAV
// the allocation makes join a UGV flies to it and becomes its passive follower. Each agent's Task
// records what it was given.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "planner/allocation.hpp"
#include "planner/clear_path.hpp"
#include "planner/distance_field.hpp"
#include "planner/planning.hpp"
#include "planner/task.hpp"
#include "robots/fleet.hpp"

namespace ugvmav::planner {

/// Distance from another UGV's centre within which a UGV's path does not go, m (two radii and a
/// margin).
inline constexpr double kUgvKeepOut = 0.6;

/// A path from `from` to `to` over `grid` (world, m; simplified) that keeps clear of closed cells
/// where space allows (planner::clearPath with its default settings); empty when `to` is
/// unreachable.
std::vector<Eigen::Vector2d> pathWithMargin(const PlanningGrid& grid, const Eigen::Vector2d& from,
                                            const Eigen::Vector2d& to);

/// Closes the cells of `grid` whose centres lie within `radius` m of `centre` (world, m).
void closeDisc(PlanningGrid& grid, const Eigen::Vector2d& centre, double radius);

/// The waypoints a MAV flies for a path planned from its estimate (world, m): every point of
/// `path` but the first (where it is) at `altitude`, shifted horizontally by `offset` (its true
/// minus its estimated position: in the world it is off by its estimate's error).
std::vector<Eigen::Vector3d> flightWaypoints(const std::vector<Eigen::Vector2d>& path,
                                             double altitude, const Eigen::Vector3d& offset);

/// Sends one allocation's goals to the fleet and notes them in the agents' tasks (fleet index).
class Dispatcher {
 public:
  /// Called for an agent whose target has no path (its task is set first): the agent, the reason.
  using Failure = std::function<void(int agent, const std::string& reason)>;

  /// Goals at `now` (s of simulation); MAVs fly at `flight_altitude` m.
  Dispatcher(robots::Fleet& fleet, std::vector<Task>& tasks, double flight_altitude, double now);

  /// Sends every agent of the instance (`fleet_of`: instance index -> fleet index; `agents`: their
  /// planning positions) that the allocation gives a target (index into `candidates`): UGVs over
  /// `spaces.ugv`, MAVs over `spaces.mav`. An agent without a path goes to `failure` with
  /// "no path". Returns how many were sent.
  int toTargets(const std::vector<int>& fleet_of, const std::vector<AllocationAgent>& agents,
                const Allocation& allocation, const std::vector<Candidate>& candidates,
                const PlanningSpaces& spaces, const Failure& failure);
  /// Sends the active MAVs the allocation gives no target but a UGV to join (its helper) on a
  /// path over `spaces.mav` to where that UGV is; one whose UGV turns out to have a follower
  /// stays active. Returns how many were sent.
  int joins(const std::vector<int>& fleet_of, const std::vector<AllocationAgent>& agents,
            const Allocation& allocation, const PlanningSpaces& spaces);
  /// Sends passive MAV `agent`, which lost its UGV, back to where that UGV is now on a path over
  /// `space` from `from` (its planning position, world, m); it trails the UGV from there
  /// (robots::Fleet::rejoinPartner). Its task is left as it is. False when there is no path.
  bool rejoin(int agent, const Eigen::Vector2d& from, const PlanningGrid& space);
  /// Sends UGV `ugv` over `space` to `to` (world, m; a viewpoint near a MAV held for a fix),
  /// whatever it was doing: its task becomes that Drive (Task::fetch). False when there is no
  /// path (its task is then None and it stands).
  bool fetch(int ugv, const Eigen::Vector2d& to, const PlanningGrid& space);

 private:
  /// Drives UGV `agent` from `from` to its task's target; false when there is no path.
  bool drive(int agent, const Eigen::Vector2d& from, const PlanningGrid& space);
  /// Flies MAV `agent` from `from` to its task's target; false when there is no path.
  bool fly(int agent, const Eigen::Vector2d& from, const PlanningGrid& space);
  /// The agent's true minus estimated position, m.
  Eigen::Vector3d estimateOffset(int agent) const;
  /// A path over `space` from `from` (world, m) to where UGV `ugv` (fleet index) is now; empty
  /// when there is none.
  std::vector<Eigen::Vector2d> pathToUgv(int ugv, const Eigen::Vector2d& from,
                                         const PlanningGrid& space) const;

  robots::Fleet& fleet_;
  std::vector<Task>& tasks_;
  double altitude_;
  double now_;
};

}  // namespace ugvmav::planner
