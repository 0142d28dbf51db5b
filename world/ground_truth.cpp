#include "world/ground_truth.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "world/geometry.hpp"

namespace ugvmav::world {

void GroundTruthParams::validate() const {
  auto check = [](bool ok, const std::string& message) {
    if (!ok) throw std::invalid_argument(message);
  };
  for (const auto& [name, value] : {std::pair<const char*, double>{"resolution", resolution},
                                    {"laser_height", laser_height},
                                    {"flight_altitude", flight_altitude},
                                    {"depth_min_range", depth_min_range}}) {
    check(std::isfinite(value) && value > 0.0,
          fmt::format("ground truth: {} must be a positive length in m ({})", name, value));
  }
  check(elevatedMaxHeight() > laser_height,
        fmt::format("ground truth: flight_altitude - depth_min_range ({:g} m) must lie above the "
                    "laser plane ({:g} m)",
                    elevatedMaxHeight(), laser_height));
}

Surface classifyTop(double top_height, const GroundTruthParams& params) {
  if (top_height <= params.laser_height) return Surface::BelowLaser;
  if (top_height <= params.elevatedMaxHeight()) return Surface::Elevated;
  if (top_height < params.flight_altitude) return Surface::LowObstacle;
  return Surface::TallObstacle;
}

GroundTruth::GroundTruth(const Scene& scene, const GroundTruthParams& params)
    : GroundTruth(scene, params, scene.bounds_min, scene.bounds_max) {}

GroundTruth::GroundTruth(const Scene& scene, const GroundTruthParams& params,
                         const Eigen::Vector2d& lower, const Eigen::Vector2d& upper)
    : params_(params), origin_(lower) {
  params_.validate();
  const double cells = cellCount(lower, upper, params_.resolution);
  if (cells > static_cast<double>(kMaxPlanningCells)) {
    throw std::invalid_argument(
        fmt::format("a {:g} m x {:g} m grid at {:g} m has {:.0f} cells, above the cap of {} cells",
                    upper.x() - lower.x(), upper.y() - lower.y(), params_.resolution, cells,
                    kMaxPlanningCells));
  }
  const Eigen::Vector2d extent = upper - lower;
  // A cell whose centre lies inside the rectangle belongs to the grid.
  width_ = std::max(0, static_cast<int>(std::floor(extent.x() / params_.resolution + 0.5)));
  height_ = std::max(0, static_cast<int>(std::floor(extent.y() / params_.resolution + 0.5)));
  rasterise(scene);
}

double GroundTruth::cellCount(const Eigen::Vector2d& lower, const Eigen::Vector2d& upper,
                              double resolution) {
  const Eigen::Vector2d extent = (upper - lower) / resolution;
  return std::max(0.0, std::floor(extent.x() + 0.5)) * std::max(0.0, std::floor(extent.y() + 0.5));
}

void GroundTruth::rasterise(const Scene& scene) {
  const std::size_t count = static_cast<std::size_t>(width_) * height_;
  surface_.assign(count, Surface::Outside);
  free_floor_.assign(count, 0);
  std::vector<double> top(count, -1.0);          // highest solid top over the cell, -1 = none
  std::vector<std::uint8_t> on_floor(count, 0);  // a solid standing on the floor covers the cell
  const double resolution = params_.resolution;
  auto centre = [&](int column, int row) {
    return Eigen::Vector2d(origin_.x() + (column + 0.5) * resolution,
                           origin_.y() + (row + 0.5) * resolution);
  };
  constexpr double kEpsilon = 1e-9;
  for (const Solid& solid : sceneSolids(scene)) {
    Eigen::Vector2d lower, upper;
    solid.footprintBounds(lower, upper);
    const int column_begin =
        std::max(0, static_cast<int>(std::floor((lower.x() - origin_.x()) / resolution)));
    const int row_begin =
        std::max(0, static_cast<int>(std::floor((lower.y() - origin_.y()) / resolution)));
    const int column_end =
        std::min(width_ - 1, static_cast<int>(std::floor((upper.x() - origin_.x()) / resolution)));
    const int row_end =
        std::min(height_ - 1, static_cast<int>(std::floor((upper.y() - origin_.y()) / resolution)));
    for (int row = row_begin; row <= row_end; ++row) {
      for (int column = column_begin; column <= column_end; ++column) {
        if (!solid.footprintContains(centre(column, row))) continue;
        const std::size_t i = index(column, row);
        top[i] = std::max(top[i], solid.z_max);
        if (solid.z_min <= kEpsilon) on_floor[i] = 1;
      }
    }
  }
  for (int row = 0; row < height_; ++row) {
    for (int column = 0; column < width_; ++column) {
      const std::size_t i = index(column, row);
      const Eigen::Vector2d point = centre(column, row);
      const bool in_bounds = (point.array() >= scene.bounds_min.array()).all() &&
                             (point.array() <= scene.bounds_max.array()).all();
      if (top[i] >= 0.0) {
        surface_[i] = classifyTop(top[i], params_);
      } else if (in_bounds) {
        surface_[i] = Surface::Floor;
      }
      free_floor_[i] = in_bounds && !on_floor[i] ? 1 : 0;
    }
  }
  // Unknown map-image cells are outside the world, not obstacles.
  if (scene.map_image) {
    const MapImage& map = *scene.map_image;
    for (int row = 0; row < height_; ++row) {
      for (int column = 0; column < width_; ++column) {
        const Eigen::Vector2d cell = (centre(column, row) - map.origin) / map.resolution;
        const int map_column = static_cast<int>(std::floor(cell.x()));
        const int map_row = static_cast<int>(std::floor(cell.y()));
        if (map_column < 0 || map_row < 0 || map_column >= map.width || map_row >= map.height)
          continue;
        if (map.at(map_column, map_row) == MapCell::Unknown) {
          surface_[index(column, row)] = Surface::Outside;
          free_floor_[index(column, row)] = 0;
        }
      }
    }
  }
}

double GroundTruth::areaFreeFloor() const {
  return static_cast<double>(std::count(free_floor_.begin(), free_floor_.end(), 1)) *
         params_.resolution * params_.resolution;
}

double GroundTruth::areaElevated() const { return areaOf(Surface::Elevated); }

double GroundTruth::areaOf(Surface surface) const {
  return static_cast<double>(std::count(surface_.begin(), surface_.end(), surface)) *
         params_.resolution * params_.resolution;
}

}  // namespace ugvmav::world
