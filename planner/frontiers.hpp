// UGV frontiers on the occupancy grid: wavefront frontier detection from the robots over the
// footprint-inflated free space, grouping, size filter, clustering into candidate targets with
// their visibility gain (second part of the mapping issue; MAV frontiers are still to come).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "planner/occupancy_grid.hpp"

namespace ugvmav::planner {

/// Frontier detection and candidate settings. Lengths in m, angles in rad.
struct FrontierParams {
  double robot_radius =
      0.25;          ///< free cells closer than this to an occupied cell are not traversable
  int min_size = 8;  ///< frontiers of fewer cells are dropped (specks)
  double cluster_length =
      1.0;  ///< a frontier is cut into pieces of about this length, one target each
  double sensor_range = 8.0;  ///< LRF range for the visibility gain
  double sensor_fov = M_PI;   ///< LRF field of view for the visibility gain
  int gain_rays = 181;        ///< rays cast on the grid per gain
  void validate() const;
};

/// A grid cell (column, row).
struct Cell {
  int column = 0, row = 0;
  bool operator==(const Cell& other) const { return column == other.column && row == other.row; }
};

/// A contiguous set of frontier cells: reachable free cells next to unknown ones.
struct Frontier {
  std::vector<Cell> cells;
};

/// Which frontier a candidate comes from: UGV (ground), passive MAV (elevated region seen by
/// sonar or a passive MAV's depth sensor), MAV (aerial cloud contour).
enum class CandidateKind { Ugv, PassiveMav, Mav };

/// "ugv", "passive_mav", "mav".
const char* toString(CandidateKind kind);

/// A candidate target: a pose on a frontier facing the unknown, with its visibility gain V(j).
struct Candidate {
  CandidateKind kind = CandidateKind::Ugv;
  Eigen::Vector2d position = Eigen::Vector2d::Zero();  ///< world, m
  double yaw = 0.0;                                    ///< rad, towards the unknown
  double gain = 0.0;                                   ///< m² of unknown the LRF would see
  int frontier = -1;                                   ///< index into the frontiers
};

/// The 8-connected groups of the cells set in `mask` (row by row, `width` x `height`) that have
/// at least `min_size` cells, in scan order, each group's cells in flood order (deterministic).
std::vector<Frontier> groupCells(const std::vector<char>& mask, int width, int height,
                                 int min_size);

/// Frontiers reachable from the robots (world positions, m), at least min_size cells each.
std::vector<Frontier> ugvFrontiers(const OccupancyGrid& grid,
                                   const std::vector<Eigen::Vector2d>& robots,
                                   const FrontierParams& params);

/// Candidates: each frontier cut into pieces of cluster_length, one pose per piece.
std::vector<Candidate> ugvCandidates(const OccupancyGrid& grid,
                                     const std::vector<Frontier>& frontiers,
                                     const FrontierParams& params);

/// Unknown area (m²) an LRF at (position, yaw) would see, ray cast on the grid (never the
/// ground truth): each unknown cell a beam passes before an occupied cell counts once.
double visibilityGain(const OccupancyGrid& grid, const Eigen::Vector2d& position, double yaw,
                      const FrontierParams& params);

}  // namespace ugvmav::planner
