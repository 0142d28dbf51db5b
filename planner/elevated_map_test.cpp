#include "planner/elevated_map.hpp"

#include <catch2/catch.hpp>

#include "sensors/frames.hpp"
#include "sensors/mounts.hpp"

namespace world = ugvmav::world;
namespace sensors = ugvmav::sensors;
namespace planner = ugvmav::planner;

namespace {

const std::string kRoom = R"(name: elevated_room
world:
  size: [8, 6]
  objects:
    - {type: desk, center: [3.0, 2.0], size: [1.6, 0.8], height: 0.75}
    - {type: box, center: [3.0, 4.5], size: [0.6, 0.6], height: 1.9}
    - {type: desk, center: [6.0, 3.0], size: [1.2, 0.7], height: 0.72, legs: true}
robots: [{name: u, type: ugv, pose: [1, 3, 0]}]
)";

struct Mapped {
  world::Scene scene = world::parseScene(kRoom, "room.yaml", ".");
  planner::OccupancyGrid grid = planner::OccupancyGrid::forScene(scene, planner::OccupancyParams{});
  planner::ElevatedMap elevated{grid};
  Mapped() {
    const auto caster = world::makeRayCaster(world::defaultRayCasterBackend(), scene);
    world::Rng rng(1);
    sensors::LrfParams lrf_params;
    lrf_params.noise.enabled = false;
    const sensors::Lrf lrf(lrf_params, rng);
    for (const double yaw : {0.0, M_PI / 2, -M_PI / 2}) {
      const Eigen::Isometry3d X_WS =
          sensors::lrfPose(sensors::planarPose(1.0, 3.0, 0.0, yaw), lrf.params());
      grid.integrateScan(lrf.measure(*caster, X_WS, -1, rng), X_WS);
    }
    sensors::SonarParams sonar_params;
    sonar_params.noise.enabled = false;
    const sensors::Sonar sonar(sonar_params, rng);
    for (const Eigen::Vector2d& at :
         {Eigen::Vector2d(1.0, 3.0), Eigen::Vector2d(1.5, 2.0), Eigen::Vector2d(1.5, 4.0)}) {
      const Eigen::Isometry3d X_WS = sensors::planarPose(at.x(), at.y(), 1.5, 0.0);
      elevated.integrateSonar(grid, sonar.measure(*caster, X_WS, -1, rng), sonar_params, at,
                              planner::ElevatedParams{});
    }
  }
  bool elevatedAt(const Eigen::Vector2d& point) const {
    int column = 0, row = 0;
    return grid.cellOf(point, column, row) && elevated.elevated(column, row);
  }
};

}  // namespace

TEST_CASE("sonar passes over a desk and a table's legs, and hits a full-height cabinet") {
  const Mapped mapped;
  CHECK(mapped.elevated.elevatedCount() > 10);
  // The desk's west face (x = 2.2) and the legs are elevated; the cabinet's faces are not.
  CHECK(mapped.elevatedAt({2.22, 2.0}));
  CHECK(mapped.elevatedAt({5.43, 2.68}));
  CHECK(mapped.elevatedAt({5.43, 3.32}));
  bool cabinet = false;
  for (double x = 2.6; x <= 3.4; x += 0.05) {
    for (double y = 4.1; y <= 4.9; y += 0.05) cabinet = cabinet || mapped.elevatedAt({x, y});
  }
  CHECK_FALSE(cabinet);
  int column = 0, row = 0;
  mapped.grid.cellOf({2.72, 4.22}, column, row);
  CHECK(mapped.grid.state(column, row) == planner::CellState::Occupied);
}

TEST_CASE("passive MAV frontiers lie around the desk and the table, none around the cabinet") {
  const Mapped mapped;
  const planner::FrontierParams frontier_params;
  const auto candidates =
      planner::passiveMavCandidates(mapped.grid, mapped.elevated.region(mapped.grid), {},
                                    planner::ElevatedParams{}, frontier_params);
  REQUIRE(!candidates.empty());
  bool near_desk = false, near_table = false;
  for (const auto& candidate : candidates) {
    CHECK(candidate.gain > 0.0);
    CHECK((candidate.position - Eigen::Vector2d(3.0, 4.5)).norm() > 0.8);  // not the cabinet
    near_desk = near_desk || (candidate.position - Eigen::Vector2d(3.0, 2.0)).norm() < 1.0;
    near_table = near_table || (candidate.position - Eigen::Vector2d(6.0, 3.0)).norm() < 1.0;
  }
  CHECK(near_desk);
  CHECK(near_table);
}
