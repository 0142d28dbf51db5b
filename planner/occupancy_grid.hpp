// The shared 2D ground map: an occupancy grid in log-odds, updated from LRF scans by ray tracing,
// exported as a ROS map_server map (first part of the mapping issue).
#pragma once

#include <Eigen/Geometry>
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
  CellState state(int column, int row) const;
  /// Sets a cell to a state (log-odds at the clamp for free and occupied, 0 for unknown): for
  /// maps that come from elsewhere (a map file, a real robot).
  void set(int column, int row, CellState state);
  /// The cell holding a world point; false outside the grid.
  bool cellOf(const Eigen::Vector2d& point, int& column, int& row) const;

  /// Integrates one LRF scan taken at sensor pose X_WS: the cells each beam passes become more
  /// free, the cell it ends in more occupied; a beam that reads range_max (a miss) frees its
  /// whole length; a beam that hit a robot frees the cells before the robot and leaves the
  /// robot's cell alone (robots are not part of the map).
  void integrateScan(const sensors::LaserScan& scan, const Eigen::Isometry3d& X_WS);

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
  void add(int column, int row, double amount);
  void traceFree(const Eigen::Vector2d& from, const Eigen::Vector2d& to, bool include_end);

  Eigen::Vector2d origin_;
  int width_, height_;
  OccupancyParams params_;
  std::vector<float> log_odds_;
};

}  // namespace ugvmav::planner
