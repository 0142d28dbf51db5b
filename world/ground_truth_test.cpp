#include "world/ground_truth.hpp"

#include <catch2/catch.hpp>
#include <cmath>

namespace world = ugvmav::world;

namespace {

// 10 m x 8 m, one inner wall, objects on the 0.05 m grid so their areas are exact at 0.05 m.
const std::string kHandMade = R"(name: hand_made
world:
  size: [10, 8]
  wall_thickness: 0.1
  walls:
    - [[2, 6], [6, 6]]             # 4.1 m x 0.1 m with its half-thickness caps
  objects:
    - {type: desk, center: [3.0, 2.0], size: [1.6, 0.8], height: 0.75}               # A 1.28, not F
    - {type: desk, center: [6.0, 2.0], size: [1.2, 0.6], height: 0.72, legs: true}   # A 0.72, F 0.72 - legs
    - {type: box, center: [8.5, 4.5], size: [0.5, 0.5], height: 1.9}                  # tall: neither
    - {type: box, center: [8.5, 2.5], size: [0.4, 0.4], height: 1.2}                  # low, unmappable
    - {type: box, center: [1.0, 4.5], size: [0.5, 0.5], height: 0.2}                  # below the laser
robots: [{name: u, type: ugv, pose: [5, 4, 0]}]
)";

world::Scene parse(const std::string& text) { return world::parseScene(text, "test.yaml", "."); }

}  // namespace

TEST_CASE("F and A of a hand-made scene equal the analytic values") {
  const world::GroundTruth truth(parse(kHandMade), world::GroundTruthParams{});
  CHECK(truth.width() == 200);
  CHECK(truth.height() == 160);
  const double wall = 4.1 * 0.1;
  const double desk = 1.6 * 0.8, table = 1.2 * 0.6, legs = 4 * 0.05 * 0.05;
  const double tall = 0.25, low = 0.16, below = 0.25;
  CHECK(truth.areaFreeFloor() ==
        Approx(80.0 - wall - desk - legs - tall - low - below).margin(1e-9));
  CHECK(truth.areaElevated() == Approx(desk + table).margin(1e-9));
  CHECK(truth.areaOf(world::Surface::LowObstacle) == Approx(low).margin(1e-9));
  CHECK(truth.areaOf(world::Surface::BelowLaser) == Approx(below).margin(1e-9));
  CHECK(truth.areaOf(world::Surface::TallObstacle) == Approx(wall + tall).margin(1e-9));
  // Under the table the floor is F and the top is A; a leg cell is A but not F.
  const int column = static_cast<int>(6.0 / 0.05), row = static_cast<int>(2.0 / 0.05);
  CHECK(truth.freeFloor(column, row));
  CHECK(truth.elevated(column, row));
  const int leg_column = static_cast<int>(5.41 / 0.05), leg_row = static_cast<int>(1.71 / 0.05);
  CHECK_FALSE(truth.freeFloor(leg_column, leg_row));
  CHECK(truth.elevated(leg_column, leg_row));
}

TEST_CASE("round and rotated objects approach their analytic areas on a fine grid") {
  const world::Scene scene = parse(R"(name: shapes
world:
  size: [6, 6]
  objects:
    - {type: cylinder, center: [2, 2], radius: 0.3, height: 0.9}
    - {type: desk, center: [4, 4], size: [1.6, 0.8], height: 0.75, yaw_deg: 30}
robots: [{name: u, type: ugv, pose: [0.5, 5.5, 0]}]
)");
  world::GroundTruthParams params;
  params.resolution = 0.01;
  const world::GroundTruth truth(scene, params);
  const double expected = M_PI * 0.3 * 0.3 + 1.6 * 0.8;
  CHECK(truth.areaElevated() == Approx(expected).epsilon(0.01));
  CHECK(truth.areaFreeFloor() == Approx(36.0 - expected).epsilon(0.001));
}

TEST_CASE("the ground truth follows the sensor set-up") {
  world::GroundTruthParams params;
  params.flight_altitude = 1.0;
  params.depth_min_range = 0.2;  // tops up to 0.8 m are mapped from above
  const world::GroundTruth truth(parse(kHandMade), params);
  CHECK(truth.areaElevated() == Approx(1.6 * 0.8 + 1.2 * 0.6).margin(1e-9));
  CHECK(truth.areaOf(world::Surface::LowObstacle) == 0.0);
  CHECK(truth.areaOf(world::Surface::TallObstacle) == Approx(0.41 + 0.25 + 0.16).margin(1e-9));
  params.laser_height = 0.76;  // now the desks are below the laser plane
  const world::GroundTruth low_laser(parse(kHandMade), params);
  CHECK(low_laser.areaElevated() == 0.0);
  CHECK(world::classifyTop(0.75, params) == world::Surface::BelowLaser);
}

TEST_CASE("ground-truth parameters are validated") {
  world::GroundTruthParams params;
  params.resolution = 0.0;
  CHECK_THROWS_WITH(params.validate(), Catch::Contains("resolution"));
  params = {};
  params.depth_min_range = 1.3;
  CHECK_THROWS_WITH(params.validate(), Catch::Contains("above the laser plane"));
}
