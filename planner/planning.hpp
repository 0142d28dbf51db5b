// One planning iteration's allocation instance built from a team's maps: path lengths from one
// distance field per agent, the visibility pairs FF and CF from the marker tracker's model with
// the line of sight through the current maps.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "planner/allocation.hpp"
#include "planner/distance_field.hpp"
#include "planner/mapping.hpp"
#include "sensors/marker_tracker.hpp"
#include "world/settings.hpp"
#include "world/thread_pool.hpp"

namespace ugvmav::planner {

/// Settings of the instance. Lengths in m.
struct PlanningParams {
  double resolution = 0.1;        ///< distance-field cell
  double min_distance_ugv = 1.0;  ///< C_G
  double min_distance_mav = 1.0;  ///< C_Q
  double distance_floor = 0.5;    ///< D is clamped below to this
  double join_gain = 0.001;       ///< the ha term's gain, m² (the paper: 1; see formulation.md)
  bool relaxed = false;           ///< planner.constraints = relaxed
  /// Height assumed for an elevated cell that no cloud point has measured yet (the line of
  /// sight passes over it only above this): office desks and tables are 0.72-0.75 m.
  double assumed_elevated_height = 0.8;
  void validate() const;
};

/// The scene keys of the planning settings (below planner:).
const world::KeyTable<PlanningParams>& planningKeys();

/// Whether a UGV standing at a floor position sees the marker of a MAV hovering at flight
/// altitude over another: the tracker's geometry (range, normal angle, field of view with the UGV
/// turning to face the MAV) and a line of sight through the team's maps (occupied cells outside
/// the elevated region block at every height, elevated cells below their cloud top or the
/// assumed height, unknown cells outside the region block).
class VisibilityModel {
 public:
  VisibilityModel(const TeamMap& map, const sensors::MarkerParams& marker, double flight_altitude,
                  double mav_body_height, double assumed_elevated_height);
  bool visible(const Eigen::Vector2d& ugv, const Eigen::Vector2d& mav) const;

 private:
  const TeamMap& map_;
  sensors::MarkerTracker tracker_;
  double marker_height_;
  double assumed_height_;
  std::vector<char> region_;
};

/// Wall-clock time of building an instance, ms.
struct PlanningTimes {
  double distances_ms = 0.0;
  double visibility_ms = 0.0;
};

/// The planning grids an instance was built on (for the agents' paths afterwards).
struct PlanningSpaces {
  PlanningGrid ugv;  ///< UGV traversable space at the planning resolution
  PlanningGrid mav;  ///< MAV traversable space at the planning resolution
};

/// The allocation instance for these agents (positions, roles, partners: positions and names are
/// taken from `agents`) and candidates: D from one distance field per agent (UGVs over the UGV
/// traversable space, MAVs over the MAV traversable space, both at params.resolution), D(u, m)
/// from each MAV's field at each UGV, FF over (UGV candidate, MAV candidate) pairs, CF over
/// (UGV, MAV candidate) pairs. With a `pool`, the agents' distance fields are computed on its
/// threads (the same instance).
AllocationInstance buildInstance(TeamMap& map, const std::vector<AllocationAgent>& agents,
                                 const FrontierSet& frontiers, const VisibilityModel& visibility,
                                 const PlanningParams& params, PlanningTimes* times = nullptr,
                                 PlanningSpaces* spaces = nullptr,
                                 world::ThreadPool* pool = nullptr);

}  // namespace ugvmav::planner
