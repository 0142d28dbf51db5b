// Path lengths for the allocation's D(i, j): one distance field per agent over its own
// traversable space at the planning resolution (Dijkstra with a bucket queue, 8-connected).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "planner/occupancy_grid.hpp"

namespace ugvmav::planner {

/// A coarse grid of traversable cells for path planning.
struct PlanningGrid {
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();  ///< world position of cell (0, 0)'s corner, m
  int width = 0, height = 0;
  double resolution = 0.1;  ///< m
  std::vector<char> open;   ///< row by row
  /// The cell holding a world point; false outside.
  bool cellOf(const Eigen::Vector2d& point, int& column, int& row) const;
};

/// The planning grid of a traversable mask over `grid`'s cells (row by row): cells of
/// `resolution` m (a whole multiple of the grid's), open when any fine cell in them is open.
PlanningGrid coarsen(const OccupancyGrid& grid, const std::vector<char>& fine_open,
                     double resolution);

/// Path lengths from one start, m: 8-connected moves (no corner cutting past a closed cell),
/// steps of 1 and 1.4 cells (the octile metric: exact along the axes, 1 % short along the
/// diagonals, up to 8 % long in between).
class DistanceField {
 public:
  /// Dijkstra from `start` (its cell counts as open); stops early once every cell of `goals` is
  /// settled (empty: the whole reachable space).
  DistanceField(const PlanningGrid& grid, const Eigen::Vector2d& start,
                const std::vector<Eigen::Vector2d>& goals = {});
  /// Path length to a point, m: its cell's distance, or through the best open neighbour when its
  /// own cell is closed (a target on an obstacle's edge); infinity when unreachable or not
  /// settled.
  double at(const Eigen::Vector2d& point) const;
  /// The shortest path from the start to a point, as cell centres (world, m) from the start's
  /// cell to the point's (or, for a closed cell, its best open neighbour's), with the point
  /// itself appended last; empty when at(point) is infinite.
  std::vector<Eigen::Vector2d> pathTo(const Eigen::Vector2d& point) const;

 private:
  /// The settled cell at(point) measures to (the point's or its best neighbour's), or -1.
  int reachedCell(const Eigen::Vector2d& point) const;

  Eigen::Vector2d origin_;
  int width_, height_;
  double resolution_;
  std::vector<std::uint32_t> cost_;  // in fifths of a cell; unreached: the maximum
};

/// A shorter path with the same start and end: each waypoint is followed by the farthest later
/// one reachable in a straight line through open cells of `grid` (sampled every quarter cell).
std::vector<Eigen::Vector2d> simplifyPath(const PlanningGrid& grid,
                                          const std::vector<Eigen::Vector2d>& path);

/// `grid` with every open cell that has a closed (or outside) 8-neighbour closed: a margin of one
/// cell for paths.
PlanningGrid erode(const PlanningGrid& grid);

}  // namespace ugvmav::planner
