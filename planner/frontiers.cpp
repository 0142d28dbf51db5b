#include "planner/frontiers.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <stdexcept>

namespace ugvmav::planner {
namespace {

constexpr int kNeighbours4[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
constexpr int kNeighbours8[8][2] = {{1, 0}, {-1, 0}, {0, 1},  {0, -1},
                                    {1, 1}, {1, -1}, {-1, 1}, {-1, -1}};

bool inside(const OccupancyGrid& grid, int column, int row) {
  return column >= 0 && row >= 0 && column < grid.width() && row < grid.height();
}

std::size_t indexOf(const OccupancyGrid& grid, int column, int row) {
  return static_cast<std::size_t>(row) * grid.width() + column;
}

// Free cells at least robot_radius from every occupied cell.
std::vector<char> traversable(const OccupancyGrid& grid, double robot_radius) {
  std::vector<char> result(static_cast<std::size_t>(grid.width()) * grid.height(), 0);
  for (int row = 0; row < grid.height(); ++row) {
    for (int column = 0; column < grid.width(); ++column) {
      result[indexOf(grid, column, row)] = grid.state(column, row) == CellState::Free;
    }
  }
  const int reach = static_cast<int>(std::ceil(robot_radius / grid.resolution()));
  const double limit = robot_radius / grid.resolution();
  for (int row = 0; row < grid.height(); ++row) {
    for (int column = 0; column < grid.width(); ++column) {
      if (grid.state(column, row) != CellState::Occupied) continue;
      for (int dy = -reach; dy <= reach; ++dy) {
        for (int dx = -reach; dx <= reach; ++dx) {
          if (std::hypot(dx, dy) > limit || !inside(grid, column + dx, row + dy)) continue;
          result[indexOf(grid, column + dx, row + dy)] = 0;
        }
      }
    }
  }
  return result;
}

bool nextToUnknown(const OccupancyGrid& grid, int column, int row) {
  for (const auto& n : kNeighbours4) {
    if (inside(grid, column + n[0], row + n[1]) &&
        grid.state(column + n[0], row + n[1]) == CellState::Unknown) {
      return true;
    }
  }
  return false;
}

}  // namespace

const char* toString(CandidateKind kind) {
  switch (kind) {
    case CandidateKind::Ugv:
      return "ugv";
    case CandidateKind::PassiveMav:
      return "passive_mav";
    case CandidateKind::Mav:
      return "mav";
  }
  return "?";
}

void FrontierParams::validate() const {
  auto check = [](bool ok, const char* name, double value) {
    if (!ok)
      throw std::invalid_argument(
          fmt::format("planner.frontiers.{}: out of range ({})", name, value));
  };
  check(robot_radius >= 0.0 && robot_radius < 5.0, "robot_radius", robot_radius);
  check(min_size >= 1 && min_size < 100000, "min_size", min_size);
  check(cluster_length > 0.0 && cluster_length < 100.0, "cluster_length", cluster_length);
  check(sensor_range > 0.0 && sensor_range < 100.0, "sensor_range", sensor_range);
  check(sensor_fov > 0.0 && sensor_fov <= 2.0 * M_PI, "sensor_fov", sensor_fov);
  check(gain_rays >= 2 && gain_rays < 100000, "gain_rays", gain_rays);
}

std::vector<Frontier> ugvFrontiers(const OccupancyGrid& grid,
                                   const std::vector<Eigen::Vector2d>& robots,
                                   const FrontierParams& params) {
  params.validate();
  const std::vector<char> open = traversable(grid, params.robot_radius);
  // Wavefront from the robots over traversable cells; frontier cells are reached cells next
  // to unknown ones.
  std::vector<char> reached(open.size(), 0), frontier(open.size(), 0);
  std::deque<Cell> queue;
  for (const Eigen::Vector2d& robot : robots) {
    Cell cell;
    if (!grid.cellOf(robot, cell.column, cell.row) || reached[indexOf(grid, cell.column, cell.row)])
      continue;
    reached[indexOf(grid, cell.column, cell.row)] =
        1;  // a robot's own cell seeds even when inflated
    queue.push_back(cell);
  }
  while (!queue.empty()) {
    const Cell cell = queue.front();
    queue.pop_front();
    if (grid.state(cell.column, cell.row) == CellState::Free &&
        nextToUnknown(grid, cell.column, cell.row)) {
      frontier[indexOf(grid, cell.column, cell.row)] = 1;
    }
    for (const auto& n : kNeighbours4) {
      const Cell next{cell.column + n[0], cell.row + n[1]};
      if (!inside(grid, next.column, next.row)) continue;
      const std::size_t i = indexOf(grid, next.column, next.row);
      if (reached[i] || !open[i]) continue;
      reached[i] = 1;
      queue.push_back(next);
    }
  }
  return groupCells(frontier, grid.width(), grid.height(), params.min_size);
}

std::vector<Frontier> groupCells(const std::vector<char>& mask, int width, int height,
                                 int min_size) {
  std::vector<Frontier> groups;
  std::vector<char> grouped(mask.size(), 0);
  auto index = [width](int column, int row) {
    return static_cast<std::size_t>(row) * width + column;
  };
  for (int row = 0; row < height; ++row) {
    for (int column = 0; column < width; ++column) {
      if (!mask[index(column, row)] || grouped[index(column, row)]) continue;
      Frontier group;
      std::deque<Cell> pending = {{column, row}};
      grouped[index(column, row)] = 1;
      while (!pending.empty()) {
        const Cell cell = pending.front();
        pending.pop_front();
        group.cells.push_back(cell);
        for (const auto& n : kNeighbours8) {
          const Cell next{cell.column + n[0], cell.row + n[1]};
          if (next.column < 0 || next.row < 0 || next.column >= width || next.row >= height)
            continue;
          const std::size_t i = index(next.column, next.row);
          if (!mask[i] || grouped[i]) continue;
          grouped[i] = 1;
          pending.push_back(next);
        }
      }
      if (static_cast<int>(group.cells.size()) >= min_size) groups.push_back(std::move(group));
    }
  }
  return groups;
}

std::vector<Candidate> ugvCandidates(const OccupancyGrid& grid,
                                     const std::vector<Frontier>& frontiers,
                                     const FrontierParams& params) {
  std::vector<Candidate> candidates;
  const std::size_t piece = std::max<std::size_t>(
      1, static_cast<std::size_t>(std::lround(params.cluster_length / grid.resolution())));
  auto centre = [&](const Cell& cell) -> Eigen::Vector2d {
    return grid.origin() + grid.resolution() * Eigen::Vector2d(cell.column + 0.5, cell.row + 0.5);
  };
  for (std::size_t f = 0; f < frontiers.size(); ++f) {
    const std::vector<Cell>& cells = frontiers[f].cells;  // in wavefront order along the frontier
    for (std::size_t first = 0; first < cells.size(); first += piece) {
      const std::size_t last = std::min(cells.size(), first + piece);
      Eigen::Vector2d mean = Eigen::Vector2d::Zero();
      Eigen::Vector2d towards_unknown = Eigen::Vector2d::Zero();
      for (std::size_t i = first; i < last; ++i) {
        mean += centre(cells[i]);
        for (const auto& n : kNeighbours4) {
          const int column = cells[i].column + n[0], row = cells[i].row + n[1];
          if (inside(grid, column, row) && grid.state(column, row) == CellState::Unknown) {
            towards_unknown += Eigen::Vector2d(n[0], n[1]);
          }
        }
      }
      mean /= static_cast<double>(last - first);
      // The piece's cell nearest to its mean is the target (a reachable frontier cell).
      std::size_t best = first;
      for (std::size_t i = first; i < last; ++i) {
        if ((centre(cells[i]) - mean).squaredNorm() < (centre(cells[best]) - mean).squaredNorm())
          best = i;
      }
      Candidate candidate;
      candidate.position = centre(cells[best]);
      candidate.yaw = std::atan2(towards_unknown.y(), towards_unknown.x());
      candidate.gain = visibilityGain(grid, candidate.position, candidate.yaw, params);
      candidate.frontier = static_cast<int>(f);
      candidates.push_back(candidate);
    }
  }
  return candidates;
}

double visibilityGain(const OccupancyGrid& grid, const Eigen::Vector2d& position, double yaw,
                      const FrontierParams& params) {
  std::vector<char> counted(static_cast<std::size_t>(grid.width()) * grid.height(), 0);
  std::size_t unknown = 0;
  const double step = 0.5 * grid.resolution();
  for (int ray = 0; ray < params.gain_rays; ++ray) {
    const double angle =
        yaw - 0.5 * params.sensor_fov + params.sensor_fov * ray / (params.gain_rays - 1);
    const Eigen::Vector2d direction(std::cos(angle), std::sin(angle));
    for (double distance = 0.0; distance <= params.sensor_range; distance += step) {
      int column = 0, row = 0;
      if (!grid.cellOf(position + distance * direction, column, row)) break;
      const CellState state = grid.state(column, row);
      if (state == CellState::Occupied) break;
      if (state == CellState::Unknown && !counted[indexOf(grid, column, row)]) {
        counted[indexOf(grid, column, row)] = 1;
        ++unknown;
      }
    }
  }
  return static_cast<double>(unknown) * grid.resolution() * grid.resolution();
}

}  // namespace ugvmav::planner
