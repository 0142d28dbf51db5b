#include "planner/clear_path.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <queue>
#include <stdexcept>

namespace ugvmav::planner {

void ClearPathParams::validate() const {
  if (!(wanted_clearance > 0.0 && wanted_clearance < 10.0))
    throw std::invalid_argument("path wanted_clearance must lie in (0, 10) m");
  if (!(weight >= 0.0 && weight < 1000.0))
    throw std::invalid_argument("path clearance weight must lie in [0, 1000)");
}

std::vector<double> clearanceMap(const PlanningGrid& grid) {
  const int width = grid.width, height = grid.height;
  const double infinity = std::numeric_limits<double>::infinity();
  std::vector<double> distance(grid.open.size(), infinity);
  const double straight = grid.resolution, diagonal = std::sqrt(2.0) * grid.resolution;
  for (std::size_t i = 0; i < distance.size(); ++i) {
    if (!grid.open[i]) distance[i] = 0.0;
  }
  // The edge of the grid counts as closed: a cell on it is half a cell from it.
  for (int row = 0; row < height; ++row) {
    for (int column = 0; column < width; ++column) {
      if (row == 0 || column == 0 || row == height - 1 || column == width - 1) {
        double& d = distance[static_cast<std::size_t>(row) * width + column];
        d = std::min(d, 0.5 * straight);
      }
    }
  }
  auto relax = [&](int column, int row, int dx, int dy, double step) {
    const int c = column + dx, r = row + dy;
    if (c < 0 || r < 0 || c >= width || r >= height) return;
    double& d = distance[static_cast<std::size_t>(row) * width + column];
    d = std::min(d, distance[static_cast<std::size_t>(r) * width + c] + step);
  };
  for (int row = 0; row < height; ++row) {
    for (int column = 0; column < width; ++column) {
      relax(column, row, -1, 0, straight);
      relax(column, row, 0, -1, straight);
      relax(column, row, -1, -1, diagonal);
      relax(column, row, 1, -1, diagonal);
    }
  }
  for (int row = height - 1; row >= 0; --row) {
    for (int column = width - 1; column >= 0; --column) {
      relax(column, row, 1, 0, straight);
      relax(column, row, 0, 1, straight);
      relax(column, row, 1, 1, diagonal);
      relax(column, row, -1, 1, diagonal);
    }
  }
  return distance;
}

std::vector<Eigen::Vector2d> clearPath(const PlanningGrid& grid, const Eigen::Vector2d& from,
                                       const Eigen::Vector2d& to, const ClearPathParams& params) {
  params.validate();
  int start_column = 0, start_row = 0, goal_column = 0, goal_row = 0;
  if (!grid.cellOf(from, start_column, start_row) || !grid.cellOf(to, goal_column, goal_row))
    return {};
  const int width = grid.width, height = grid.height;
  const std::vector<double> clearance = clearanceMap(grid);
  const std::size_t start = static_cast<std::size_t>(start_row) * width + start_column;
  auto open = [&](std::size_t i) { return grid.open[i] != 0 || i == start; };
  // Goals: the goal's cell, or its open neighbours when it is closed.
  std::vector<char> goal(grid.open.size(), 0);
  const std::size_t goal_cell = static_cast<std::size_t>(goal_row) * width + goal_column;
  if (open(goal_cell)) {
    goal[goal_cell] = 1;
  } else {
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        const int c = goal_column + dx, r = goal_row + dy;
        if (c < 0 || r < 0 || c >= width || r >= height) continue;
        const std::size_t i = static_cast<std::size_t>(r) * width + c;
        if (open(i)) goal[i] = 1;
      }
    }
  }
  auto penalty = [&](std::size_t i) {
    const double shortfall = std::max(0.0, params.wanted_clearance - clearance[i]);
    return 1.0 + params.weight * shortfall / params.wanted_clearance;
  };
  const double infinity = std::numeric_limits<double>::infinity();
  std::vector<double> cost(grid.open.size(), infinity);
  std::vector<int> parent(grid.open.size(), -1);
  using Entry = std::pair<double, std::size_t>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> queue;
  cost[start] = 0.0;
  queue.push({0.0, start});
  std::size_t reached = grid.open.size();
  while (!queue.empty()) {
    const auto [c, i] = queue.top();
    queue.pop();
    if (c > cost[i]) continue;
    if (goal[i]) {
      reached = i;
      break;
    }
    const int column = static_cast<int>(i % width), row = static_cast<int>(i / width);
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        if (dx == 0 && dy == 0) continue;
        const int nc = column + dx, nr = row + dy;
        if (nc < 0 || nr < 0 || nc >= width || nr >= height) continue;
        const std::size_t n = static_cast<std::size_t>(nr) * width + nc;
        if (!open(n)) continue;
        // No corner cutting past a closed cell.
        if (dx != 0 && dy != 0 &&
            (!open(static_cast<std::size_t>(row) * width + nc) ||
             !open(static_cast<std::size_t>(nr) * width + column)))
          continue;
        const double length = (dx != 0 && dy != 0 ? std::sqrt(2.0) : 1.0) * grid.resolution;
        const double next = c + length * 0.5 * (penalty(i) + penalty(n));
        if (next < cost[n]) {
          cost[n] = next;
          parent[n] = static_cast<int>(i);
          queue.push({next, n});
        }
      }
    }
  }
  if (reached == grid.open.size()) return {};
  std::vector<std::size_t> cells;
  for (int i = static_cast<int>(reached); i >= 0; i = parent[static_cast<std::size_t>(i)])
    cells.push_back(static_cast<std::size_t>(i));
  std::reverse(cells.begin(), cells.end());
  auto centre = [&](std::size_t i) {
    return Eigen::Vector2d(grid.origin +
                           grid.resolution * Eigen::Vector2d(static_cast<double>(i % width) + 0.5,
                                                             static_cast<double>(i / width) + 0.5));
  };
  // Simplify: from each kept cell, the farthest later one reachable in a straight line that
  // stays open and keeps at least the clearance of the stretch it replaces.
  auto lineKeeps = [&](std::size_t a, std::size_t b, double wanted) {
    const Eigen::Vector2d p = centre(cells[a]), q = centre(cells[b]);
    const int samples =
        std::max(1, static_cast<int>(std::ceil((q - p).norm() / (0.25 * grid.resolution))));
    for (int s = 1; s < samples; ++s) {
      int column = 0, row = 0;
      if (!grid.cellOf(p + (q - p) * (static_cast<double>(s) / samples), column, row)) return false;
      const std::size_t i = static_cast<std::size_t>(row) * width + column;
      if (!open(i) || clearance[i] + 1e-9 < wanted) return false;
    }
    return true;
  };
  std::vector<Eigen::Vector2d> path{from};
  std::size_t at = 0;
  while (at + 1 < cells.size()) {
    std::size_t next = at + 1;
    double stretch = std::min(clearance[cells[at]], clearance[cells[at + 1]]);
    std::vector<double> least(cells.size(), 0.0);
    for (std::size_t j = at + 1; j < cells.size(); ++j) {
      stretch = std::min(stretch, clearance[cells[j]]);
      least[j] = std::min(stretch, params.wanted_clearance);
    }
    for (std::size_t j = cells.size() - 1; j > at + 1; --j) {
      if (lineKeeps(at, j, least[j] - 0.5 * grid.resolution)) {
        next = j;
        break;
      }
    }
    if (next + 1 < cells.size()) path.push_back(centre(cells[next]));
    at = next;
  }
  path.push_back(to);
  return path;
}

}  // namespace ugvmav::planner
