#include "planner/elevated_map.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

namespace ugvmav::planner {

void ElevatedParams::validate() const {
  auto check = [](bool ok, const char* name, double value) {
    if (!ok)
      throw std::invalid_argument(
          fmt::format("planner.elevated.{}: out of range ({})", name, value));
  };
  check(tolerance > 0.0 && tolerance < 2.0, "tolerance", tolerance);
  check(footprint > 0.0 && footprint < 10.0, "footprint", footprint);
  check(min_size >= 1 && min_size < 100000, "min_size", min_size);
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
  const double step = 0.5 * grid.resolution();
  const int rays =
      1 + static_cast<int>(std::ceil(sonar.beam_width * reading.range_max / grid.resolution()));
  for (std::size_t k = 0; k < reading.ranges.size(); ++k) {
    const double range = reading.ranges[k];
    for (int ray = 0; ray < rays; ++ray) {
      const double offset = -0.5 * sonar.beam_width + sonar.beam_width * ray / (rays - 1);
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

std::size_t ElevatedMap::elevatedCount() const {
  std::size_t count = 0;
  for (const int value : passed_) count += value > 0;
  return count;
}

std::vector<Candidate> passiveMavCandidates(const OccupancyGrid& grid, const ElevatedMap& elevated,
                                            const ElevatedParams& params,
                                            const FrontierParams& frontier_params) {
  params.validate();
  // Boundary cells: elevated cells with a non-elevated 4-neighbour.
  const int width = grid.width(), height = grid.height();
  auto isElevated = [&](int column, int row) {
    return column >= 0 && row >= 0 && column < width && row < height &&
           elevated.elevated(column, row);
  };
  std::vector<char> boundary(static_cast<std::size_t>(width) * height, 0);
  for (int row = 0; row < height; ++row) {
    for (int column = 0; column < width; ++column) {
      if (!isElevated(column, row)) continue;
      if (!isElevated(column + 1, row) || !isElevated(column - 1, row) ||
          !isElevated(column, row + 1) || !isElevated(column, row - 1)) {
        boundary[static_cast<std::size_t>(row) * width + column] = 1;
      }
    }
  }
  const std::vector<Frontier> groups = groupCells(boundary, width, height, params.min_size);
  // One candidate per piece of cluster_length, at its middle cell; gain = elevated area within
  // the footprint (none of it is mapped from above yet).
  std::vector<Candidate> candidates;
  const std::size_t piece = std::max<std::size_t>(
      1, static_cast<std::size_t>(std::lround(frontier_params.cluster_length / grid.resolution())));
  const int reach = static_cast<int>(std::ceil(params.footprint / grid.resolution()));
  for (std::size_t g = 0; g < groups.size(); ++g) {
    const auto& cells = groups[g].cells;
    for (std::size_t first = 0; first < cells.size(); first += piece) {
      const Cell middle = cells[std::min(cells.size() - 1, first + piece / 2)];
      Candidate candidate;
      candidate.position = grid.origin() + grid.resolution() * Eigen::Vector2d(middle.column + 0.5,
                                                                               middle.row + 0.5);
      candidate.frontier = static_cast<int>(g);
      int count = 0;
      for (int dy = -reach; dy <= reach; ++dy) {
        for (int dx = -reach; dx <= reach; ++dx) {
          if (std::hypot(dx, dy) * grid.resolution() <= params.footprint &&
              isElevated(middle.column + dx, middle.row + dy)) {
            ++count;
          }
        }
      }
      candidate.gain = count * grid.resolution() * grid.resolution();
      candidates.push_back(candidate);
    }
  }
  return candidates;
}

}  // namespace ugvmav::planner
