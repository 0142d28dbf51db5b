// Ground-truth layers of a scene on a regular grid: free floor F and elevated area A (the paper's
// two mapping targets), plus the other surface classes, for coverage and map-error metrics.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "world/scene.hpp"

namespace ugvmav::world {

/// The sensor set-up the ground truth depends on. All in metres.
struct GroundTruthParams {
  double resolution = 0.05;      ///< cell side
  double laser_height = 0.30;    ///< LRF scan plane above the floor
  double flight_altitude = 1.5;  ///< MAV flight altitude above the floor
  double depth_min_range = 0.5;  ///< downward depth sensor minimum range
  /// Highest top that a MAV at flight altitude maps from above.
  double elevatedMaxHeight() const { return flight_altitude - depth_min_range; }
  /// Throws std::invalid_argument naming the offending value.
  void validate() const;
};

/// What is seen from above at a cell: the top of the highest solid over it, or the floor.
enum class Surface : std::uint8_t {
  Outside,       ///< not part of the world (beyond the bounds, or unknown in a map image)
  Floor,         ///< open floor
  BelowLaser,    ///< top of a solid at or below the laser plane (the LRF misses it)
  Elevated,      ///< top above the laser plane, mappable from flight altitude: area A
  LowObstacle,   ///< top above what the MAV maps, below flight altitude: unmappable low obstacle
  TallObstacle,  ///< top at or above flight altitude (walls, cabinets): an obstacle for MAVs too
};

/// Per-object class by its top height (the same thresholds as Surface).
Surface classifyTop(double top_height, const GroundTruthParams& params);

/// Ground-truth grid over a rectangle of the world. Cell (column, row) covers
/// [origin + resolution * (column, row), origin + resolution * (column + 1, row + 1)); a cell
/// belongs to a layer when its centre does.
class GroundTruth {
 public:
  /// Rasterises the scene over its bounds.
  GroundTruth(const Scene& scene, const GroundTruthParams& params);
  /// Rasterises over [lower, upper] (e.g. bounds plus outer walls, for pictures).
  /// Throws std::invalid_argument when the grid would have more than kMaxPlanningCells cells.
  GroundTruth(const Scene& scene, const GroundTruthParams& params, const Eigen::Vector2d& lower,
              const Eigen::Vector2d& upper);

  /// Cells of a grid over [lower, upper] at `resolution` (a double: it may be huge).
  static double cellCount(const Eigen::Vector2d& lower, const Eigen::Vector2d& upper,
                          double resolution);

  int width() const { return width_; }
  int height() const { return height_; }
  double resolution() const { return params_.resolution; }
  const Eigen::Vector2d& origin() const { return origin_; }
  const GroundTruthParams& params() const { return params_; }

  Surface surface(int column, int row) const { return surface_[index(column, row)]; }
  /// Free floor F: inside the world and not under a solid standing on the floor (the floor under
  /// a table on legs, minus the legs, is F).
  bool freeFloor(int column, int row) const { return free_floor_[index(column, row)] != 0; }
  /// Elevated area A.
  bool elevated(int column, int row) const { return surface(column, row) == Surface::Elevated; }

  double areaFreeFloor() const;          ///< m²
  double areaElevated() const;           ///< m²
  double areaOf(Surface surface) const;  ///< m² of cells whose surface is this class

 private:
  std::size_t index(int column, int row) const {
    return static_cast<std::size_t>(row) * width_ + column;
  }
  void rasterise(const Scene& scene);

  GroundTruthParams params_;
  Eigen::Vector2d origin_;
  int width_ = 0;
  int height_ = 0;
  std::vector<Surface> surface_;
  std::vector<std::uint8_t> free_floor_;
};

}  // namespace ugvmav::world
