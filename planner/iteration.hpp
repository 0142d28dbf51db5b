// The parts of one team's planning iteration before the goals are sent: where the team's agents
// plan from, which candidates are left out (cool-downs, targets busy agents hold), which agents
// are free, the viewpoints added for MAV targets no UGV sees, and the allocation instance with
// its solution.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "planner/allocation.hpp"
#include "planner/mapping.hpp"
#include "planner/planner_config.hpp"
#include "planner/planning.hpp"
#include "planner/run_recorder.hpp"
#include "planner/task.hpp"
#include "robots/fleet.hpp"
#include "sensors/marker_tracker.hpp"

namespace ugvmav::planner {

/// Candidate::frontier of a viewpoint (a UGV target that belongs to no frontier).
inline constexpr int kViewpoint = -2;

/// How far a MAV's planning position may be moved into its traversable space, m: a MAV hovering
/// within the planner's clearance of a wall stands on a closed cell, from which nothing would be
/// reachable (the margin is its radius plus kMavClearance).
inline constexpr double kMavSnapRadius = 0.6;

/// The centre of the cell set in `open` (row by row over `grid`) nearest to `point` within
/// `radius` m (world); `point` itself when its own cell is set, it lies outside the grid or no
/// cell within reach is set.
Eigen::Vector2d nearestOpen(const OccupancyGrid& grid, const std::vector<char>& open,
                            const Eigen::Vector2d& point, double radius);

/// How far a UGV's planning position may be moved into its traversable space, in UGV radii
/// (frontiers.robot_radius): a UGV that squeezed through a gap narrower than its inflated
/// footprint, or was pushed near a wall, stands on an inflated cell, from which the frontier wave
/// and the distance fields would reach nothing (and the team would find nothing left to explore).
inline constexpr double kUgvSnapRadii = 2.0;
/// A UGV whose traversable cell lies in an island smaller than kUgvMinIslandArea (m²: a wedge
/// or a recess it entered through a strip that later mapping closed) plans from the nearest
/// traversable cell of a larger island within kUgvEscapeRadii of its radius that it reaches
/// over free cells (the way it came in; never through a wall or unknown space).
inline constexpr double kUgvEscapeRadii = 6.0;
inline constexpr double kUgvMinIslandArea = 1.0;

/// Where a UGV at `position` (world, m) plans from, in `open` (its traversable cells, row by row
/// over `grid`) for a UGV of `radius` m: see kUgvSnapRadii and kUgvEscapeRadii; `position`
/// itself when none of those applies.
Eigen::Vector2d ugvPlanningPosition(const OccupancyGrid& grid, const std::vector<char>& open,
                                    const Eigen::Vector2d& position, double radius);

/// Where a team's agents plan from (world, m): a UGV its true position, moved into the UGV
/// traversable space when it stands within kUgvSnapRadii of its radius of it, and out of a small
/// island of it (ugvPlanningPosition); a MAV its estimate, moved into the MAV traversable space
/// when it hovers within kMavSnapRadius of it.
struct PlanningPositions {
  std::vector<Eigen::Vector2d> of;          ///< per fleet index (zero outside the team)
  std::vector<Eigen::Vector2d> ugvs, mavs;  ///< the members' (scene order), for the frontiers
};
PlanningPositions planningPositions(TeamMap& map, const robots::Fleet& fleet,
                                    const std::vector<int>& members);

/// The candidates an iteration leaves out: within `failure_radius` m of a cool-down of their
/// kind, or closer than the minimum distance of their kind (m) to a target a busy agent holds
/// (UGV targets to UGV targets, MAV targets to MAV targets).
struct Exclusion {
  std::vector<Cooldown> cooldowns;
  std::vector<Candidate> held;  ///< the targets the team's busy agents are going to
  double failure_radius = 0.0, min_distance_ugv = 0.0, min_distance_mav = 0.0;
  bool excludes(const Candidate& candidate) const;
};

/// Removes the cool-downs that ended by `now` (s).
void dropExpired(std::vector<Cooldown>& cooldowns, double now);
/// The targets the members (fleet indices) hold: those of their Drive and Fly tasks.
std::vector<Candidate> heldTargets(const std::vector<Task>& tasks, const std::vector<int>& members);
/// `frontiers` without the candidates `exclusion` leaves out (order kept).
FrontierSet withoutExcluded(const FrontierSet& frontiers, const Exclusion& exclusion);

/// Whether a team whose iteration found `frontiers` has nothing left to explore: no candidate
/// any of its agents can reach, and either none that no agent can reach or no active MAV among
/// `members` (fleet indices). What a MAV can reach follows from where it hovers, so an active MAV
/// in a pocket that its team's map closed finds nothing for a while; a passive one rides with
/// its UGV, and then unreachable candidates are the map's, not a moment's.
bool nothingLeft(const FrontierSet& frontiers, const robots::Fleet& fleet,
                 const std::vector<int>& members);

/// Under the all_arrived policy the team waits for its slowest agent, so an agent sent to a
/// target farther than `long_trip` (its path length D, m) and more than `ratio` times the longest
/// trip of any other agent sent this iteration (to a target, or an active MAV to a UGV it joins)
/// is held back: it stays (a UGV waits, an active MAV hovers, a passive one keeps following; its
/// helper is dropped with it), and the next iteration, when the others have arrived, allots it
/// again. A MAV whose visibility needed a held UGV at its target is held with it. Nothing is held
/// back when no other agent is sent. Returns how many were; the allocation stays feasible.
int holdBackLongTrips(const AllocationInstance& instance, Allocation& allocation, double long_trip,
                      double ratio);

/// The members (fleet indices, scene order) free to take part in an instance: those without a
/// task, but not a passive MAV whose UGV is busy (it follows that UGV) or that has no UGV.
std::vector<int> freeAgents(const robots::Fleet& fleet, const std::vector<Task>& tasks,
                            const std::vector<int>& members);
/// The instance's agents for these fleet indices: names, roles, partners (instance indices) and
/// their planning positions (`positions`, per fleet index).
std::vector<AllocationAgent> allocationAgents(const robots::Fleet& fleet,
                                              const std::vector<int>& fleet_of,
                                              const std::vector<Eigen::Vector2d>& positions);

/// Beyond the paper: for each MAV target that no UGV sees from where it stands nor from a UGV
/// candidate, a UGV target without gain of its own (a viewpoint, frontier kViewpoint) from which
/// the tracker sees a MAV there, so that the FF pairs can send a UGV to watch it. Appended to
/// `offered.ugv`.
void addViewpoints(TeamMap& map, FrontierSet& offered, const std::vector<AllocationAgent>& agents,
                   const VisibilityModel& visibility);

/// One iteration's allocation: its instance, the allocation and the planning grids it used.
struct TeamAllocation {
  AllocationInstance instance;
  Allocation allocation;
  PlanningSpaces spaces;
};

/// Allocates `offered` (viewpoints added first) to `agents` over the team's map with the
/// configured allocator, checking the constraints when config.exploration.check_allocations;
/// with no agent, or no target and no active MAV (one may still join a UGV), the empty
/// allocation (status "busy" or "nothing" unless the record has one). Fills the record's
/// viewpoints, times, objective, status, nodes, violations, agents.
/// `marker` is the UGVs' tracker, `mav_body_height` m; `pool` (optional) computes the agents'
/// distance fields.
TeamAllocation allocate(TeamMap& map, FrontierSet& offered,
                        const std::vector<AllocationAgent>& agents, const PlannerConfig& config,
                        const sensors::MarkerParams& marker, double mav_body_height,
                        IterationRecord& record, world::ThreadPool* pool = nullptr);

}  // namespace ugvmav::planner
