// Elevated marks from sonar (the paper's passive-MAV-frontier method): each sonar beam's
// horizontal sector is traced through the occupancy grid and its range compared with the first
// occupied cell along it. Uses only ranges, as a real sonar gives them.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "planner/aerial_map.hpp"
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
  /// The evidence rule (see ElevatedMap): a cell is elevated once the weight of the readings
  /// that passed over it is at least min_pass_weight and at least pass_ratio times the weight
  /// of those that hit it. Each reading weighs 1 - s / max_position_stddev for the standard
  /// deviation s (m) of its MAV's position estimate; readings with s >= max_position_stddev
  /// are held back (a 0.05 m grid: two cells).
  double min_pass_weight = 1.0;
  double pass_ratio = 3.0;
  double max_position_stddev = 0.1;
  /// A pass over a cell whose face the ray meets more than the sonar's incidence limit minus
  /// this (rad) from its normal is no evidence: a full-height face there would not have
  /// echoed either (a specular loss), as along a wall.
  double incidence_margin = 10.0 * M_PI / 180.0;
  /// m: a beam whose sector holds another MAV (its position within this of the sector, its
  /// distance at most the echo's) may have heard that MAV: its hits are not counted.
  double robot_radius = 0.4;
  /// Tables on legs (beyond the paper: the LRF sees only their legs): small obstacles (an
  /// occupied group at most max_leg_size across, in open floor) with an elevated mark are legs;
  /// three legs at the corners of a rectangle (a right angle within max_corner_error rad,
  /// sides at most max_table_span, at least min_table_width wide, at most max_table_area m²,
  /// no other leg inside or on its sides) give a table, and the cells of the rectangle join the
  /// region (the top). m (a conference table of 3.0 m x 1.4 m fits).
  double max_leg_size = 0.15;
  double max_table_span = 3.2;
  double min_table_width = 0.4;
  double max_table_area = 5.0;
  double max_corner_error = 12.0 * M_PI / 180.0;
  /// A low obstacle's outline: an 8-connected group of occupied cells at least outline_fraction
  /// of which are elevated marks, and at most max_heard_fraction of which the sonar heard as full
  /// height (hit weight of a reading or more), joins the region whole: the marks a face's edges
  /// lose (no pass counts within the uncertainty of a face's end) would otherwise block a MAV
  /// within its radius of them. A wall's group is long and heard, and stays out.
  double outline_fraction = 0.5;
  double max_heard_fraction = 0.1;
  /// Looks from above (lookCandidates): rims of fewer free cells around a pocket are dropped.
  int look_min_size = 8;
  /// Low obstacles (lowObstacleCells): a group of the region with at least this many cells
  /// found too close to measure from above, and tops on at most low_max_top_fraction of its
  /// cells, is too high to map from flight altitude (a sideboard): not part of the area to map.
  int low_min_too_close = 10;
  double low_max_top_fraction = 0.05;
  void validate() const;
};

/// Per grid cell, the weighed sonar evidence: readings that passed over it (a low obstacle:
/// elevated) and readings that hit it (full height). A cell is elevated when the passes clearly
/// outweigh the hits (ElevatedParams::min_pass_weight, pass_ratio). Each reading weighs by its
/// MAV's pose uncertainty; within one reading a cell counts once per beam. A ray's pass counts
/// only (1) when its echo lies beyond the cell by the tolerance plus the uncertainty of the
/// estimate (2 standard deviations of the lateral error at that distance), (2) when no ray of
/// the same beam within that lateral uncertainty hit something (a pass that could be the
/// hitting ray placed askew is no evidence) and (3) when it meets the obstacle's face within
/// the sonar's incidence limit (a grazing ray is lost on a full-height wall too).
class ElevatedMap {
 public:
  explicit ElevatedMap(const OccupancyGrid& grid, const ElevatedParams& params = {});
  /// Traces one reading of a sonar ring at `position` (world, m: the MAV's estimate) through
  /// `grid`; `position_stddev` (m) and `yaw_stddev` (rad) are the estimate's uncertainty (see
  /// robots::MavPoseEstimate::positionStddev); `robots` (world, m) are the other MAVs, whose
  /// echoes are no hits on the map.
  void integrateSonar(const OccupancyGrid& grid, const sensors::SonarReading& reading,
                      const sensors::SonarParams& sonar, const Eigen::Vector2d& position,
                      double position_stddev = 0.0, double yaw_stddev = 0.0,
                      const std::vector<Eigen::Vector2d>& robots = {});
  /// Marks a cell elevated from other evidence (a passive MAV's depth frame showing a flat top):
  /// a pass of weight min_pass_weight, which hits on the cell can still outweigh.
  void markElevated(int column, int row) { passed_[index(column, row)] += params_.min_pass_weight; }
  bool elevated(int column, int row) const { return elevatedAt(index(column, row)); }
  /// The weight of the passes over and of the hits on a cell.
  double passWeight(int column, int row) const { return passed_[index(column, row)]; }
  double hitWeight(int column, int row) const { return hit_[index(column, row)]; }
  std::size_t elevatedCount() const;
  /// Merges another team's marks over the same grid: per cell the larger of each weight (passed,
  /// hit), so a copy merged back changes nothing. Throws std::invalid_argument for another size.
  void mergeFrom(const ElevatedMap& other);
  /// The elevated region, per cell of `grid` (row by row): the elevated marks and the unknown
  /// cells they enclose (a solid desk's inside, which the LRF never sees): 4-connected unknown
  /// pockets next to an elevated mark, of at most params.max_pocket_area, not touching the grid
  /// border, at least half of whose bordering known cells are elevated (the rest are gaps in the
  /// outline: LRF beams grazing a face free some of its cells). Faces the sonar heard as full
  /// height and their hidden inside (unknown cells beside them, unknown runs along a row or
  /// column between two of them) are no pocket and count for neither side of its border; a
  /// pocket then needs marks for at least a quarter of all its border (docs/mapping.md).
  /// `suspected` (when given: resized, row by row) gets the tops of the suspected tables
  /// (see lookCandidates), found with the region's tables in one pass.
  std::vector<char> region(const OccupancyGrid& grid, std::vector<char>* suspected = nullptr) const;
  /// Adds to `region` the tops of tables inferred from their legs (see ElevatedParams), and
  /// into `suspected` (when given: resized, row by row) the tops of the rectangles that fail the
  /// table rule only for fewer than two legs marked.
  void addTables(const OccupancyGrid& grid, std::vector<char>& region,
                 std::vector<char>* suspected = nullptr) const;
  /// Adds to `marks` (row by row, the elevated marks) the whole outline of each low obstacle
  /// (see ElevatedParams::outline_fraction).
  void completeOutlines(const OccupancyGrid& grid, std::vector<char>& marks) const;
  /// Adds to `region` the outline of each pocket that joined it: from each of `seeds` (occupied
  /// cells outside the region beside such a pocket, row-major indices) the 8-connected group of
  /// occupied cells outside the region, when it spans at most max_table_span on both axes and
  /// the sonar heard at most max_heard_fraction of it as full height (a desk's faces the sonar
  /// never marked; a wall is longer, a cabinet heard).
  void joinPocketOutlines(const OccupancyGrid& grid, const std::vector<int>& seeds,
                          std::vector<char>& region) const;
  /// Places worth a look from above before a team calls its map explored (beyond the paper,
  /// docs/mapping.md "Looks from above"): (1) unknown pockets the LRF could not map — 4-connected
  /// unknown cells outside `region`, not seen from above, of at least
  /// frontier_params.min_unknown_area, with a square block of cells min_table_width less one
  /// cell across in them somewhere (0.35 m), not touching the grid's border once a wall's
  /// stretch hidden behind something (an unknown run along a row or column of at most
  /// max_table_span between two occupied cells that go on along it, stray occupied cells
  /// within it allowed) closes them: a solid desk's or a cabinet's inside, a desk against an
  /// outer wall — looked at from the free cells within two cells of them, in groups of at least
  /// look_min_size, one candidate per piece of cluster_length; (2) the tops of
  /// suspected tables (legs at a rectangle's corners that the table rule would take but for the
  /// sonar's passes), one candidate at each top's centre. Passive MAV candidates with `look`
  /// set, none where the sonar heard a full-height face within the footprint's square and
  /// nothing there is elevated or in the region (a cabinet looked at already);
  /// the gain is the area of those cells within the footprint, m². `region`: region(grid);
  /// `suspected`: the suspected tops region() gave with it (empty: none); `seen`: the aerial
  /// map's seen cells (row by row; empty: none). `look` gets the cells the gains count (row by
  /// row).
  std::vector<Candidate> lookCandidates(const OccupancyGrid& grid, const std::vector<char>& region,
                                        const std::vector<char>& suspected,
                                        const std::vector<char>& seen,
                                        const FrontierParams& frontier_params,
                                        std::vector<char>& look) const;

 private:
  std::size_t index(int column, int row) const {
    return static_cast<std::size_t>(row) * width_ + column;
  }
  bool elevatedAt(std::size_t i) const {
    return passed_[i] >= params_.min_pass_weight && passed_[i] >= params_.pass_ratio * hit_[i];
  }
  ElevatedParams params_;
  int width_, height_;
  std::vector<float> passed_, hit_;
  /// Per cell the last beam that counted a pass / a hit on it (a cell counts once per beam).
  std::vector<int> pass_beam_, hit_beam_;
  int beams_ = 0;
};

/// The cells of `region` (row by row over `grid`) in 8-connected groups that the aerial map
/// shows too high to map from flight altitude: at least params.low_min_too_close cells of the
/// group found too close to measure (AerialMap::tooClose) and tops (AerialMap::hasTop) on at
/// most params.low_max_top_fraction of its cells.
std::vector<char> lowObstacleCells(const OccupancyGrid& grid, const std::vector<char>& region,
                                   const AerialMap& aerial, const ElevatedParams& params);

/// The elevated region's cells (`region`, from ElevatedMap::region) not yet mapped from above:
/// minus the cells set in `seen` (row by row, the aerial map's seen cells; empty: none).
std::vector<char> unmappedElevated(const std::vector<char>& region, const std::vector<char>& seen);

/// The cells mapped from above (row by row): the aerial map's seen cells, less the cells of
/// `area` (the team's estimate of A) lying at least kToplessInset cells inside it that a frame
/// showed without a top and not too close. A return fell in such a cell but no top did (floor
/// points placed on a desk by a drifted estimate, face points): that part of the top is not
/// mapped yet, and is left as a hole to look at again. The cells along A's edge keep their seen
/// mark (a desk's edge loses its tops to the depth sensor's edge dropouts).
std::vector<char> mappedFromAbove(const OccupancyGrid& grid, const std::vector<char>& area,
                                  const AerialMap& aerial);

/// How far inside A (cells, Chebyshev) a cell seen without a top counts as not mapped.
inline constexpr int kToplessInset = 2;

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

/// Holes from above: the 8-connected groups of cells of `region` not yet seen from above whose
/// cells all have their four neighbours in the region, so cells seen from above enclose them (a
/// stripe between a MAV's passes over a desk). No passive MAV frontier (the region's boundary)
/// and no MAV frontier (a blob's outer contour) reaches them. One MAV candidate per hole, at its
/// cell nearest the hole's centroid, flagged `hole`; gain = the area not yet explored from above
/// within params.footprint (unexploredFromAbove), m².
std::vector<Candidate> holeCandidates(const OccupancyGrid& grid, const std::vector<char>& region,
                                      const std::vector<char>& seen, const ElevatedParams& params);

/// Direction (rad) from a point to the mean of the cells set in `cells` within `radius` m of
/// it; 0 when there are none.
double directionTo(const OccupancyGrid& grid, const std::vector<char>& cells,
                   const Eigen::Vector2d& point, double radius);

/// Area of the cells set in `unmapped` within `radius` m of a point, m².
double unmappedArea(const OccupancyGrid& grid, const std::vector<char>& unmapped,
                    const Eigen::Vector2d& point, double radius);

}  // namespace ugvmav::planner
