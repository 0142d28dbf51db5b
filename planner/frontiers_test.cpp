#include "planner/frontiers.hpp"

#include <algorithm>
#include <catch2/catch.hpp>

namespace planner = ugvmav::planner;

namespace {

// A 40 x 30 grid of 0.1 m cells, all occupied but a free rectangle of columns [c0, c1] and rows
// [r0, r1], with unknown cells where `unknown` says.
planner::OccupancyGrid grid(int c0, int c1, int r0, int r1) {
  planner::OccupancyParams params;
  params.resolution = 0.1;
  planner::OccupancyGrid g(Eigen::Vector2d::Zero(), 40, 30, params);
  for (int row = 0; row < 30; ++row) {
    for (int column = 0; column < 40; ++column) {
      const bool free = column >= c0 && column <= c1 && row >= r0 && row <= r1;
      g.set(column, row, free ? planner::CellState::Free : planner::CellState::Occupied);
    }
  }
  return g;
}

planner::FrontierParams params() {
  planner::FrontierParams p;
  p.robot_radius = 0.2;
  p.min_size = 3;
  return p;
}

}  // namespace

TEST_CASE("a hand-built grid with a known frontier yields exactly those cells") {
  // Free room: columns 2..20, rows 2..20; unknown beyond its east side, columns 21..30.
  planner::OccupancyGrid g = grid(2, 20, 2, 20);
  for (int row = 2; row <= 20; ++row) {
    for (int column = 21; column <= 30; ++column) g.set(column, row, planner::CellState::Unknown);
  }
  const auto frontiers = planner::ugvFrontiers(g, {{1.0, 1.0}}, params());
  REQUIRE(frontiers.size() == 1);
  // Column 20 borders the unknown on rows 2..20. With a 0.2 m (2-cell) robot radius, free cells
  // within two cells of the occupied rows 1 and 21 are not traversable (unknown cells are not
  // obstacles), so the wavefront reaches rows 4..18 of column 20: exactly those are the frontier.
  auto cells = frontiers[0].cells;
  std::sort(cells.begin(), cells.end(), [](const planner::Cell& a, const planner::Cell& b) {
    return a.column != b.column ? a.column < b.column : a.row < b.row;
  });
  std::vector<planner::Cell> reachable;
  for (int row = 4; row <= 18; ++row) reachable.push_back({20, row});
  CHECK(cells == reachable);
  // Candidates face east, with a gain of the unknown area behind the frontier.
  const auto candidates = planner::ugvCandidates(g, frontiers, params());
  REQUIRE(!candidates.empty());
  for (const auto& candidate : candidates) {
    CHECK(std::abs(candidate.yaw) < 1e-9);
    CHECK(candidate.gain > 1.0);
    CHECK(candidate.gain <= 10 * 19 * 0.01 + 1e-9);  // at most the whole unknown block
  }
}

TEST_CASE("an enclosed unknown pocket, or unknown no UGV can reach, yields no frontier") {
  // An unknown pocket walled in by occupied cells inside the free room.
  planner::OccupancyGrid g = grid(2, 30, 2, 25);
  for (int row = 10; row <= 16; ++row) {
    for (int column = 10; column <= 16; ++column) {
      const bool ring = row == 10 || row == 16 || column == 10 || column == 16;
      g.set(column, row, ring ? planner::CellState::Occupied : planner::CellState::Unknown);
    }
  }
  CHECK(planner::ugvFrontiers(g, {{0.5, 0.5}}, params()).empty());
  // Unknown next to free cells that are cut off from the robot by a wall.
  planner::OccupancyGrid split = grid(2, 30, 2, 25);
  for (int row = 2; row <= 25; ++row) split.set(15, row, planner::CellState::Occupied);
  for (int row = 10; row <= 12; ++row) split.set(25, row, planner::CellState::Unknown);
  CHECK(planner::ugvFrontiers(split, {{0.5, 0.5}}, params()).empty());
  // The same unknown is a frontier for a robot on its side.
  CHECK(planner::ugvFrontiers(split, {{0.5, 0.5}, {2.0, 1.0}}, params()).size() == 1);
}

TEST_CASE("the visibility gain counts unknown cells in view only") {
  planner::OccupancyGrid g = grid(2, 35, 2, 25);
  for (int row = 2; row <= 25; ++row) {
    for (int column = 25; column <= 35; ++column) g.set(column, row, planner::CellState::Unknown);
  }
  planner::FrontierParams p = params();
  const double facing = planner::visibilityGain(g, {2.0, 1.4}, 0.0, p);
  const double away = planner::visibilityGain(g, {2.0, 1.4}, M_PI, p);
  CHECK(facing > 1.0);
  CHECK(away == 0.0);
  p.sensor_range = 0.3;  // too short to reach the unknown block 0.5 m away
  CHECK(planner::visibilityGain(g, {2.0, 1.4}, 0.0, p) == 0.0);
}
