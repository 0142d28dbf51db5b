#include "planner/elevated_map.hpp"

#include <fmt/format.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace ugvmav::planner {

void ElevatedParams::validate() const {
  using world::checkRange;
  using world::Range;
  checkRange("planner.elevated.tolerance", tolerance, Range::open(0, 2));
  checkRange("planner.elevated.footprint", footprint, Range::open(0, 10));
  checkRange("planner.elevated.min_size", min_size, Range::closedOpen(1, 100000));
  checkRange("planner.elevated.max_pocket_area", max_pocket_area, Range::open(0, 1e4));
  checkRange("planner.elevated.max_leg_size", max_leg_size, Range::closedOpen(0, 1));
  checkRange("planner.elevated.max_table_span", max_table_span, Range::open(0, 20));
  checkRange("planner.elevated.min_table_width", min_table_width, Range::closedOpen(0, 20));
  checkRange("planner.elevated.max_table_area", max_table_area, Range::open(0, 400));
}

ElevatedMap::ElevatedMap(const OccupancyGrid& grid)
    : width_(grid.width()),
      height_(grid.height()),
      passed_(static_cast<std::size_t>(grid.width()) * grid.height(), 0),
      hit_(passed_.size(), 0) {}

void ElevatedMap::integrateSonar(const OccupancyGrid& grid, const sensors::SonarReading& reading,
                                 const sensors::SonarParams& sonar, const Eigen::Vector2d& position,
                                 const ElevatedParams& params) {
  params.validate();
  if (!(reading.range_max > 0.0) || reading.ranges.empty()) return;  // nothing to trace
  const double step = 0.5 * grid.resolution();
  // Rays dense enough to meet every cell the beam covers (a table leg is one cell). The sensor
  // samples its beam with a fan of its own; a thin full-height edge (a wall end) between the
  // fan's rays gives a pass that no echo contradicts, which the majority of hits outvotes.
  const int rays = std::max(
      2, 1 + static_cast<int>(std::ceil(sonar.beam_width * reading.range_max / grid.resolution())));
  for (std::size_t k = 0; k < reading.ranges.size(); ++k) {
    const double range = reading.ranges[k];
    for (int ray = 0; ray < rays; ++ray) {
      const double offset = sensors::sonarFanOffset(ray, rays, sonar.beam_width);
      const Eigen::Vector2d direction(std::cos(reading.angles[k] + offset),
                                      std::sin(reading.angles[k] + offset));
      // The first occupied cell g along the ray, and the occupied run that starts there.
      for (double distance = 0.0; distance <= reading.range_max; distance += step) {
        int column = 0, row = 0;
        if (!grid.cellOf(position + distance * direction, column, row)) break;
        if (grid.state(column, row) != CellState::Occupied) continue;
        if (range > distance + params.tolerance) {
          // The echo came from beyond: the beam passed over this obstacle. Mark its cells
          // along the ray (up to the echo) as elevated.
          for (double d = distance; d < range - params.tolerance; d += step) {
            int c = 0, r = 0;
            if (!grid.cellOf(position + d * direction, c, r) ||
                grid.state(c, r) != CellState::Occupied)
              break;
            ++passed_[index(c, r)];
          }
        } else if (std::abs(range - distance) <= params.tolerance) {
          ++hit_[index(column, row)];
        }
        break;
      }
    }
  }
}

void ElevatedMap::mergeFrom(const ElevatedMap& other) {
  if (other.width_ != width_ || other.height_ != height_)
    throw std::invalid_argument("ElevatedMap::mergeFrom: maps of another size");
  for (std::size_t i = 0; i < passed_.size(); ++i) {
    passed_[i] = std::max(passed_[i], other.passed_[i]);
    hit_[i] = std::max(hit_[i], other.hit_[i]);
  }
}

std::size_t ElevatedMap::elevatedCount() const {
  std::size_t count = 0;
  for (std::size_t i = 0; i < passed_.size(); ++i) count += passed_[i] > hit_[i];
  return count;
}

std::vector<char> ElevatedMap::region(const OccupancyGrid& grid,
                                      const ElevatedParams& params) const {
  std::vector<char> result(passed_.size(), 0);
  for (std::size_t i = 0; i < passed_.size(); ++i) result[i] = passed_[i] > hit_[i];
  // Unknown pockets next to elevated marks, each 4-connected unknown component flooded once;
  // a flood that grows past max_pocket_area is no pocket (and marks its cells open, so that a
  // later flood into the same component knows at once).
  const std::size_t cap = static_cast<std::size_t>(
      std::ceil(params.max_pocket_area / (grid.resolution() * grid.resolution())));
  std::vector<int> flood(passed_.size(), 0);  // which flood reached a cell (0: none)
  int current = 0;
  const std::vector<CellState>& states = grid.states();
  std::vector<int> component, stack;
  constexpr int kSteps[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
  auto unknownCell = [&](std::size_t i) {
    return states[i] == CellState::Unknown && passed_[i] <= hit_[i];
  };
  for (int row = 0; row < height_; ++row) {
    for (int column = 0; column < width_; ++column) {
      if (!elevated(column, row)) continue;
      for (const auto& seed_step : kSteps) {
        const int seed_column = column + seed_step[0], seed_row = row + seed_step[1];
        if (seed_column < 0 || seed_row < 0 || seed_column >= width_ || seed_row >= height_)
          continue;
        const std::size_t seed = index(seed_column, seed_row);
        if (flood[seed] != 0 || !unknownCell(seed)) continue;
        ++current;
        component.clear();
        stack.assign(1, static_cast<int>(seed));
        flood[seed] = current;
        // Open: touches the border or a cell an earlier (open) flood reached, or grows too big.
        // An earlier flood that closed a pocket labelled its whole component.
        bool open = false;
        std::size_t bordering = 0, bordering_elevated = 0;
        while (!stack.empty() && !open) {
          const int cell = stack.back();
          stack.pop_back();
          component.push_back(cell);
          if (component.size() > cap) open = true;
          const int cell_column = cell % width_, cell_row = cell / width_;
          for (const auto& step : kSteps) {
            const int c = cell_column + step[0], r = cell_row + step[1];
            if (c < 0 || r < 0 || c >= width_ || r >= height_) {
              open = true;
              continue;
            }
            const std::size_t i = index(c, r);
            if (unknownCell(i)) {
              if (flood[i] == 0) {
                flood[i] = current;
                stack.push_back(static_cast<int>(i));
              } else if (flood[i] != current) {
                open = true;
              }
              continue;
            }
            ++bordering;
            bordering_elevated += passed_[i] > hit_[i];
          }
        }
        // Enclosed: at least half of what borders it is elevated marks (the rest: the LRF's
        // gaps in a desk's outline, where beams grazing a face freed its cells, and corners).
        if (open || bordering == 0 || 2 * bordering_elevated < bordering) continue;
        for (const int cell : component) result[static_cast<std::size_t>(cell)] = 1;
      }
    }
  }
  addTables(grid, params, result);
  return result;
}

void ElevatedMap::addTables(const OccupancyGrid& grid, const ElevatedParams& params,
                            std::vector<char>& region) const {
  // Leg-sized groups of elevated marks (8-connected, at most max_leg_cells cells), by centre.
  const int max_leg_cells = std::max(
      1, static_cast<int>(std::lround(std::pow(params.max_leg_size / grid.resolution(), 2))));
  std::vector<char> visited(passed_.size(), 0);
  std::vector<Eigen::Vector2d> legs;
  std::vector<int> stack, group;
  for (int row = 0; row < height_; ++row) {
    for (int column = 0; column < width_; ++column) {
      const std::size_t start = index(column, row);
      if (visited[start] || !elevated(column, row)) continue;
      visited[start] = 1;
      stack.assign(1, static_cast<int>(start));
      group.clear();
      while (!stack.empty()) {
        const int cell = stack.back();
        stack.pop_back();
        group.push_back(cell);
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dx = -1; dx <= 1; ++dx) {
            const int c = cell % width_ + dx, r = cell / width_ + dy;
            if (c < 0 || r < 0 || c >= width_ || r >= height_) continue;
            const std::size_t i = index(c, r);
            if (visited[i] || !elevated(c, r)) continue;
            visited[i] = 1;
            stack.push_back(static_cast<int>(i));
          }
        }
      }
      if (static_cast<int>(group.size()) > max_leg_cells) continue;
      // A leg stands in open floor: every cell around the group is known free (stray marks on
      // a wall or in a corner touch other obstacles or the unknown).
      bool isolated = true;
      for (const int cell : group) {
        for (int dy = -1; dy <= 1 && isolated; ++dy) {
          for (int dx = -1; dx <= 1 && isolated; ++dx) {
            const int c = cell % width_ + dx, r = cell / width_ + dy;
            if (c < 0 || r < 0 || c >= width_ || r >= height_) {
              isolated = false;
              continue;
            }
            const std::size_t i = index(c, r);
            if (!elevated(c, r) && grid.states()[i] != CellState::Free) isolated = false;
          }
        }
      }
      if (!isolated) continue;
      Eigen::Vector2d centre = Eigen::Vector2d::Zero();
      for (const int cell : group)
        centre += grid.origin() +
                  grid.resolution() * Eigen::Vector2d(cell % width_ + 0.5, cell / width_ + 0.5);
      legs.push_back(centre / static_cast<double>(group.size()));
    }
  }
  if (legs.size() < 3) return;
  // Legs within a table's span of each other (single linkage) form one table; three or more
  // legs whose hull is wide in both directions give its top.
  std::vector<int> table(legs.size(), -1);
  int tables = 0;
  for (std::size_t first = 0; first < legs.size(); ++first) {
    if (table[first] >= 0) continue;
    table[first] = tables;
    std::vector<std::size_t> queue{first};
    for (std::size_t k = 0; k < queue.size(); ++k) {
      for (std::size_t other = 0; other < legs.size(); ++other) {
        if (table[other] >= 0 || (legs[other] - legs[queue[k]]).norm() > params.max_table_span)
          continue;
        table[other] = tables;
        queue.push_back(other);
      }
    }
    ++tables;
  }
  for (int t = 0; t < tables; ++t) {
    std::vector<cv::Point2f> corners;
    for (std::size_t k = 0; k < legs.size(); ++k) {
      if (table[k] != t) continue;
      const Eigen::Vector2d local = (legs[k] - grid.origin()) / grid.resolution();
      corners.emplace_back(static_cast<float>(local.x()), static_cast<float>(local.y()));
    }
    if (corners.size() < 3) continue;
    const cv::RotatedRect box = cv::minAreaRect(corners);
    const double narrow = std::min(box.size.width, box.size.height) * grid.resolution();
    if (narrow < params.min_table_width) continue;  // legs in a line: no table
    if (box.size.area() * grid.resolution() * grid.resolution() > params.max_table_area) continue;
    std::vector<cv::Point2f> hull_float;
    cv::convexHull(corners, hull_float);
    std::vector<cv::Point> hull;
    for (const cv::Point2f& point : hull_float)
      hull.emplace_back(static_cast<int>(std::lround(point.x)),
                        static_cast<int>(std::lround(point.y)));
    cv::Mat mask = cv::Mat::zeros(height_, width_, CV_8U);
    cv::fillConvexPoly(mask, hull, cv::Scalar(1));
    for (int row = 0; row < height_; ++row) {
      const uchar* line = mask.ptr<uchar>(row);
      for (int column = 0; column < width_; ++column) {
        if (line[column] && grid.state(column, row) != CellState::Occupied)
          region[index(column, row)] = 1;
      }
    }
  }
}

std::vector<char> unmappedElevated(const std::vector<char>& region, const std::vector<char>& seen) {
  std::vector<char> result = region;
  if (!seen.empty()) {
    for (std::size_t i = 0; i < result.size(); ++i) result[i] = result[i] && !seen[i];
  }
  return result;
}

std::vector<char> unexploredFromAbove(const OccupancyGrid& grid, const std::vector<char>& region,
                                      const std::vector<char>& seen) {
  std::vector<char> result = region;
  for (int row = 0; row < grid.height(); ++row) {
    for (int column = 0; column < grid.width(); ++column) {
      const std::size_t i = static_cast<std::size_t>(row) * grid.width() + column;
      result[i] = (result[i] || grid.state(column, row) == CellState::Unknown) &&
                  (seen.empty() || !seen[i]);
    }
  }
  return result;
}

namespace {

// Calls visit(offset) for each cell set in `cells` whose centre lies within `radius` m of
// `point`, with offset = centre - point.
template <typename Visit>
void forCellsWithin(const OccupancyGrid& grid, const std::vector<char>& cells,
                    const Eigen::Vector2d& point, double radius, Visit visit) {
  const Eigen::Vector2d cell = (point - grid.origin()) / grid.resolution();
  const int reach = static_cast<int>(std::ceil(radius / grid.resolution())) + 1;
  const int centre_column = static_cast<int>(std::floor(cell.x()));
  const int centre_row = static_cast<int>(std::floor(cell.y()));
  for (int row = std::max(0, centre_row - reach);
       row <= std::min(grid.height() - 1, centre_row + reach); ++row) {
    for (int column = std::max(0, centre_column - reach);
         column <= std::min(grid.width() - 1, centre_column + reach); ++column) {
      if (!cells[static_cast<std::size_t>(row) * grid.width() + column]) continue;
      const Eigen::Vector2d offset =
          grid.origin() + grid.resolution() * Eigen::Vector2d(column + 0.5, row + 0.5) - point;
      if (offset.norm() <= radius) visit(offset);
    }
  }
}

}  // namespace

double unmappedArea(const OccupancyGrid& grid, const std::vector<char>& unmapped,
                    const Eigen::Vector2d& point, double radius) {
  int count = 0;
  forCellsWithin(grid, unmapped, point, radius, [&](const Eigen::Vector2d&) { ++count; });
  return count * grid.resolution() * grid.resolution();
}

double directionTo(const OccupancyGrid& grid, const std::vector<char>& cells,
                   const Eigen::Vector2d& point, double radius) {
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  forCellsWithin(grid, cells, point, radius, [&](const Eigen::Vector2d& offset) { sum += offset; });
  return sum.norm() > 1e-12 ? std::atan2(sum.y(), sum.x()) : 0.0;
}

std::vector<Candidate> passiveMavCandidates(const OccupancyGrid& grid,
                                            const std::vector<char>& region,
                                            const std::vector<char>& seen,
                                            const ElevatedParams& params,
                                            const FrontierParams& frontier_params) {
  params.validate();
  const int width = grid.width(), height = grid.height();
  const std::vector<char> unmapped = unmappedElevated(region, seen);
  const std::vector<char> unexplored = unexploredFromAbove(grid, region, seen);
  auto inRegion = [&](int column, int row) {
    return column >= 0 && row >= 0 && column < width && row < height &&
           region[static_cast<std::size_t>(row) * width + column];
  };
  // Boundary cells: unmapped region cells with a 4-neighbour outside the region.
  std::vector<char> boundary(region.size(), 0);
  for (int row = 0; row < height; ++row) {
    for (int column = 0; column < width; ++column) {
      const std::size_t i = static_cast<std::size_t>(row) * width + column;
      if (!unmapped[i]) continue;
      if (!inRegion(column + 1, row) || !inRegion(column - 1, row) || !inRegion(column, row + 1) ||
          !inRegion(column, row - 1)) {
        boundary[i] = 1;
      }
    }
  }
  const std::vector<Frontier> groups = groupCells(boundary, width, height, params.min_size);
  // One candidate per piece of cluster_length, at its middle cell.
  std::vector<Candidate> candidates;
  const std::size_t piece = std::max<std::size_t>(
      1, static_cast<std::size_t>(std::lround(frontier_params.cluster_length / grid.resolution())));
  for (std::size_t g = 0; g < groups.size(); ++g) {
    const auto& cells = groups[g].cells;
    for (std::size_t first = 0; first < cells.size(); first += piece) {
      const Cell middle = cells[std::min(cells.size() - 1, first + piece / 2)];
      Candidate candidate;
      candidate.kind = CandidateKind::PassiveMav;
      candidate.position = grid.origin() + grid.resolution() * Eigen::Vector2d(middle.column + 0.5,
                                                                               middle.row + 0.5);
      candidate.frontier = static_cast<int>(g);
      candidate.gain = unmappedArea(grid, unexplored, candidate.position, params.footprint);
      candidate.yaw = directionTo(grid, unexplored, candidate.position, params.footprint);
      candidates.push_back(candidate);
    }
  }
  return candidates;
}

}  // namespace ugvmav::planner
