// Elevated marks from sonar (the paper's passive-MAV-frontier method): each sonar beam's
// horizontal sector is traced through the occupancy grid and its range compared with the first
// occupied cell along it. Uses only ranges, as a real sonar gives them.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "planner/frontiers.hpp"
#include "planner/occupancy_grid.hpp"
#include "sensors/sonar.hpp"

namespace ugvmav::planner {

/// Sonar tracing settings. Each beam's sector is traced with rays dense enough to meet every
/// cell out to the sonar's range (one ray per cell width at range_max).
struct ElevatedParams {
  double tolerance = 0.15;  ///< m: |r - g| within it is a hit on a full-height obstacle
  double footprint = 0.4;   ///< m: radius of the area a MAV maps below it (for the gain)
  int min_size = 1;  ///< boundary groups of fewer cells are dropped (a table leg is one cell)
  double max_pocket_area = 8.0;  ///< m²: larger unknown pockets are not a desk's inside
  /// Tables on legs (beyond the paper: the LRF sees only their legs): elevated mark groups at
  /// most max_leg_size across, all around them known free floor, are legs; legs within
  /// max_table_span of one another form a table and, three or more of them spanning at least
  /// min_table_width in both directions and at most max_table_area (m²), the cells of their
  /// hull join the region (the top). m.
  double max_leg_size = 0.1;
  double max_table_span = 2.6;
  double min_table_width = 0.4;
  double max_table_area = 4.0;
  void validate() const;
};

/// Per grid cell, the sonar evidence: passed over (a low obstacle: elevated) or hit (full height).
/// A cell is elevated while it was passed over more often than hit: a beam that slips past a
/// door frame or a drifting MAV's reading seldom outvotes the echoes of a wall.
class ElevatedMap {
 public:
  explicit ElevatedMap(const OccupancyGrid& grid);
  /// Traces one reading of a sonar ring at `position` (world, m) through `grid`.
  void integrateSonar(const OccupancyGrid& grid, const sensors::SonarReading& reading,
                      const sensors::SonarParams& sonar, const Eigen::Vector2d& position,
                      const ElevatedParams& params);
  /// Marks a cell elevated from other evidence (a passive MAV's depth frame showing a flat top).
  void markElevated(int column, int row) { ++passed_[index(column, row)]; }
  bool elevated(int column, int row) const {
    return passed_[index(column, row)] > hit_[index(column, row)];
  }
  std::size_t elevatedCount() const;
  /// Merges another team's marks over the same grid: per cell the larger of each count (passed,
  /// hit), so a copy merged back changes nothing. Throws std::invalid_argument for another size.
  void mergeFrom(const ElevatedMap& other);
  /// The elevated region, per cell of `grid` (row by row): the elevated marks and the unknown
  /// cells they enclose (a solid desk's inside, which the LRF never sees): 4-connected unknown
  /// pockets next to an elevated mark, of at most params.max_pocket_area, not touching the grid
  /// border, at least half of whose bordering known cells are elevated (the rest are gaps in the
  /// outline: LRF beams grazing a face free some of its cells).
  std::vector<char> region(const OccupancyGrid& grid, const ElevatedParams& params = {}) const;
  /// Adds to `region` the tops of tables inferred from their legs (see ElevatedParams).
  void addTables(const OccupancyGrid& grid, const ElevatedParams& params,
                 std::vector<char>& region) const;

 private:
  std::size_t index(int column, int row) const {
    return static_cast<std::size_t>(row) * width_ + column;
  }
  int width_, height_;
  std::vector<int> passed_, hit_;
};

/// The elevated region's cells (`region`, from ElevatedMap::region) not yet mapped from above:
/// minus the cells set in `seen` (row by row, the aerial map's seen cells; empty: none).
std::vector<char> unmappedElevated(const std::vector<char>& region, const std::vector<char>& seen);

/// Cells not yet explored from above (row by row): the elevated region and the unknown cells of
/// the ground map (a desk's inside is unknown to the LRF), minus the cells set in `seen`.
std::vector<char> unexploredFromAbove(const OccupancyGrid& grid, const std::vector<char>& region,
                                      const std::vector<char>& seen);

/// Passive MAV frontiers: the boundary cells of the elevated region that are not yet mapped from
/// above, grouped and cut into candidates (pieces of frontier_params.cluster_length); the gain is
/// the area within the footprint not yet explored from above (unexploredFromAbove), m².
std::vector<Candidate> passiveMavCandidates(const OccupancyGrid& grid,
                                            const std::vector<char>& region,
                                            const std::vector<char>& seen,
                                            const ElevatedParams& params,
                                            const FrontierParams& frontier_params);

/// Direction (rad) from a point to the mean of the cells set in `cells` within `radius` m of
/// it; 0 when there are none.
double directionTo(const OccupancyGrid& grid, const std::vector<char>& cells,
                   const Eigen::Vector2d& point, double radius);

/// Area of the cells set in `unmapped` within `radius` m of a point, m².
double unmappedArea(const OccupancyGrid& grid, const std::vector<char>& unmapped,
                    const Eigen::Vector2d& point, double radius);

}  // namespace ugvmav::planner
