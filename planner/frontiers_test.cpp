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
  for (int row = 10; row <= 14; ++row) {
    for (int column = 24; column <= 26; ++column)
      split.set(column, row, planner::CellState::Unknown);  // 0.15 m², worth exploring
  }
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

namespace {

// A free room (columns 2..37, rows 2..27 of the 0.1 m test grid) with unknown cells set.
planner::OccupancyGrid roomWithUnknown(const std::vector<planner::Cell>& unknown) {
  planner::OccupancyGrid g = grid(2, 37, 2, 27);
  for (const planner::Cell& cell : unknown)
    g.set(cell.column, cell.row, planner::CellState::Unknown);
  return g;
}

std::vector<planner::Cell> square(int column, int row, int side) {
  std::vector<planner::Cell> cells;
  for (int r = row; r < row + side; ++r) {
    for (int c = column; c < column + side; ++c) cells.push_back({c, r});
  }
  return cells;
}

}  // namespace

TEST_CASE("unknown pockets smaller than min_unknown_area enclosed by known cells are no frontier") {
  planner::FrontierParams p = params();
  p.min_unknown_area = 0.1;  // 10 cells of 0.1 m
  // A 3 x 3 pocket (0.09 m²) in the free room: not worth exploring.
  const planner::OccupancyGrid small = roomWithUnknown(square(10, 10, 3));
  CHECK(planner::ugvFrontiers(small, {{0.5, 0.5}}, p).empty());
  // 4 x 4 (0.16 m²): a frontier all round it.
  const planner::OccupancyGrid large = roomWithUnknown(square(10, 10, 4));
  const auto frontiers = planner::ugvFrontiers(large, {{0.5, 0.5}}, p);
  REQUIRE(frontiers.size() == 1);
  CHECK(frontiers[0].cells.size() == 16);  // the ring of free cells beside the square
  // With the rule off (0 m²) the small pocket is a frontier again.
  p.min_unknown_area = 0.0;
  CHECK(planner::ugvFrontiers(small, {{0.5, 0.5}}, p).size() == 1);
}

TEST_CASE("a diagonal line of single unknown cells is many regions of one cell, no frontier") {
  // The moiré a distant scan leaves: single unknown cells, each touching the next by a corner
  // only. 8-connected they would be one long line; 4-connected each is 0.01 m².
  std::vector<planner::Cell> holes;
  for (int k = 0; k < 15; ++k) holes.push_back({8 + k, 6 + k});
  planner::FrontierParams p = params();
  const planner::OccupancyGrid g = roomWithUnknown(holes);
  CHECK(planner::ugvFrontiers(g, {{0.5, 0.5}}, p).empty());
  p.min_unknown_area = 0.0;
  CHECK(!planner::ugvFrontiers(g, {{0.5, 0.5}}, p).empty());
}

TEST_CASE("a frontier cell counts the whole region its unknown neighbour belongs to") {
  // A one-cell-wide strip of unknown (each cell alone too small) leads into a large unknown
  // block: the strip's cells border that block's region, so they are frontier cells.
  std::vector<planner::Cell> unknown = square(25, 10, 8);  // 0.64 m²
  for (int c = 10; c < 25; ++c) unknown.push_back({c, 13});
  const planner::OccupancyGrid g = roomWithUnknown(unknown);
  const auto frontiers = planner::ugvFrontiers(g, {{0.5, 0.5}}, params());
  REQUIRE(frontiers.size() == 1);
  bool strip = false;
  for (const planner::Cell& cell : frontiers[0].cells) strip = strip || (cell.column == 12);
  CHECK(strip);
  // Cut off from the block by one free cell, the strip (14 cells, 0.14 m²) is a region of its
  // own, still large enough; cut down to 9 cells (0.09 m²) it is not.
  auto has_column = [](const std::vector<planner::Frontier>& found, int column) {
    for (const planner::Frontier& frontier : found) {
      for (const planner::Cell& cell : frontier.cells) {
        if (cell.column == column) return true;
      }
    }
    return false;
  };
  planner::OccupancyGrid cut = g;
  cut.set(24, 13, planner::CellState::Free);
  CHECK(has_column(planner::ugvFrontiers(cut, {{0.5, 0.5}}, params()), 16));
  for (int c = 10; c < 15; ++c) cut.set(c, 13, planner::CellState::Free);
  const auto after = planner::ugvFrontiers(cut, {{0.5, 0.5}}, params());
  REQUIRE(after.size() == 1);
  for (const planner::Cell& cell : after[0].cells) CHECK(cell.column >= 24);
}

TEST_CASE("closed cells are never frontier cells") {
  const planner::OccupancyGrid g = roomWithUnknown(square(10, 10, 6));
  std::vector<char> closed(static_cast<std::size_t>(g.width()) * g.height(), 0);
  // Close the west half of the ring around the square.
  for (int row = 0; row < g.height(); ++row) {
    for (int column = 0; column <= 12; ++column)
      closed[static_cast<std::size_t>(row) * g.width() + column] = 1;
  }
  const auto open = planner::ugvFrontiers(g, {{0.5, 0.5}}, params());
  const auto some = planner::ugvFrontiers(g, {{0.5, 0.5}}, params(), nullptr, &closed);
  REQUIRE(open.size() == 1);
  REQUIRE(some.size() == 1);
  CHECK(some[0].cells.size() < open[0].cells.size());
  for (const planner::Cell& cell : some[0].cells) CHECK(cell.column > 12);
  std::fill(closed.begin(), closed.end(), 1);
  CHECK(planner::ugvFrontiers(g, {{0.5, 0.5}}, params(), nullptr, &closed).empty());
}

TEST_CASE(
    "a gap narrower than the inflated footprint keeps its frontier: the size is the opening's") {
  // The room (columns 2..20, rows 2..20) and a wall along column 21 with a gap of rows 10..15
  // (0.6 m); unknown beyond it (columns 22..30). With the 0.2 m radius only rows 12..13 of the
  // gap are traversable: the wave reaches 2 of its 6 frontier cells.
  planner::OccupancyGrid g = grid(2, 20, 2, 20);
  for (int row = 10; row <= 15; ++row) g.set(21, row, planner::CellState::Free);
  for (int row = 2; row <= 20; ++row) {
    for (int column = 22; column <= 30; ++column) g.set(column, row, planner::CellState::Unknown);
  }
  planner::FrontierParams p = params();
  p.min_size = 5;  // more than the 2 reached cells, less than the 6 of the opening
  const auto frontiers = planner::ugvFrontiers(g, {{1.0, 1.0}}, p);
  REQUIRE(frontiers.size() == 1);
  auto cells = frontiers[0].cells;
  std::sort(cells.begin(), cells.end(),
            [](const planner::Cell& a, const planner::Cell& b) { return a.row < b.row; });
  CHECK(cells == std::vector<planner::Cell>{{21, 12}, {21, 13}});  // targets only where it gets
  // An opening smaller than min_size is a speck, however it is reached.
  p.min_size = 7;
  CHECK(planner::ugvFrontiers(g, {{1.0, 1.0}}, p).empty());
  // The opening counts only free cells next to a large unknown region: with the unknown beyond
  // the gap cut down to two columns (0.38 m²) it stays; to a pocket of the gap's six cells
  // (0.06 m² < min_unknown_area) closed by free cells, nothing is left.
  p.min_size = 5;
  for (int row = 2; row <= 20; ++row) {
    for (int column = 24; column <= 30; ++column) g.set(column, row, planner::CellState::Occupied);
  }
  CHECK(planner::ugvFrontiers(g, {{1.0, 1.0}}, p).size() == 1);
  for (int row = 2; row <= 20; ++row) {
    const bool gap = row >= 10 && row <= 15;
    g.set(22, row, gap ? planner::CellState::Unknown : planner::CellState::Occupied);
    g.set(23, row, gap ? planner::CellState::Free : planner::CellState::Occupied);
  }
  CHECK(planner::ugvFrontiers(g, {{1.0, 1.0}}, p).empty());  // 0.06 m²
}
