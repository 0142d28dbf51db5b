#include "planner/occupancy_grid.hpp"

#include <catch2/catch.hpp>
#include <fstream>

#include "sensors/frames.hpp"
#include "sensors/mounts.hpp"
#include "world/ground_truth.hpp"
#include "world/map_image.hpp"

namespace world = ugvmav::world;
namespace sensors = ugvmav::sensors;
namespace planner = ugvmav::planner;

namespace {

const std::string kRoom = R"(name: grid_room
world:
  size: [6, 4]
  walls:
    - [[3.5, 0.0], [3.5, 2.5]]
  objects:
    - {type: desk, center: [1.5, 3.0], size: [1.0, 0.6], height: 0.75}
    - {type: desk, center: [5.0, 3.0], size: [1.2, 0.6], height: 0.72, legs: true}
robots: [{name: u, type: ugv, pose: [2, 1.5, 0]}]
)";

sensors::LrfParams quiet() {
  sensors::LrfParams params;
  params.noise.enabled = false;
  return params;
}

}  // namespace

TEST_CASE("LRF scans make free and occupied cells that agree with the ground truth") {
  const world::Scene scene = world::parseScene(kRoom, "room.yaml", ".");
  const auto caster = world::makeRayCaster(world::defaultRayCasterBackend(), scene);
  planner::OccupancyGrid grid = planner::OccupancyGrid::forScene(scene, planner::OccupancyParams{});
  CHECK(grid.width() == 124);
  CHECK(grid.height() == 84);
  CHECK(grid.count(planner::CellState::Unknown) == 124u * 84u);
  world::Rng rng(1);
  const sensors::Lrf lrf(quiet(), rng);
  for (const auto& [x, y, yaw] :
       {std::tuple{2.0, 1.5, 0.0}, std::tuple{2.0, 1.5, M_PI}, std::tuple{4.5, 3.2, -M_PI / 2},
        std::tuple{5.0, 1.0, M_PI / 2}}) {
    const Eigen::Isometry3d X_WS =
        sensors::lrfPose(sensors::planarPose(x, y, 0.0, yaw), lrf.params());
    grid.integrateScan(lrf.measure(*caster, X_WS, -1, rng), X_WS);
  }
  const std::size_t free = grid.count(planner::CellState::Free),
                    occupied = grid.count(planner::CellState::Occupied);
  CHECK(free > 3000);
  CHECK(occupied > 200);
  // Compare with the ground truth on the same cells.
  world::GroundTruthParams truth_params;
  const world::GroundTruth truth(
      scene, truth_params, grid.origin(),
      grid.origin() + grid.resolution() * Eigen::Vector2d(grid.width(), grid.height()));
  REQUIRE(truth.width() == grid.width());
  std::size_t contradictions = 0;
  for (int row = 0; row < grid.height(); ++row) {
    for (int column = 0; column < grid.width(); ++column) {
      const planner::CellState state = grid.state(column, row);
      if (state == planner::CellState::Free && !truth.freeFloor(column, row)) ++contradictions;
      if (state == planner::CellState::Occupied && truth.freeFloor(column, row)) ++contradictions;
    }
  }
  INFO(contradictions << " of " << free + occupied);
  CHECK(contradictions <= (free + occupied) / 200);
  // The table's legs are occupied, the floor between them free; the solid desk is occupied.
  int column = 0, row = 0;
  REQUIRE(grid.cellOf({5.0, 3.0}, column, row));
  CHECK(grid.state(column, row) == planner::CellState::Free);
  REQUIRE(grid.cellOf({4.42, 2.72}, column, row));
  CHECK(grid.state(column, row) == planner::CellState::Occupied);
  REQUIRE(grid.cellOf({1.5, 2.701}, column, row));
  CHECK(grid.state(column, row) == planner::CellState::Occupied);
}

TEST_CASE("misses free their whole length, robot hits are not mapped, log-odds are clamped") {
  const world::Scene scene = world::parseScene(kRoom, "room.yaml", ".");
  planner::OccupancyGrid grid = planner::OccupancyGrid::forScene(scene, planner::OccupancyParams{});
  sensors::LaserScan scan;
  scan.angle_min = scan.angle_max = 0.0;
  scan.angle_increment = 0.01;
  scan.range_min = 0.05;
  scan.range_max = 2.0;
  scan.ranges = {2.0};  // a miss, 2 m long
  scan.robot_hit = {-1};
  const Eigen::Isometry3d X_WS = sensors::planarPose(0.5, 0.5, 0.3, 0.0);
  for (int i = 0; i < 20; ++i) grid.integrateScan(scan, X_WS);
  int column = 0, row = 0;
  grid.cellOf({2.49, 0.5}, column, row);
  CHECK(grid.state(column, row) == planner::CellState::Free);
  CHECK(grid.logOdds(column, row) == Approx(-2.0));  // clamped
  grid.cellOf({2.6, 0.5}, column, row);
  CHECK(grid.state(column, row) == planner::CellState::Unknown);
  // A return from a robot 1 m ahead: free before it, nothing marked at it.
  scan.ranges = {1.0};
  scan.robot_hit = {3};
  planner::OccupancyGrid fresh =
      planner::OccupancyGrid::forScene(scene, planner::OccupancyParams{});
  fresh.integrateScan(scan, X_WS);
  fresh.integrateScan(scan, X_WS);
  CHECK(fresh.count(planner::CellState::Occupied) == 0);
  fresh.cellOf({1.2, 0.5}, column, row);
  CHECK(fresh.logOdds(column, row) < 0.0);
  fresh.cellOf({1.5, 0.5}, column, row);
  CHECK(fresh.logOdds(column, row) == 0.0f);
}

TEST_CASE("the grid exports as a map_server map that the importer reads back") {
  const world::Scene scene = world::parseScene(kRoom, "room.yaml", ".");
  const auto caster = world::makeRayCaster(world::defaultRayCasterBackend(), scene);
  planner::OccupancyGrid grid = planner::OccupancyGrid::forScene(scene, planner::OccupancyParams{});
  world::Rng rng(1);
  const sensors::Lrf lrf(quiet(), rng);
  const Eigen::Isometry3d X_WS =
      sensors::lrfPose(sensors::planarPose(2.0, 1.5, 0.0, 0.0), lrf.params());
  grid.integrateScan(lrf.measure(*caster, X_WS, -1, rng), X_WS);
  char name[] = "/tmp/ugvmav_grid_test_XXXXXX";
  const std::filesystem::path directory = mkdtemp(name);
  grid.writeMapServer(directory / "map");
  const world::MapImage map = world::loadMapImage(directory / "map.yaml", "map.yaml", 1u << 30);
  REQUIRE(map.width == grid.width());
  REQUIRE(map.height == grid.height());
  CHECK((map.origin - grid.origin()).norm() < 1e-9);
  for (int row = 0; row < grid.height(); ++row) {
    for (int column = 0; column < grid.width(); ++column) {
      const planner::CellState state = grid.state(column, row);
      const world::MapCell expected = state == planner::CellState::Free ? world::MapCell::Free
                                      : state == planner::CellState::Occupied
                                          ? world::MapCell::Occupied
                                          : world::MapCell::Unknown;
      REQUIRE(map.at(column, row) == expected);
    }
  }
  std::filesystem::remove_all(directory);
}

TEST_CASE("occupiedWithin lists the occupied cells' centres within a reach, and only those") {
  const world::Scene scene = world::parseScene(kRoom, "room.yaml", ".");
  planner::OccupancyGrid grid = planner::OccupancyGrid::forScene(scene, planner::OccupancyParams{});
  int column = 0, row = 0;
  REQUIRE(grid.cellOf({2.02, 1.52}, column, row));
  grid.set(column, row, planner::CellState::Occupied);
  grid.set(column + 1, row, planner::CellState::Free);
  REQUIRE(grid.cellOf({3.0, 1.5}, column, row));
  grid.set(column, row, planner::CellState::Occupied);
  REQUIRE(grid.cellOf({0.01, 0.01}, column, row));  // a corner cell: the search clamps at the edge
  grid.set(column, row, planner::CellState::Occupied);
  const double r = grid.resolution();
  const auto centreOf = [&](const Eigen::Vector2d& point) {
    int c = 0, w = 0;
    grid.cellOf(point, c, w);
    return Eigen::Vector2d(grid.origin() + r * Eigen::Vector2d(c + 0.5, w + 0.5));
  };
  const std::vector<Eigen::Vector2d> near = grid.occupiedWithin({2.0, 1.5}, 0.5);
  REQUIRE(near.size() == 1);
  CHECK((near[0] - centreOf({2.02, 1.52})).norm() < 1e-9);
  CHECK(grid.occupiedWithin({2.0, 1.5}, 1.2).size() == 2);
  CHECK(grid.occupiedWithin({-0.5, -0.5}, 1.0).size() == 1);
  CHECK(grid.occupiedWithin({5.0, 1.0}, 0.5).empty());
}

TEST_CASE("each block knows whether it has an occupied cell, through every kind of change") {
  const world::Scene scene = world::parseScene(kRoom, "room.yaml", ".");
  planner::OccupancyGrid grid = planner::OccupancyGrid::forScene(scene, planner::OccupancyParams{});
  const auto caster = world::makeRayCaster(world::defaultRayCasterBackend(), scene);
  world::Rng rng(3);
  const sensors::Lrf lrf(quiet(), rng);
  // The blocks' flags against a count of the cells' states, and each block's box against the
  // cells it holds.
  const auto agrees = [&] {
    const int block = planner::OccupancyGrid::kBlockCells;
    for (int row = 0; row < grid.height(); ++row) {
      for (int column = 0; column < grid.width(); ++column) {
        bool occupied = false;
        const int first_column = column / block * block, first_row = row / block * block;
        for (int r = first_row; r < std::min(first_row + block, grid.height()); ++r) {
          for (int c = first_column; c < std::min(first_column + block, grid.width()); ++c)
            occupied = occupied || grid.state(c, r) == planner::CellState::Occupied;
        }
        if (grid.blockHasOccupied(column, row) != occupied) return false;
        Eigen::Vector2d lower, upper;
        grid.blockBox(column, row, lower, upper);
        int c = 0, r = 0;
        if (!grid.cellOf(0.5 * (lower + upper), c, r) || c / block != column / block ||
            r / block != row / block)
          return false;
        if (!grid.cellOf(upper - Eigen::Vector2d::Constant(1e-6), c, r) ||
            c != std::min(first_column + block, grid.width()) - 1 ||
            r != std::min(first_row + block, grid.height()) - 1)
          return false;
      }
    }
    return true;
  };
  CHECK(agrees());
  for (const auto& [x, y, yaw] :
       {std::tuple{2.0, 1.5, 0.0}, std::tuple{1.0, 1.0, 1.2}, std::tuple{5.0, 1.0, 2.5}}) {
    const Eigen::Isometry3d X_WS =
        sensors::lrfPose(sensors::planarPose(x, y, 0.0, yaw), lrf.params());
    grid.integrateScan(lrf.measure(*caster, X_WS, -1, rng), X_WS);
    CHECK(agrees());
  }
  int column = 0, row = 0;
  REQUIRE(grid.cellOf({2.0, 3.0}, column, row));
  grid.set(column, row, planner::CellState::Occupied);
  CHECK(agrees());
  // An occupied cell freed again: its block is empty once more where nothing else is occupied.
  for (int r = 0; r < grid.height(); ++r) {
    for (int c = 0; c < grid.width(); ++c) {
      if (grid.state(c, r) == planner::CellState::Occupied)
        grid.set(c, r, planner::CellState::Free);
    }
  }
  CHECK(agrees());
  CHECK_FALSE(grid.blockHasOccupied(column, row));
  planner::OccupancyGrid other =
      planner::OccupancyGrid::forScene(scene, planner::OccupancyParams{});
  other.set(column, row, planner::CellState::Occupied);
  grid.mergeFrom(other);
  CHECK(grid.blockHasOccupied(column, row));
  CHECK(agrees());
}
