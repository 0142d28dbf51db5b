#include "planner/exploration_params.hpp"

namespace ugvmav::planner {

const world::KeyTable<ExplorationParams>& explorationKeys() {
  using K = world::KeyMaker<ExplorationParams>;
  using world::Range;
  static const world::KeyTable<ExplorationParams> keys = {
      K::choice("replan", {"all_arrived", "on_arrival"},
                "when a planning iteration happens: all_arrived (the paper's: every agent "
                "arrived, stuck or timed out) or on_arrival (each time an agent is free)",
                [](auto& s) -> auto& { return s.replan; }),
      K::number("iteration_timeout", Range::closed(1, 3600), "s",
                "an agent that has not reached its target this long after it was sent counts as "
                "stuck",
                [](auto& s) -> auto& { return s.iteration_timeout; }),
      K::number("stuck_cooldown", Range::closed(0, 3600), "s",
                "a target that got an agent stuck is not offered again for this long",
                [](auto& s) -> auto& { return s.stuck_cooldown; }),
      K::number("idle_wait", Range::closed(0.1, 600), "s",
                "simulation between iterations that sent nobody anywhere",
                [](auto& s) -> auto& { return s.idle_wait; }),
      K::number("fresh_fix_distance", Range::closed(0, 1e6), "m",
                "a MAV's sonar readings and passive depth frames join the maps only while it has "
                "flown at most this far since its last marker fix",
                [](auto& s) -> auto& { return s.fresh_fix_distance; }),
      K::number("explored_coverage", Range::closed(0, 1), "",
                "a run that finds nothing left worth exploring has completed only with at least "
                "this coverage of F (ground truth); below, it stops as exhausted",
                [](auto& s) -> auto& { return s.explored_coverage; }),
      K::flag("check_allocations",
              "check every allocation of a run against every constraint; the count is the "
              "summary's constraint_violations",
              [](auto& s) -> auto& { return s.check_allocations; }),
  };
  return keys;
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
