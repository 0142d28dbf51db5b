#include "planner/distance_field.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace ugvmav::planner {
namespace {

constexpr std::uint32_t kUnset = std::numeric_limits<std::uint32_t>::max();  // open, unreached
constexpr std::uint32_t kClosed = kUnset - 1;                                // not traversable
constexpr std::uint32_t kStraight = 5, kDiagonal = 7;  // 7 / 5 = 1.4, against sqrt(2) = 1.414

}  // namespace

bool PlanningGrid::cellOf(const Eigen::Vector2d& point, int& column, int& row) const {
  const Eigen::Vector2d cell = (point - origin) / resolution;
  column = static_cast<int>(std::floor(cell.x()));
  row = static_cast<int>(std::floor(cell.y()));
  return column >= 0 && row >= 0 && column < width && row < height;
}

PlanningGrid coarsen(const OccupancyGrid& grid, const std::vector<char>& fine_open,
                     double resolution) {
  const int factor = static_cast<int>(std::lround(resolution / grid.resolution()));
  if (factor < 1 || std::abs(factor * grid.resolution() - resolution) > 1e-9)
    throw std::invalid_argument("planning resolution must be a whole multiple of the grid's");
  PlanningGrid planning;
  planning.origin = grid.origin();
  planning.resolution = resolution;
  planning.width = (grid.width() + factor - 1) / factor;
  planning.height = (grid.height() + factor - 1) / factor;
  planning.open.assign(static_cast<std::size_t>(planning.width) * planning.height, 0);
  for (int row = 0; row < grid.height(); ++row) {
    const std::size_t coarse_row = static_cast<std::size_t>(row / factor) * planning.width;
    const std::size_t fine_row = static_cast<std::size_t>(row) * grid.width();
    for (int column = 0; column < grid.width(); ++column) {
      if (fine_open[fine_row + column]) planning.open[coarse_row + column / factor] = 1;
    }
  }
  return planning;
}

DistanceField::DistanceField(const PlanningGrid& grid, const Eigen::Vector2d& start,
                             const std::vector<Eigen::Vector2d>& goals)
    : origin_(grid.origin),
      width_(grid.width),
      height_(grid.height),
      resolution_(grid.resolution),
      cost_(grid.open.size(), kUnset) {
  for (std::size_t i = 0; i < cost_.size(); ++i) {
    if (!grid.open[i]) cost_[i] = kClosed;
  }
  int column = 0, row = 0;
  if (!grid.cellOf(start, column, row)) return;
  // Goals: the cells whose settling ends the search. A goal in a closed cell is reached through
  // its open neighbours (see at()), so those are the goals then.
  std::vector<char> goal(grid.open.size(), 0);
  std::size_t goals_left = 0;
  const std::size_t start_index = static_cast<std::size_t>(row) * width_ + column;
  auto addGoal = [&](int c, int r) {
    if (c < 0 || r < 0 || c >= width_ || r >= height_) return;
    const std::size_t i = static_cast<std::size_t>(r) * width_ + c;
    if ((!grid.open[i] && i != start_index) || goal[i]) return;
    goal[i] = 1;
    ++goals_left;
  };
  for (const Eigen::Vector2d& point : goals) {
    int c = 0, r = 0;
    if (!grid.cellOf(point, c, r)) continue;
    const std::size_t i = static_cast<std::size_t>(r) * width_ + c;
    if (grid.open[i] || i == start_index) {
      addGoal(c, r);
      continue;
    }
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) addGoal(c + dx, r + dy);
    }
  }
  const bool all = goals.empty();
  // Dial's algorithm: a circular bucket queue over costs (edges cost at most kDiagonal).
  std::vector<std::vector<int>> buckets(kDiagonal + 1);
  const int first = row * width_ + column;
  cost_[static_cast<std::size_t>(first)] = 0;
  buckets[0].push_back(first);
  std::size_t queued = 1;
  const int offsets[8] = {1, -1, width_, -width_, width_ + 1, width_ - 1, -width_ + 1, -width_ - 1};
  const int dcol[8] = {1, -1, 0, 0, 1, -1, 1, -1};
  const int drow[8] = {0, 0, 1, -1, 1, 1, -1, -1};
  const std::uint32_t step[8] = {kStraight, kStraight, kStraight, kStraight,
                                 kDiagonal, kDiagonal, kDiagonal, kDiagonal};
  std::vector<int> current;
  for (std::uint32_t cost = 0; queued > 0; ++cost) {
    std::vector<int>& bucket = buckets[cost % buckets.size()];
    current.swap(bucket);
    bucket.clear();
    for (const int i : current) {
      --queued;
      if (cost_[static_cast<std::size_t>(i)] != cost) continue;  // stale entry
      if (!all && goal[static_cast<std::size_t>(i)]) {
        goal[static_cast<std::size_t>(i)] = 0;
        if (--goals_left == 0) {
          queued = 0;
          break;
        }
      }
      const int c = i % width_, r = i / width_;
      for (int k = 0; k < 8; ++k) {
        const int nc = c + dcol[k], nr = r + drow[k];
        if (nc < 0 || nr < 0 || nc >= width_ || nr >= height_) continue;
        const int next = i + offsets[k];
        if (!grid.open[static_cast<std::size_t>(next)]) continue;
        if (k >= 4 && (!grid.open[static_cast<std::size_t>(i + dcol[k])] ||
                       !grid.open[static_cast<std::size_t>(i + drow[k] * width_)]))
          continue;  // no corner cutting
        const std::uint32_t candidate = cost + step[k];
        if (candidate >= cost_[static_cast<std::size_t>(next)]) continue;
        cost_[static_cast<std::size_t>(next)] = candidate;
        buckets[candidate % buckets.size()].push_back(next);
        ++queued;
      }
    }
    current.clear();
  }
}

int DistanceField::reachedCell(const Eigen::Vector2d& point) const {
  const Eigen::Vector2d cell = (point - origin_) / resolution_;
  const int column = static_cast<int>(std::floor(cell.x()));
  const int row = static_cast<int>(std::floor(cell.y()));
  if (column < 0 || row < 0 || column >= width_ || row >= height_) return -1;
  const int own = row * width_ + column;
  if (cost_[static_cast<std::size_t>(own)] != kClosed)
    return cost_[static_cast<std::size_t>(own)] == kUnset ? -1 : own;
  // A closed cell: through its best reached neighbour.
  int best_cell = -1;
  std::uint32_t best = kClosed;
  for (int dy = -1; dy <= 1; ++dy) {
    for (int dx = -1; dx <= 1; ++dx) {
      const int c = column + dx, r = row + dy;
      if (c < 0 || r < 0 || c >= width_ || r >= height_) continue;
      const std::uint32_t through = cost_[static_cast<std::size_t>(r) * width_ + c];
      if (through >= kClosed) continue;
      const std::uint32_t total = through + ((dx != 0 && dy != 0) ? kDiagonal : kStraight);
      if (total < best) {
        best = total;
        best_cell = r * width_ + c;
      }
    }
  }
  return best_cell;
}

double DistanceField::at(const Eigen::Vector2d& point) const {
  const int cell = reachedCell(point);
  if (cell < 0) return std::numeric_limits<double>::infinity();
  const Eigen::Vector2d local = (point - origin_) / resolution_;
  const int own =
      static_cast<int>(std::floor(local.y())) * width_ + static_cast<int>(std::floor(local.x()));
  std::uint32_t cost = cost_[static_cast<std::size_t>(cell)];
  if (cell != own) {
    const bool diagonal = cell % width_ != own % width_ && cell / width_ != own / width_;
    cost += diagonal ? kDiagonal : kStraight;
  }
  return cost * resolution_ / static_cast<double>(kStraight);
}

std::vector<Eigen::Vector2d> DistanceField::pathTo(const Eigen::Vector2d& point) const {
  int cell = reachedCell(point);
  if (cell < 0) return {};
  auto centre = [&](int i) -> Eigen::Vector2d {
    return origin_ + resolution_ * Eigen::Vector2d((i % width_) + 0.5, (i / width_) + 0.5);
  };
  const int dcol[8] = {1, -1, 0, 0, 1, -1, 1, -1};
  const int drow[8] = {0, 0, 1, -1, 1, 1, -1, -1};
  std::vector<Eigen::Vector2d> reversed{point, centre(cell)};
  // Walk down the field: each step to a neighbour whose cost plus the step is this cell's cost
  // (the move Dijkstra settled it by), with the same no-corner-cutting rule.
  while (cost_[static_cast<std::size_t>(cell)] > 0) {
    const int c = cell % width_, r = cell / width_;
    const std::uint32_t here = cost_[static_cast<std::size_t>(cell)];
    int next = -1;
    for (int k = 0; k < 8 && next < 0; ++k) {
      const int nc = c + dcol[k], nr = r + drow[k];
      if (nc < 0 || nr < 0 || nc >= width_ || nr >= height_) continue;
      const int neighbour = nr * width_ + nc;
      const std::uint32_t there = cost_[static_cast<std::size_t>(neighbour)];
      if (there >= kClosed) continue;
      if (k >= 4 && (cost_[static_cast<std::size_t>(r * width_ + nc)] == kClosed ||
                     cost_[static_cast<std::size_t>(nr * width_ + c)] == kClosed))
        continue;
      if (there + (k >= 4 ? kDiagonal : kStraight) == here) next = neighbour;
    }
    if (next < 0) break;  // cannot happen on a settled cell; guards a corrupt field
    cell = next;
    reversed.push_back(centre(cell));
  }
  return {reversed.rbegin(), reversed.rend()};
}

std::vector<Eigen::Vector2d> simplifyPath(const PlanningGrid& grid,
                                          const std::vector<Eigen::Vector2d>& path) {
  if (path.size() <= 2) return path;
  auto clear = [&](const Eigen::Vector2d& from, const Eigen::Vector2d& to) {
    const double length = (to - from).norm();
    const int samples = static_cast<int>(std::ceil(length / (0.25 * grid.resolution)));
    for (int s = 1; s < samples; ++s) {
      int column = 0, row = 0;
      if (!grid.cellOf(from + (to - from) * (static_cast<double>(s) / samples), column, row) ||
          !grid.open[static_cast<std::size_t>(row) * grid.width + column])
        return false;
    }
    return true;
  };
  std::vector<Eigen::Vector2d> simple{path.front()};
  std::size_t at = 0;
  while (at + 1 < path.size()) {
    std::size_t next = at + 1;
    for (std::size_t j = path.size() - 1; j > at + 1; --j) {
      if (clear(path[at], path[j])) {
        next = j;
        break;
      }
    }
    simple.push_back(path[next]);
    at = next;
  }
  return simple;
}

PlanningGrid erode(const PlanningGrid& grid) {
  PlanningGrid eroded = grid;
  for (int row = 0; row < grid.height; ++row) {
    for (int column = 0; column < grid.width; ++column) {
      const std::size_t i = static_cast<std::size_t>(row) * grid.width + column;
      if (!grid.open[i]) continue;
      bool keep = true;
      for (int dy = -1; dy <= 1 && keep; ++dy) {
        for (int dx = -1; dx <= 1 && keep; ++dx) {
          const int c = column + dx, r = row + dy;
          keep = c >= 0 && r >= 0 && c < grid.width && r < grid.height &&
                 grid.open[static_cast<std::size_t>(r) * grid.width + c];
        }
      }
      eroded.open[i] = keep ? 1 : 0;
    }
  }
  return eroded;
}

}  // namespace ugvmav::planner
