// Settings of the exploration loop (the scene's `planner:` keys replan, iteration_timeout,
// stuck_cooldown, idle_wait, explored_coverage; the run command's --allocator and
// --max-sim-time).
#pragma once

#include <string>

#include "world/settings.hpp"

namespace ugvmav::planner {

/// When a planning iteration happens: as in the paper, once every agent is free (arrived, stuck
/// or timed out), or each time one agent is free (busy agents keep their reserved targets).
enum class ReplanPolicy { AllArrived, OnArrival };

/// Which allocator a planning iteration uses: the paper's integer program, the greedy
/// incremental baseline, or the integer program over routes (solveRoutes).
enum class AllocatorKind { Ip, Greedy, Routes };

/// "ip", "greedy", "routes".
const char* toString(AllocatorKind kind);
/// The allocator named `name` ("ip", "greedy" or "routes"); false for any other name.
bool allocatorNamed(const std::string& name, AllocatorKind& kind);

/// Exploration-loop settings. Times in s of simulation, lengths in m.
struct ExplorationParams {
  ReplanPolicy replan = ReplanPolicy::AllArrived;
  AllocatorKind allocator = AllocatorKind::Ip;
  double max_sim_time = 1800.0;
  /// An agent that has not reached its target this long after its path would take at its top
  /// speed counts as stuck (timed out).
  double iteration_timeout = 60.0;
  /// A target that got an agent stuck is not offered again for this long.
  double stuck_cooldown = 60.0;
  /// Simulation run between iterations that sent nobody anywhere.
  double idle_wait = 2.0;
  /// A team whose iterations found no reachable candidate for this long, s, is done even while
  /// an active MAV of it might still find one (nothingLeft): it may be stranded for good.
  double unreachable_wait = 60.0;
  /// all_arrived: an agent's trip longer than this, m, and than long_trip_ratio times every other
  /// agent's trip of the iteration waits for the next one (holdBackLongTrips).
  double long_trip = 10.0;
  double long_trip_ratio = 3.0;
  /// all_arrived: once a free agent has waited this long (since it was freed or since its
  /// team's last iteration, whichever is later), s, the team's free agents are planned for
  /// while the others keep their targets; 0: they wait until all have arrived (the paper's).
  double max_wait = 0.0;
  /// A passive MAV at flight altitude further than this from its UGV, m, has lost it: it flies a
  /// planned path back to it (Exploration::rejoinLostFollowers). Beyond the 6.8 m of the UGV's
  /// trail it looks along; a MAV merely lagging is nearer.
  double rejoin_distance = 6.0;
  /// A MAV whose predicted position error (MavPoseEstimate::positionStddev, one standard
  /// deviation, m) exceeds this holds where it is and a UGV of its team drives to it, until a
  /// marker fix (Exploration::fetchDriftedMavs); 0: never.
  double max_mav_position_stddev = 0.5;
  /// A MAV has arrived within this of its target (horizontally and vertically).
  double mav_arrival_tolerance = 0.35;
  /// A MAV's sonar readings and passive depth frames join the maps only while it has flown at
  /// most this far, m, since its last marker fix (they are placed with its estimate).
  double fresh_fix_distance = 3.0;
  /// Trajectory samples every this many s.
  double trajectory_period = 0.1;
  /// Coverage sampled every this many s for t90/t99.
  double coverage_period = 1.0;
  /// A run whose teams find nothing left worth exploring has completed only when the ground
  /// truth's coverage of F is at least this (fraction); below, it stops as exhausted, not
  /// completed (the planner never sees the truth: this only names how the run ended).
  double explored_coverage = 0.99;
  /// Every allocation is checked against the constraints (planner.check_allocations; off by
  /// default, the same in every build type).
  bool check_allocations = false;
  /// The greedy allocator keeps the minimum distances between the targets it allots
  /// (planner.greedy_spacing; false: the incremental method without the spacing rule, whose
  /// agents may stack on neighbouring pieces of one frontier).
  bool greedy_spacing = true;
  /// Throws std::invalid_argument naming the setting.
  void validate() const;
};

/// The scene keys of the exploration loop (below planner:).
const world::KeyTable<ExplorationParams>& explorationKeys();

}  // namespace ugvmav::planner
