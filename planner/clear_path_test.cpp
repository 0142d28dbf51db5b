#include "planner/clear_path.hpp"

#include <catch2/catch.hpp>
#include <cmath>

namespace planner = ugvmav::planner;

namespace {

// A 6 m x 4 m room of 0.1 m cells, open inside, with a wall at x = 3 m and a door 0.8 m wide
// from y = 0.4 to 1.2 m (near the room's lower side).
planner::PlanningGrid roomWithDoor() {
  planner::PlanningGrid grid;
  grid.width = 60;
  grid.height = 40;
  grid.resolution = 0.1;
  grid.open.assign(60 * 40, 1);
  for (int row = 0; row < 40; ++row) {
    const double y = (row + 0.5) * 0.1;
    if (y > 0.4 && y < 1.2) continue;
    grid.open[static_cast<std::size_t>(row) * 60 + 30] = 0;
  }
  return grid;
}

// The least clearance of the straight segments of `path` (sampled every 2 cm) over `grid`.
double leastClearance(const planner::PlanningGrid& grid, const std::vector<Eigen::Vector2d>& path) {
  const std::vector<double> clearance = planner::clearanceMap(grid);
  double least = 1e9;
  for (std::size_t k = 1; k < path.size(); ++k) {
    const double length = (path[k] - path[k - 1]).norm();
    for (double s = 0.0; s <= length; s += 0.02) {
      int column = 0, row = 0;
      REQUIRE(grid.cellOf(path[k - 1] + (path[k] - path[k - 1]) * (s / length), column, row));
      least = std::min(least, clearance[static_cast<std::size_t>(row) * grid.width + column]);
    }
  }
  return least;
}

}  // namespace

TEST_CASE("the clearance map measures the distance to the nearest closed cell") {
  const planner::PlanningGrid grid = roomWithDoor();
  const std::vector<double> clearance = planner::clearanceMap(grid);
  CHECK(clearance[20 * 60 + 30] == 0.0);           // the wall
  CHECK(clearance[20 * 60 + 25] == Approx(0.5));   // five cells left of it
  CHECK(clearance[8 * 60 + 30] == Approx(0.4));    // the door, 4 rows below its upper jamb
}

TEST_CASE("a path through a door goes through its middle, not past the jamb") {
  const planner::PlanningGrid grid = roomWithDoor();
  // From the upper left to the upper right: the shortest path would graze the jamb at y = 1.2.
  const std::vector<Eigen::Vector2d> path =
      planner::clearPath(grid, Eigen::Vector2d(1.0, 3.0), Eigen::Vector2d(5.0, 3.0));
  REQUIRE(path.size() >= 3);
  CHECK(path.front() == Eigen::Vector2d(1.0, 3.0));
  CHECK(path.back() == Eigen::Vector2d(5.0, 3.0));
  CHECK(leastClearance(grid, path) >= 0.25);
  // Without the clearance cost the path cuts closer.
  planner::ClearPathParams greedy;
  greedy.weight = 0.0;
  CHECK(leastClearance(grid, planner::clearPath(grid, Eigen::Vector2d(1.0, 3.0),
                                               Eigen::Vector2d(5.0, 3.0), greedy)) < 0.2);
}

TEST_CASE("no path when the goal is walled off") {
  planner::PlanningGrid grid = roomWithDoor();
  for (int row = 0; row < 40; ++row) grid.open[static_cast<std::size_t>(row) * 60 + 30] = 0;
  CHECK(planner::clearPath(grid, Eigen::Vector2d(1.0, 3.0), Eigen::Vector2d(5.0, 3.0)).empty());
}
