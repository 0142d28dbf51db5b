// The shared 2D ground map: an occupancy grid in log-odds, updated from LRF scans by ray tracing,
// exported as a ROS map_server map (first part of the mapping issue).
#pragma once

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "sensors/lrf.hpp"
#include "world/scene.hpp"

namespace ugvmav::planner {

/// Occupancy grid settings: cell size (m) and log-odds increments, clamps and thresholds.
struct OccupancyParams {
  double resolution = 0.05;
  double hit = 0.85;        ///< log-odds added to the cell a beam ends in (p = 0.70)
  double miss = -0.4;       ///< log-odds added to each cell a beam passes (p = 0.40)
  double clamp_min = -2.0;  ///< log-odds bounds, so that a cell can change its mind
  double clamp_max = 3.5;
  double occupied_above = 0.5;  ///< log-odds above which a cell is occupied
  double free_below = -0.5;     ///< log-odds below which a cell is free
  void validate() const;
};

/// What a cell is known to be.
enum class CellState : std::uint8_t { Unknown, Free, Occupied };

/// A grid over the scene's floor rectangle. Cell (column, row) covers
/// [origin + r (column, row), origin + r (column + 1, row + 1)).
class OccupancyGrid {
 public:
  OccupancyGrid(const Eigen::Vector2d& origin, int width, int height,
                const OccupancyParams& params);
  /// A grid over a scene's bounds and one wall thickness around them (the outer walls).
  static OccupancyGrid forScene(const world::Scene& scene, const OccupancyParams& params);

  int width() const { return width_; }
  int height() const { return height_; }
  double resolution() const { return params_.resolution; }
  const Eigen::Vector2d& origin() const { return origin_; }
  float logOdds(int column, int row) const { return log_odds_[index(column, row)]; }
  CellState state(int column, int row) const { return states_[index(column, row)]; }
  /// Every cell's state, row by row.
  const std::vector<CellState>& states() const { return states_; }
  /// A counter that grows each time a cell changes state (unknown, free, occupied).
  std::uint64_t changeStamp() const { return change_stamp_; }
  /// The change stamp of the latest state change of any cell in the blocks of kBlockCells x
  /// kBlockCells cells that overlap the square of half-side `radius` (m) around `point`; 0 when
  /// none changed since the grid was made. A result computed from those cells at stamp S is still
  /// valid while this stays <= S.
  std::uint64_t latestChangeNear(const Eigen::Vector2d& point, double radius) const;
  static constexpr int kBlockCells = 16;
  /// Whether the block of kBlockCells x kBlockCells cells holding cell (column, row) has an
  /// occupied cell now (counted with every change of state).
  bool blockHasOccupied(int column, int row) const {
    return block_occupied_[blockOf(column, row)] > 0;
  }
  /// The world box of the block holding cell (column, row), clipped to the grid: its lower and
  /// upper corners, m (a point inside it lies in one of the block's cells).
  void blockBox(int column, int row, Eigen::Vector2d& lower, Eigen::Vector2d& upper) const {
    const int first_column = column / kBlockCells * kBlockCells;
    const int first_row = row / kBlockCells * kBlockCells;
    lower = origin_ + params_.resolution * Eigen::Vector2d(first_column, first_row);
    upper =
        origin_ + params_.resolution * Eigen::Vector2d(std::min(first_column + kBlockCells, width_),
                                                       std::min(first_row + kBlockCells, height_));
  }

  /// Cells (row-by-row indices) that became or stopped being occupied since the last
  /// clearOccupiedLog(), possibly repeated; for keeping derived maps (the inflated obstacles) up
  /// to date. When more than kOccupiedLogLimit piled up, the log stops and overflowed() says so.
  const std::vector<std::uint32_t>& occupiedLog() const { return occupied_log_; }
  bool occupiedLogOverflowed() const { return occupied_log_overflowed_; }
  void clearOccupiedLog() {
    occupied_log_.clear();
    occupied_log_overflowed_ = false;
  }
  static constexpr std::size_t kOccupiedLogLimit = 1u << 20;
  /// Sets a cell to a state (log-odds at the clamp for free and occupied, 0 for unknown): for
  /// maps that come from elsewhere (a map file, a real robot).
  void set(int column, int row, CellState state);
  /// The centre of a cell, world, m.
  Eigen::Vector2d centre(int column, int row) const {
    return origin_ + params_.resolution * Eigen::Vector2d(column + 0.5, row + 0.5);
  }
  /// The cell holding a world point; false outside the grid.
  bool cellOf(const Eigen::Vector2d& point, int& column, int& row) const {
    const Eigen::Vector2d cell = (point - origin_) / params_.resolution;
    // floor: truncation where that is the same (not negative), which is cheaper on x86-64.
    column = cell.x() >= 0.0 ? static_cast<int>(cell.x()) : static_cast<int>(std::floor(cell.x()));
    row = cell.y() >= 0.0 ? static_cast<int>(cell.y()) : static_cast<int>(std::floor(cell.y()));
    return column >= 0 && row >= 0 && column < width_ && row < height_;
  }
  /// The centres (world, m) of the occupied cells whose centre lies within `reach` (m) of
  /// `centre` (world, m), row by row.
  std::vector<Eigen::Vector2d> occupiedWithin(const Eigen::Vector2d& centre, double reach) const;

  /// Integrates one LRF scan taken at sensor pose X_WS: the cells each beam passes become more
  /// free, the cell it ends in more occupied; a beam that reads range_max (a miss) frees its
  /// whole length; a beam that hit a robot frees the cells before the robot and leaves the
  /// robot's cell alone (robots are not part of the map).
  /// `observed` (when given, one char per cell, row by row) gets every cell the scan updated set.
  void integrateScan(const sensors::LaserScan& scan, const Eigen::Isometry3d& X_WS,
                     std::vector<char>* observed = nullptr);

  /// Merges another team's grid of the same geometry and parameters into this one (distributed
  /// exploration: teams that meet again): per cell the log-odds of larger magnitude, the more
  /// certain of the two (merging a grid with a copy of itself changes nothing, so what both knew
  /// when they split is not counted twice). Cells that change state bump the change stamps and
  /// the occupied log as integrateScan does. Throws std::invalid_argument for another geometry.
  void mergeFrom(const OccupancyGrid& other);

  /// Cells known free, known occupied.
  std::size_t count(CellState state) const;
  /// The map as a ROS map_server P5 PGM (254 free, 0 occupied, 205 unknown, north up).
  std::string pgm() const;
  /// The map_server YAML naming `image_file`.
  std::string yaml(const std::string& image_file) const;
  /// Writes PREFIX.pgm and PREFIX.yaml atomically.
  void writeMapServer(const std::filesystem::path& prefix) const;

 private:
  std::size_t index(int column, int row) const {
    return static_cast<std::size_t>(row) * width_ + column;
  }
  /// The index of the block holding cell (column, row), into block_stamps_ / block_occupied_.
  std::size_t blockOf(int column, int row) const {
    return static_cast<std::size_t>(row / kBlockCells) * block_columns_ + column / kBlockCells;
  }
  void add(int column, int row, double amount) { addAt(index(column, row), column, row, amount); }
  /// add() for the cell whose index (index(column, row)) the caller knows.
  void addAt(std::size_t i, int column, int row, double amount) {
    if (observed_) (*observed_)[i] = 1;
    const float value = log_odds_[i];
    const float updated =
        static_cast<float>(std::clamp(value + amount, params_.clamp_min, params_.clamp_max));
    // At a clamp already (most cells a scan passes): nothing changes.
    if (updated == value && std::signbit(updated) == std::signbit(value)) return;
    store(column, row, updated);
  }
  void store(int column, int row, float value);
  CellState classify(float value) const;
  std::vector<char>* observed_ = nullptr;  ///< set during integrateScan
  // The beams' unit directions (sensor frame) of the last scan layout integrated: its first
  // angle and increment, rad, and one per beam.
  double beams_angle_min_ = 0.0, beams_angle_increment_ = 0.0;
  std::vector<Eigen::Vector3d> beam_directions_;
  void traceFree(const Eigen::Vector2d& from, const Eigen::Vector2d& to, bool include_end);

  Eigen::Vector2d origin_;
  int width_, height_;
  OccupancyParams params_;
  std::vector<float> log_odds_;
  std::vector<CellState> states_;  // log_odds_ classified, kept in step
  std::uint64_t change_stamp_ = 0;
  int block_columns_ = 0, block_rows_ = 0;
  std::vector<std::uint64_t> block_stamps_;
  std::vector<std::uint32_t> block_occupied_;  // occupied cells per block
  std::vector<std::uint32_t> occupied_log_;
  bool occupied_log_overflowed_ = false;
};

}  // namespace ugvmav::planner
