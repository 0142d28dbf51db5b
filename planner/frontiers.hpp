// UGV frontiers on the occupancy grid: wavefront frontier detection from the robots over the
// footprint-inflated free space, grouping, size filter, clustering into candidate targets with
// their visibility gain (the aerial frontiers are in planner/aerial_map.hpp and
// planner/elevated_map.hpp).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "planner/occupancy_grid.hpp"
#include "world/settings.hpp"

namespace ugvmav::planner {

/// Frontier detection and candidate settings. Lengths in m, angles in rad.
struct FrontierParams {
  double robot_radius =
      0.25;          ///< free cells closer than this to an occupied cell are not traversable
  /// Frontiers whose opening (their run of free cells next to the same unknown, reached or not)
  /// has fewer cells are dropped (specks).
  int min_size = 8;
  /// A frontier cell must border a 4-connected region of unknown cells of at least this area,
  /// m²: smaller pockets enclosed by known cells (unswept cells between beams, noise-made
  /// holes) are not worth exploring. 0 keeps every unknown neighbour.
  double min_unknown_area = 0.1;
  double cluster_length =
      1.0;  ///< a frontier is cut into pieces of about this length, one target each
  double sensor_range = 8.0;  ///< LRF range for the visibility gain
  double sensor_fov = M_PI;   ///< LRF field of view for the visibility gain
  int gain_rays = 181;        ///< rays cast on the grid per gain
  void validate() const;
};

/// The scene keys of the frontier settings (planner.cluster_length, planner.min_frontier_cells,
/// planner.min_unknown_area).
const world::KeyTable<FrontierParams>& frontierKeys();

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
  /// A look from above (ElevatedMap::lookCandidates): its gain stays the area at its place when
  /// it moves to where a MAV can fly (it is met by the sonar and the depth frame's edge there).
  bool look = false;
  /// A hole from above (holeCandidates): kept down to MappingParams::min_hole_gain.
  bool hole = false;
};

class GainCache;

/// The 8-connected groups of the cells set in `mask` (row by row, `width` x `height`) that have
/// at least `min_size` cells, in scan order, each group's cells in flood order (deterministic).
std::vector<Frontier> groupCells(const std::vector<char>& mask, int width, int height,
                                 int min_size);

/// Per cell, how many occupied cells lie within a radius (centre to centre): the obstacles
/// inflated by a robot's footprint. Kept up to date from the grid's log of cells that became or
/// stopped being occupied, so each planning iteration costs only the changes.
class InflatedObstacles {
 public:
  explicit InflatedObstacles(double radius) : radius_(radius) {}
  /// Brings the counts up to date with `grid` and clears its log (rebuilds from scratch the
  /// first time, for another grid size, or after the log overflowed).
  void update(OccupancyGrid& grid);
  /// True when an occupied cell lies within the radius of cell `index` (row by row).
  bool near(std::size_t index) const { return counts_[index] > 0; }
  double radius() const { return radius_; }

 private:
  void apply(const OccupancyGrid& grid, std::size_t index, int amount);
  double radius_;
  int width_ = 0, height_ = 0;
  std::vector<std::uint16_t> counts_;
  std::vector<char> occupied_;  // what the counts were made from
  std::vector<std::pair<int, int>> disc_;
};

/// Frontiers reachable from the robots (world positions, m): reached traversable cells with a
/// 4-neighbour in an unknown region (4-connected) of at least min_unknown_area, grouped
/// 8-connected; a group stays when its opening (the free cells next to such a region 8-connected
/// to it, reached or not) has at least min_size cells. `inflated` (radius params.robot_radius, up
/// to date with `grid`) saves inflating the obstacles again; cells set in `closed` (row by row,
/// when given) are never frontier cells (the places of targets dropped for good).
std::vector<Frontier> ugvFrontiers(const OccupancyGrid& grid,
                                   const std::vector<Eigen::Vector2d>& robots,
                                   const FrontierParams& params,
                                   const InflatedObstacles* inflated = nullptr,
                                   const std::vector<char>* closed = nullptr);


/// Candidates: each frontier cut into pieces of cluster_length, one pose per piece; gains from
/// `cache` when given.
std::vector<Candidate> ugvCandidates(const OccupancyGrid& grid,
                                     const std::vector<Frontier>& frontiers,
                                     const FrontierParams& params, GainCache* cache = nullptr);

/// Visibility gains kept from one planning iteration to the next: a candidate pose's gain is
/// ray cast again only when a cell near it (within the sensor range) has changed state since.
class GainCache {
 public:
  /// visibilityGain(grid, position, yaw, params), from the cache when still valid.
  double gain(const OccupancyGrid& grid, const Eigen::Vector2d& position, double yaw,
              const FrontierParams& params);
  std::size_t hits() const { return hits_; }
  std::size_t misses() const { return misses_; }

 private:
  struct Entry {
    double yaw, gain;
    std::uint64_t stamp;
  };
  std::unordered_map<std::int64_t, Entry> entries_;  // by cell index and yaw in milliradians
  std::size_t hits_ = 0, misses_ = 0;
};

/// The cells within `radius` m (centre to centre) of a cell set in `mask` (row by row, width x
/// height cells of `resolution` m), set cells included.
std::vector<char> dilateCells(const std::vector<char>& mask, int width, int height, double radius,
                              double resolution);

/// Unknown area (m²) an LRF at (position, yaw) would see, ray cast on the grid (never the
/// ground truth): each unknown cell a beam passes before an occupied cell counts once.
double visibilityGain(const OccupancyGrid& grid, const Eigen::Vector2d& position, double yaw,
                      const FrontierParams& params);

}  // namespace ugvmav::planner
