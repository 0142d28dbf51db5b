// Paths that keep clear: the shortest path over a planning grid with a cost that grows near
// closed cells (a costmap-style inflation cost, as in ROS move_base's inflation layer), and a
// simplification that never cuts closer to an obstacle than the path it shortens.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "planner/distance_field.hpp"

namespace ugvmav::planner {

/// How paths keep clear. Lengths in m.
struct ClearPathParams {
  /// Clearance from closed cells wanted where space allows (beyond the robot's footprint, which
  /// the traversable space already leaves out).
  double wanted_clearance = 0.35;
  /// A step at no clearance costs 1 + weight times its length; the extra falls linearly to 0 at
  /// the wanted clearance.
  double weight = 4.0;
  void validate() const;
};

/// Distance from each cell's centre to the nearest closed cell or the grid's edge, m (row by
/// row; 0 in closed cells), by a two-pass chamfer transform (exact along axes and diagonals).
std::vector<double> clearanceMap(const PlanningGrid& grid);

/// The cheapest path from `from` to `to` (world, m) over the open cells of `grid` (the start's
/// cell counts as open; a goal in a closed cell is reached through its best open neighbour and
/// then the goal point), simplified so that no shortcut passes closer to a closed cell than the
/// stretch of path it replaces (or the wanted clearance, whichever is less); `from` first and
/// `to` last. Empty when there is none.
std::vector<Eigen::Vector2d> clearPath(const PlanningGrid& grid, const Eigen::Vector2d& from,
                                       const Eigen::Vector2d& to,
                                       const ClearPathParams& params = {});

}  // namespace ugvmav::planner
