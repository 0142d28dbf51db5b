#include "planner/occupancy_grid.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "world/atomic_file.hpp"

namespace ugvmav::planner {

void OccupancyParams::validate() const {
  using world::checkRange;
  using world::Range;
  checkRange("planner.mapping.resolution", resolution, Range::closed(0.01, 1));
  checkRange("planner.mapping.hit", hit, Range::above(0));
  checkRange("planner.mapping.miss", miss, Range::below(0));
  checkRange("planner.mapping.clamp_min", clamp_min, Range::below(free_below));
  checkRange("planner.mapping.clamp_max", clamp_max, Range::above(occupied_above));
  checkRange("planner.mapping.free_below", free_below, Range::below(occupied_above));
}

OccupancyGrid::OccupancyGrid(const Eigen::Vector2d& origin, int width, int height,
                             const OccupancyParams& params)
    : origin_(origin), width_(width), height_(height), params_(params) {
  params_.validate();
  if (width < 1 || height < 1 ||
      static_cast<std::uint64_t>(width) * static_cast<std::uint64_t>(height) >
          4 * world::kMaxPlanningCells) {
    throw std::invalid_argument(
        fmt::format("occupancy grid of {} x {} cells is outside the cap", width, height));
  }
  log_odds_.assign(static_cast<std::size_t>(width) * height, 0.0f);
  states_.assign(log_odds_.size(), classify(0.0f));
  block_columns_ = (width + kBlockCells - 1) / kBlockCells;
  block_rows_ = (height + kBlockCells - 1) / kBlockCells;
  block_stamps_.assign(static_cast<std::size_t>(block_columns_) * block_rows_, 0);
  block_occupied_.assign(block_stamps_.size(), 0);
  if (classify(0.0f) == CellState::Occupied) {
    for (int row = 0; row < height_; ++row) {
      for (int column = 0; column < width_; ++column) ++block_occupied_[blockOf(column, row)];
    }
  }
}

OccupancyGrid OccupancyGrid::forScene(const world::Scene& scene, const OccupancyParams& params) {
  // One wall thickness (in whole cells) around the floor, so the outer walls are in the map.
  const double margin =
      std::ceil(scene.wall_thickness / params.resolution - 1e-9) * params.resolution;
  const Eigen::Vector2d cells = ((scene.size().array() + 2.0 * margin) / params.resolution).round();
  return OccupancyGrid(scene.bounds_min - Eigen::Vector2d::Constant(margin),
                       static_cast<int>(cells.x()), static_cast<int>(cells.y()), params);
}

CellState OccupancyGrid::classify(float value) const {
  if (value > params_.occupied_above) return CellState::Occupied;
  if (value < params_.free_below) return CellState::Free;
  return CellState::Unknown;
}

void OccupancyGrid::store(int column, int row, float value) {
  const std::size_t i = index(column, row);
  log_odds_[i] = value;
  const CellState state = classify(value);
  if (state == states_[i]) return;
  const std::size_t block = blockOf(column, row);
  if (state == CellState::Occupied || states_[i] == CellState::Occupied) {
    if (state == CellState::Occupied) {
      ++block_occupied_[block];
    } else {
      --block_occupied_[block];
    }
    if (occupied_log_.size() < kOccupiedLogLimit) {
      occupied_log_.push_back(static_cast<std::uint32_t>(i));
    } else {
      occupied_log_overflowed_ = true;
    }
  }
  states_[i] = state;
  ++change_stamp_;
  block_stamps_[block] = change_stamp_;
}

void OccupancyGrid::mergeFrom(const OccupancyGrid& other) {
  if (other.width_ != width_ || other.height_ != height_ || !other.origin_.isApprox(origin_) ||
      other.params_.resolution != params_.resolution)
    throw std::invalid_argument("OccupancyGrid::mergeFrom: grids of another geometry");
  for (int row = 0; row < height_; ++row) {
    for (int column = 0; column < width_; ++column) {
      const std::size_t i = index(column, row);
      const float theirs = other.log_odds_[i];
      if (std::abs(theirs) > std::abs(log_odds_[i])) store(column, row, theirs);
    }
  }
}

void OccupancyGrid::set(int column, int row, CellState state) {
  store(column, row,
        static_cast<float>(state == CellState::Free       ? params_.clamp_min
                           : state == CellState::Occupied ? params_.clamp_max
                                                          : 0.0));
}

std::uint64_t OccupancyGrid::latestChangeNear(const Eigen::Vector2d& point, double radius) const {
  const Eigen::Vector2d lower =
      (point - origin_).array() / params_.resolution - radius / params_.resolution;
  const Eigen::Vector2d upper =
      (point - origin_).array() / params_.resolution + radius / params_.resolution;
  const int first_column = std::max(0, static_cast<int>(std::floor(lower.x())) / kBlockCells);
  const int first_row = std::max(0, static_cast<int>(std::floor(lower.y())) / kBlockCells);
  const int last_column = std::min(
      block_columns_ - 1, std::max(0, static_cast<int>(std::floor(upper.x()))) / kBlockCells);
  const int last_row =
      std::min(block_rows_ - 1, std::max(0, static_cast<int>(std::floor(upper.y()))) / kBlockCells);
  std::uint64_t latest = 0;
  for (int row = first_row; row <= last_row; ++row) {
    for (int column = first_column; column <= last_column; ++column) {
      latest =
          std::max(latest, block_stamps_[static_cast<std::size_t>(row) * block_columns_ + column]);
    }
  }
  return latest;
}

std::vector<Eigen::Vector2d> OccupancyGrid::occupiedWithin(const Eigen::Vector2d& centre,
                                                            double reach) const {
  std::vector<Eigen::Vector2d> centres;
  const double r = params_.resolution;
  const auto clampedCell = [&](double value, double origin, int size) {
    return std::clamp(static_cast<int>(std::floor((value - origin) / r)), 0, size - 1);
  };
  const int column_begin = clampedCell(centre.x() - reach, origin_.x(), width_);
  const int column_end = clampedCell(centre.x() + reach, origin_.x(), width_);
  const int row_begin = clampedCell(centre.y() - reach, origin_.y(), height_);
  const int row_end = clampedCell(centre.y() + reach, origin_.y(), height_);
  for (int row = row_begin; row <= row_end; ++row) {
    for (int column = column_begin; column <= column_end; ++column) {
      if (states_[index(column, row)] != CellState::Occupied) continue;
      const Eigen::Vector2d cell = OccupancyGrid::centre(column, row);
      if ((cell - centre).norm() <= reach) centres.push_back(cell);
    }
  }
  return centres;
}

// Amanatides-Woo traversal of the cells from `from` to `to` (world, m): every cell the segment
// passes gets a miss; the last cell too when `include_end`.
void OccupancyGrid::traceFree(const Eigen::Vector2d& from, const Eigen::Vector2d& to,
                              bool include_end) {
  int column = 0, row = 0, end_column = 0, end_row = 0;
  cellOf(from, column, row);
  cellOf(to, end_column, end_row);
  const Eigen::Vector2d direction = to - from;
  const int step_x = direction.x() > 0 ? 1 : -1, step_y = direction.y() > 0 ? 1 : -1;
  const double r = params_.resolution;
  auto boundary = [&](double position, double origin, int cell, int step) {
    return origin + (cell + (step > 0 ? 1 : 0)) * r - position;
  };
  double t_max_x =
      direction.x() != 0.0 ? boundary(from.x(), origin_.x(), column, step_x) / direction.x() : 1e30;
  double t_max_y =
      direction.y() != 0.0 ? boundary(from.y(), origin_.y(), row, step_y) / direction.y() : 1e30;
  const double t_delta_x = direction.x() != 0.0 ? r / std::abs(direction.x()) : 1e30;
  const double t_delta_y = direction.y() != 0.0 ? r / std::abs(direction.y()) : 1e30;
  const int limit = 2 * (std::abs(end_column - column) + std::abs(end_row - row)) + 2;
  // The cell's index follows the walk (meaningful only inside the grid, where it is used).
  long at = static_cast<long>(row) * width_ + column;
  const long row_step = static_cast<long>(step_y) * width_;
  const double miss = params_.miss;
  for (int i = 0; i < limit; ++i) {
    const bool at_end = column == end_column && row == end_row;
    const bool inside = static_cast<unsigned>(column) < static_cast<unsigned>(width_) &&
                        static_cast<unsigned>(row) < static_cast<unsigned>(height_);
    if (inside && (!at_end || include_end)) addAt(static_cast<std::size_t>(at), column, row, miss);
    if (at_end) break;
    if (t_max_x < t_max_y) {
      t_max_x += t_delta_x;
      column += step_x;
      at += step_x;
    } else {
      t_max_y += t_delta_y;
      row += step_y;
      at += row_step;
    }
  }
}

void OccupancyGrid::integrateScan(const sensors::LaserScan& scan, const Eigen::Isometry3d& X_WS,
                                  std::vector<char>* observed) {
  if (observed && observed->size() != log_odds_.size())
    throw std::invalid_argument("integrateScan: the observed mask is not over the grid's cells");
  observed_ = observed;
  // Scans of one layout after another: the beams' directions are computed once.
  if (beam_directions_.size() != scan.ranges.size() || beams_angle_min_ != scan.angle_min ||
      beams_angle_increment_ != scan.angle_increment) {
    beams_angle_min_ = scan.angle_min;
    beams_angle_increment_ = scan.angle_increment;
    beam_directions_.clear();
    for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
      const double angle = scan.angle_min + static_cast<double>(i) * scan.angle_increment;
      beam_directions_.emplace_back(std::cos(angle), std::sin(angle), 0.0);
    }
  }
  const Eigen::Vector2d origin = X_WS.translation().head<2>();
  const Eigen::Matrix3d R_WS = X_WS.rotation();
  for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
    const Eigen::Vector3d direction = R_WS * beam_directions_[i];
    const Eigen::Vector2d planar = direction.head<2>().normalized();
    const double range = scan.ranges[i];
    const Eigen::Vector2d end = origin + range * planar;
    const bool miss = range >= scan.range_max;
    const bool on_robot = i < scan.robot_hit.size() && scan.robot_hit[i] >= 0;
    traceFree(origin, end, miss);
    // The hit cell is the one just past the surface (a face on a cell boundary belongs to the
    // obstacle's cell, not to the free cell before it).
    int column = 0, row = 0;
    if (!miss && !on_robot && cellOf(origin + (range + 1e-3) * planar, column, row))
      add(column, row, params_.hit);
  }
  observed_ = nullptr;
}

std::size_t OccupancyGrid::count(CellState wanted) const {
  std::size_t total = 0;
  for (int row = 0; row < height_; ++row) {
    for (int column = 0; column < width_; ++column) total += state(column, row) == wanted;
  }
  return total;
}

std::string OccupancyGrid::pgm() const {
  std::string image = fmt::format("P5\n# ugvmav occupancy grid, {} m/cell\n{} {}\n255\n",
                                  params_.resolution, width_, height_);
  for (int row = height_ - 1; row >= 0; --row) {
    for (int column = 0; column < width_; ++column) {
      const CellState cell = state(column, row);
      image.push_back(static_cast<char>(cell == CellState::Free       ? 254
                                        : cell == CellState::Occupied ? 0
                                                                      : 205));
    }
  }
  return image;
}

std::string OccupancyGrid::yaml(const std::string& image_file) const {
  return fmt::format(
      "image: {}\nresolution: {}\norigin: [{}, {}, 0.0]\nnegate: 0\noccupied_thresh: "
      "0.65\nfree_thresh: 0.196\n",
      image_file, params_.resolution, origin_.x(), origin_.y());
}

void OccupancyGrid::writeMapServer(const std::filesystem::path& prefix) const {
  const std::filesystem::path image = prefix.string() + ".pgm";
  world::writeFileAtomically(image, pgm());
  world::writeFileAtomically(prefix.string() + ".yaml", yaml(image.filename().string()));
}

}  // namespace ugvmav::planner
