#include "planner/exploration_params.hpp"

namespace ugvmav::planner {

const world::KeyTable<ExplorationParams>& explorationKeys() {
  using K = world::KeyMaker<ExplorationParams>;
  using world::Range;
  static const world::KeyTable<ExplorationParams> keys = {
      K::choice(
          "replan", {"all_arrived", "on_arrival"},
          "when a planning iteration happens: all_arrived (the paper's: every agent "
          "arrived, stuck or timed out) or on_arrival (each time an agent is free)",
          [](auto& s) -> auto& { return s.replan; }),
      K::number(
          "iteration_timeout", Range::closed(1, 3600), "s",
          "an agent that has not reached its target this long after its path would take "
          "at its top speed counts as stuck",
          [](auto& s) -> auto& { return s.iteration_timeout; }),
      K::number(
          "stuck_cooldown", Range::closed(0, 3600), "s",
          "a target that got an agent stuck is not offered again for this long",
          [](auto& s) -> auto& { return s.stuck_cooldown; }),
      K::number(
          "idle_wait", Range::closed(0.1, 600), "s",
          "simulation between iterations that sent nobody anywhere",
          [](auto& s) -> auto& { return s.idle_wait; }),
      K::number(
          "unreachable_wait", Range::closed(0, 1e6), "s",
          "a team whose iterations found no reachable candidate for this long is done, "
          "even while an active MAV of it may be in a pocket it could leave (it waits no "
          "longer: that MAV may be stranded for good)",
          [](auto& s) -> auto& { return s.unreachable_wait; }),
      K::number(
          "long_trip", Range::closed(0, 1e6), "m",
          "with replan all_arrived, an agent's trip longer than this and than "
          "long_trip_ratio times every other agent's trip of the iteration waits for the "
          "next iteration (the team would wait for that agent)",
          [](auto& s) -> auto& { return s.long_trip; }),
      K::number(
          "long_trip_ratio", Range::closed(1, 1e6), "", "see long_trip",
          [](auto& s) -> auto& { return s.long_trip_ratio; }),
      K::number(
          "max_wait", Range::closed(0, 1e6), "s",
          "with replan all_arrived, once a free agent has waited this long (since it was "
          "freed or since its team's last iteration) the team's free agents are planned for "
          "while the others keep their targets (0: all wait until every agent has arrived)",
          [](auto& s) -> auto& { return s.max_wait; }),
      K::number(
          "rejoin_distance", Range::open(0, 1e6), "m",
          "a passive MAV farther than this from its UGV has lost it (held behind a wall or "
          "a door frame, off the UGV's trail) and flies a planned path back to it",
          [](auto& s) -> auto& { return s.rejoin_distance; }),
      K::number(
          "max_mav_position_stddev", Range::closedOpen(0, 1e6), "m",
          "a MAV whose predicted position error (one standard deviation, from the distance "
          "it flew since its last marker fix) exceeds this holds where it is and a UGV of "
          "its team drives to it to fix its estimate (0: never)",
          [](auto& s) -> auto& { return s.max_mav_position_stddev; }),
      K::number(
          "fresh_fix_distance", Range::closed(0, 1e6), "m",
          "a MAV's sonar readings and passive depth frames join the maps only while it has "
          "flown at most this far since its last marker fix",
          [](auto& s) -> auto& { return s.fresh_fix_distance; }),
      K::number(
          "explored_coverage", Range::closed(0, 1), "",
          "a run that finds nothing left worth exploring has completed only with at least "
          "this coverage of F (ground truth); below, it stops as exhausted",
          [](auto& s) -> auto& { return s.explored_coverage; }),
      K::flag(
          "check_allocations",
          "check every allocation of a run against every constraint; the count is the "
          "summary's constraint_violations",
          [](auto& s) -> auto& { return s.check_allocations; }),
      K::flag(
          "greedy_spacing",
          "the greedy allocator keeps the minimum distances between the targets it allots "
          "(false: the incremental method without the spacing rule)",
          [](auto& s) -> auto& { return s.greedy_spacing; }),
  };
  return keys;
}

const char* toString(AllocatorKind kind) {
  switch (kind) {
    case AllocatorKind::Ip:
      return "ip";
    case AllocatorKind::Greedy:
      return "greedy";
    case AllocatorKind::Routes:
      return "routes";
  }
  return "?";
}

bool allocatorNamed(const std::string& name, AllocatorKind& kind) {
  for (const AllocatorKind candidate :
       {AllocatorKind::Ip, AllocatorKind::Greedy, AllocatorKind::Routes}) {
    if (name == toString(candidate)) {
      kind = candidate;
      return true;
    }
  }
  return false;
}

void ExplorationParams::validate() const {
  world::checkKeyRanges(explorationKeys(), *this, "planner");
  using world::checkRange;
  using world::Range;
  checkRange("planner.max_sim_time", max_sim_time, Range::openClosed(0, 1e6));
  checkRange("planner.mav_arrival_tolerance", mav_arrival_tolerance, Range::open(0, 5));
  checkRange("planner.trajectory_period", trajectory_period, Range::openClosed(0, 60));
  checkRange("planner.coverage_period", coverage_period, Range::openClosed(0, 60));
}

}  // namespace ugvmav::planner
