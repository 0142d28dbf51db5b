#include "planner/elevated_map.hpp"

#include <catch2/catch.hpp>
#include <limits>

#include "planner/mapping.hpp"
#include "robots/pose_estimate.hpp"
#include "sensors/frames.hpp"
#include "sensors/mounts.hpp"

namespace world = ugvmav::world;
namespace sensors = ugvmav::sensors;
namespace planner = ugvmav::planner;
namespace robots = ugvmav::robots;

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
      elevated.integrateSonar(grid, sonar.measure(*caster, X_WS, -1, rng), sonar_params, at);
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

namespace {

// A 10 m x 6 m room with an inner wall at x 5 (0.1 m thick, a door in it at y 3.6-4.5) and the
// scene objects `objects` (YAML list items, each a line of its own).
std::string innerWallRoom(const std::string& name, const std::string& objects) {
  return "name: " + name + R"(
world:
  size: [10, 6]
  wall_thickness: 0.1
  walls:
    - [[5.0, 0.0], [5.0, 3.6]]
    - [[5.0, 4.5], [5.0, 6.0]]
  objects:
)" + objects +
         "robots: [{name: u, type: ugv, pose: [2, 3, 0]}]\n";
}

// East of the inner wall, two tables on legs side by side with a 0.5 m gap: mapped by the LRF
// from both sides.
const std::string kWalls = innerWallRoom(
    "wall_room",
    "    - {type: desk, center: [6.8, 1.5], size: [1.2, 0.7], height: 0.72, legs: true}\n"
    "    - {type: desk, center: [8.5, 1.5], size: [1.2, 0.7], height: 0.72, legs: true}\n");

// A desk standing against the inner wall's west face (x 4.15-4.95, the wall 4.95-5.05): the LRF
// sees the wall's east face only, its west half stays unknown behind the desk.
const std::string kDeskAgainstWall = innerWallRoom(
    "desk_wall_room", "    - {type: desk, center: [4.55, 1.6], size: [0.8, 1.6], height: 0.75}\n");

// A desk against the room's south wall (y 0.05-0.85, the wall -0.05-0.05 at the scene's edge):
// the wall's stretch behind the desk is never seen, and beyond it lies the grid's border.
const std::string kDeskAgainstOuterWall = R"(name: desk_outer_wall_room
world:
  size: [10, 6]
  wall_thickness: 0.1
  objects:
    - {type: desk, center: [3.0, 0.45], size: [1.6, 0.8], height: 0.75}
robots: [{name: u, type: ugv, pose: [2, 3, 0]}]
)";

struct WallRoom {
  explicit WallRoom(const std::string& text = kWalls);
  explicit WallRoom(world::Scene loaded);
  world::Scene scene;
  std::unique_ptr<world::RayCaster> caster;
  planner::OccupancyGrid grid;
  planner::ElevatedMap elevated;
  world::Rng rng{5};
  sensors::SonarParams sonar_params;
  double mapping_incidence = -1.0;  ///< rad: > 0, the incidence limit the mapping assumes

  // LRF scans (no noise) from `positions` (m) looking four ways.
  void mapFloor(const std::vector<Eigen::Vector2d>& positions = {
                    {2.5, 1.5}, {2.5, 4.5}, {7.5, 0.5}, {7.5, 3.0}, {7.5, 5.0}, {9.5, 1.5}}) {
    sensors::LrfParams lrf_params;
    lrf_params.noise.enabled = false;
    const sensors::Lrf lrf(lrf_params, rng);
    for (const Eigen::Vector2d& at : positions) {
      for (const double yaw : {0.0, M_PI / 2, M_PI, -M_PI / 2}) {
        const Eigen::Isometry3d X_WS =
            sensors::lrfPose(sensors::planarPose(at.x(), at.y(), 0.0, yaw), lrf.params());
        grid.integrateScan(lrf.measure(*caster, X_WS, -1, rng), X_WS);
      }
    }
  }

  // A MAV flying at 1.5 m along a line from `from` to `to` (a reading every 0.1 m), its
  // estimate off by `offset` (m) with the uncertainty the drift model gives after `flown` m
  // without a fix.
  void fly(const Eigen::Vector2d& from, const Eigen::Vector2d& to, const Eigen::Vector2d& offset,
           double flown, bool noise) {
    sonar_params.noise.enabled = noise;
    const sensors::Sonar sonar(sonar_params, rng);
    robots::MavPoseEstimate estimate(robots::DriftParams{}, Eigen::Isometry3d::Identity(),
                                     world::Rng(9));
    estimate.update(sensors::planarPose(flown, 0.0, 1.5, 0.0));
    const int steps = static_cast<int>(std::ceil((to - from).norm() / 0.1));
    for (int k = 0; k <= steps; ++k) {
      const Eigen::Vector2d at = from + (to - from) * (static_cast<double>(k) / steps);
      for (const double yaw : {0.0, 0.4}) {  // the ring turned too: beams at other angles
        const Eigen::Isometry3d X_WS = sensors::planarPose(at.x(), at.y(), 1.5, yaw);
        sensors::SonarParams mapping = sonar_params;
        if (mapping_incidence > 0) mapping.incidence_limit = mapping_incidence;
        elevated.integrateSonar(grid, sonar.measure(*caster, X_WS, -1, rng), mapping, at + offset,
                                estimate.positionStddev(), estimate.yawStddev());
      }
    }
  }

  world::GroundTruth truth() const {
    return planner::TeamMap::truthFor(scene, grid, world::GroundTruthParams{});
  }

  bool inRegion(const std::vector<char>& region, const Eigen::Vector2d& point) const {
    int column = 0, row = 0;
    return grid.cellOf(point, column, row) &&
           region[static_cast<std::size_t>(row) * grid.width() + column];
  }
};

WallRoom::WallRoom(const std::string& text) : WallRoom(world::parseScene(text, "walls.yaml", ".")) {
  mapFloor();
}

// A loaded scene, nothing mapped yet.
WallRoom::WallRoom(world::Scene loaded)
    : scene(std::move(loaded)),
      caster(world::makeRayCaster(world::defaultRayCasterBackend(), scene)),
      grid(planner::OccupancyGrid::forScene(scene, planner::OccupancyParams{})),
      elevated(grid) {}

// Cells of full-height obstacles (walls) in the elevated region.
int fullHeightCells(const WallRoom& room, const std::vector<char>& region) {
  const world::GroundTruth truth = room.truth();
  int count = 0;
  for (int row = 0; row < room.grid.height(); ++row) {
    for (int column = 0; column < room.grid.width(); ++column) {
      count += region[static_cast<std::size_t>(row) * room.grid.width() + column] &&
               truth.surface(column, row) == world::Surface::TallObstacle;
    }
  }
  return count;
}

}  // namespace

TEST_CASE("a wall never becomes elevated under sonar passes from a drifted MAV") {
  for (const Eigen::Vector2d& offset :
       {Eigen::Vector2d(0.1, 0.0), Eigen::Vector2d(-0.1, 0.0), Eigen::Vector2d(0.07, 0.07),
        Eigen::Vector2d(0.0, 0.1), Eigen::Vector2d(-0.07, -0.07)}) {
    WallRoom room;
    // Short stretches along the inner wall on both sides and along the outer walls (the walls
    // ahead are seen at grazing angles only, never square on), and through the door.
    room.fly({4.4, 0.4}, {4.4, 1.6}, offset, 2.0, true);
    room.fly({5.6, 5.6}, {5.6, 4.9}, offset, 2.0, true);
    room.fly({3.0, 4.05}, {7.0, 4.05}, offset, 2.0, true);
    room.fly({0.5, 0.5}, {1.5, 0.5}, offset, 2.0, true);
    room.fly({6.0, 5.5}, {7.0, 5.5}, offset, 2.0, true);
    INFO("offset " << offset.transpose());
    CHECK(fullHeightCells(room, room.elevated.region(room.grid)) == 0);
  }
}

TEST_CASE("the same flights with a fresh estimate keep the walls out and find the tables") {
  WallRoom room;
  room.fly({5.6, 5.6}, {5.6, 0.4}, Eigen::Vector2d::Zero(), 0.0, false);
  room.fly({6.0, 3.0}, {9.5, 3.0}, Eigen::Vector2d::Zero(), 0.0, false);
  room.fly({9.6, 0.4}, {9.6, 2.8}, Eigen::Vector2d::Zero(), 0.0, false);
  const std::vector<char> region = room.elevated.region(room.grid);
  CHECK(fullHeightCells(room, region) == 0);
  // Both tables' tops, from their legs; not the floor in the gap between them.
  CHECK(room.inRegion(region, {6.8, 1.5}));
  CHECK(room.inRegion(region, {8.5, 1.5}));
  CHECK_FALSE(room.inRegion(region, {7.65, 1.5}));
}

TEST_CASE("a reading from an estimate too uncertain for the grid is held back") {
  WallRoom room;
  const sensors::Sonar sonar(room.sonar_params, room.rng);
  const Eigen::Vector2d at(6.0, 3.0);
  const Eigen::Isometry3d X_WS = sensors::planarPose(at.x(), at.y(), 1.5, 0.0);
  const sensors::SonarReading reading = sonar.measure(*room.caster, X_WS, -1, room.rng);
  const planner::ElevatedParams params;
  room.elevated.integrateSonar(room.grid, reading, room.sonar_params, at,
                               params.max_position_stddev, 0.0);
  double weight = 0.0;
  for (int row = 0; row < room.grid.height(); ++row)
    for (int column = 0; column < room.grid.width(); ++column)
      weight += room.elevated.passWeight(column, row) + room.elevated.hitWeight(column, row);
  CHECK(weight == 0.0);
  room.elevated.integrateSonar(room.grid, reading, room.sonar_params, at,
                               0.5 * params.max_position_stddev, 0.0);
  double half = 0.0, most = 0.0;
  for (int row = 0; row < room.grid.height(); ++row) {
    for (int column = 0; column < room.grid.width(); ++column) {
      half += room.elevated.hitWeight(column, row);
      most = std::max(most, room.elevated.hitWeight(column, row));
    }
  }
  CHECK(half > 0.0);
  CHECK(most == Approx(0.5));  // half the weight, once per beam
}

TEST_CASE("the same flights, grazing rays taken for passes, would mark the walls") {
  // What the test above guards against: a mapping that ignores the sonar's loss of echoes from
  // faces met at a slant (as if its incidence limit were 89 degrees) marks wall cells elevated.
  WallRoom room;
  room.mapping_incidence = 89.0 * M_PI / 180.0;
  planner::ElevatedParams params;
  params.incidence_margin = 0.0;
  room.elevated = planner::ElevatedMap(room.grid, params);
  const Eigen::Vector2d offset(0.1, 0.0);
  room.fly({4.4, 0.4}, {4.4, 1.6}, offset, 0.0, true);
  room.fly({5.6, 5.6}, {5.6, 4.9}, offset, 0.0, true);
  room.fly({3.0, 4.05}, {7.0, 4.05}, offset, 0.0, true);
  room.fly({0.5, 0.5}, {1.5, 0.5}, offset, 0.0, true);
  room.fly({6.0, 5.5}, {7.0, 5.5}, offset, 0.0, true);
  CHECK(fullHeightCells(room, room.elevated.region(room.grid)) > 0);
}

TEST_CASE("a map image's diagonal wall never becomes elevated under sonar passes") {
  // eb_room_with_corner's diagonal walls are staircases of 0.1 m pixel boxes. The sonar loses its
  // echo on the facets it meets at more than its incidence limit, so a beam slanting across one
  // can read the wall 0.3-0.4 m farther than the grid's face (seen in a run: a MAV at
  // (0.37, 8.43) with the ring at 102.85 deg read 3.25 m where the grid's wall lay at 2.8-3.0 m).
  WallRoom room(
      world::loadScene(std::string(UGVMAV_SOURCE_DIR) + "/assets/scenes/eb_room_with_corner.yaml"));
  room.mapFloor({{0.4, 8.4}, {-0.5, 8.0}, {0.5, 7.0}, {-1.5, 6.5}});
  room.sonar_params.noise.enabled = false;
  const sensors::Sonar sonar(room.sonar_params, room.rng);
  const world::GroundTruth truth = room.truth();
  int passed = 0;
  for (double x = 0.3; x <= 0.5 + 1e-9; x += 0.05) {
    for (double y = 8.3; y <= 8.9 + 1e-9; y += 0.1) {
      for (const double yaw_deg : {100.0, 102.85, 105.0}) {
        const Eigen::Isometry3d X_WS = sensors::planarPose(x, y, 1.5, yaw_deg * M_PI / 180.0);
        room.elevated.integrateSonar(room.grid, sonar.measure(*room.caster, X_WS, -1, room.rng),
                                     room.sonar_params, Eigen::Vector2d(x, y));
      }
    }
  }
  for (int row = 0; row < room.grid.height(); ++row) {
    for (int column = 0; column < room.grid.width(); ++column) {
      passed += truth.surface(column, row) == world::Surface::TallObstacle &&
                room.elevated.passWeight(column, row) > 0.0;
    }
  }
  CHECK(passed == 0);
}

TEST_CASE("the unknown half of a wall behind a desk standing against it stays out of the region") {
  WallRoom room(kDeskAgainstWall);
  room.mapFloor({{3.0, 0.4}, {4.5, 0.4}, {4.5, 3.0}});  // the desk's south and north faces
  // Along the desk's free sides and over it, and along the wall's east face (whose echoes make
  // that face a heard, full-height one).
  room.fly({3.6, 0.4}, {3.6, 2.8}, Eigen::Vector2d::Zero(), 0.0, true);
  room.fly({3.9, 2.9}, {4.7, 2.9}, Eigen::Vector2d::Zero(), 0.0, true);
  room.fly({4.3, 0.9}, {4.7, 2.3}, Eigen::Vector2d::Zero(), 0.0, true);
  room.fly({5.6, 0.4}, {5.6, 3.0}, Eigen::Vector2d::Zero(), 0.0, true);
  const std::vector<char> region = room.elevated.region(room.grid);
  // The desk's inside is a pocket (without the wall's unknown half it is closed: with it, the
  // flood met the wall's unmarked face and free floor past the desk's corners, and failed).
  CHECK(room.inRegion(region, {4.55, 1.6}));
  CHECK(fullHeightCells(room, region) == 0);
}

TEST_CASE(
    "a desk against an outer wall is a pocket: the wall's unseen stretch behind it closes it") {
  WallRoom room(kDeskAgainstOuterWall);
  room.mapFloor({{1.5, 0.5}, {4.5, 0.5}, {3.0, 2.0}});
  // Along the desk's free sides and over it, and along the wall on both sides of the desk.
  room.fly({1.7, 0.3}, {1.7, 1.3}, Eigen::Vector2d::Zero(), 0.0, true);
  room.fly({4.3, 0.3}, {4.3, 1.3}, Eigen::Vector2d::Zero(), 0.0, true);
  room.fly({2.2, 1.3}, {3.8, 1.3}, Eigen::Vector2d::Zero(), 0.0, true);
  room.fly({2.6, 0.6}, {3.4, 0.6}, Eigen::Vector2d::Zero(), 0.0, true);
  room.fly({0.4, 0.5}, {1.0, 0.5}, Eigen::Vector2d::Zero(), 0.0, true);
  room.fly({5.0, 0.5}, {6.0, 0.5}, Eigen::Vector2d::Zero(), 0.0, true);
  const std::vector<char> region = room.elevated.region(room.grid);
  CHECK(room.inRegion(region, {3.0, 0.45}));
  CHECK(fullHeightCells(room, region) == 0);
}

namespace {

// A room whose floor a UGV mapped from its middle only: a desk against the outer wall (its
// sides grazed), a table on legs and a cabinet, no MAV flown yet.
const std::string kUnlookedRoom = R"(name: unlooked_room
world:
  size: [8, 6]
  wall_thickness: 0.1
  objects:
    - {type: desk, center: [2.5, 5.55], size: [1.6, 0.8], height: 0.72}
    - {type: desk, center: [5.5, 2.5], size: [1.8, 0.9], height: 0.72, legs: true}
    - {type: box, center: [1.5, 1.0], size: [0.6, 0.5], height: 1.9}
robots: [{name: u, type: ugv, pose: [3, 3, 0]}]
)";

// The candidate nearest `point` and its distance (m); infinity when there is none.
double nearestCandidate(const std::vector<planner::Candidate>& candidates,
                        const Eigen::Vector2d& point) {
  double best = std::numeric_limits<double>::infinity();
  for (const planner::Candidate& candidate : candidates)
    best = std::min(best, (candidate.position - point).norm());
  return best;
}

}  // namespace

TEST_CASE("unknown pockets and suspected tables no MAV has flown near are worth a look") {
  WallRoom room(kUnlookedRoom);
  room.mapFloor({{2.5, 3.0}, {4.0, 2.8}, {0.4, 2.5}, {4.5, 4.4}});
  std::vector<char> suspected;
  const std::vector<char> region = room.elevated.region(room.grid, &suspected);
  const planner::FrontierParams frontier_params;
  std::vector<char> look;
  const auto candidates =
      room.elevated.lookCandidates(room.grid, region, suspected, {}, frontier_params, look);
  // Beside the desk (whose inside the LRF never saw) and at the table's centre.
  CHECK(nearestCandidate(candidates, {2.5, 5.55}) < 1.3);
  CHECK(nearestCandidate(candidates, {5.5, 2.5}) < 0.15);
  // Not along the outer walls, whose far side (outside the building) is unknown too.
  CHECK(nearestCandidate(candidates, {6.5, 5.9}) > 0.8);
  CHECK(nearestCandidate(candidates, {7.9, 4.5}) > 0.8);
  CHECK(nearestCandidate(candidates, {4.0, 0.1}) > 0.8);
  for (const planner::Candidate& candidate : candidates) {
    CHECK(candidate.kind == planner::CandidateKind::PassiveMav);
    CHECK(candidate.gain > 0.0);
  }
  // Seen from above everywhere: nothing left to look at.
  const std::vector<char> seen(look.size(), 1);
  CHECK(room.elevated.lookCandidates(room.grid, region, suspected, seen, frontier_params, look)
            .empty());
  // A MAV that flew past the cabinet heard it full height: no look at it is left.
  room.fly({0.5, 1.9}, {2.5, 1.9}, Eigen::Vector2d::Zero(), 0.0, false);
  const std::vector<char> heard = room.elevated.region(room.grid, &suspected);
  const auto after_cabinet =
      room.elevated.lookCandidates(room.grid, heard, suspected, {}, frontier_params, look);
  CHECK(nearestCandidate(after_cabinet, {1.5, 1.0}) > 0.8);
  CHECK(nearestCandidate(after_cabinet, {2.5, 5.55}) < 1.3);
  // A table whose legs the sonar passed over is in the region, no longer a suspected one.
  room.fly({4.2, 1.6}, {4.2, 3.4}, Eigen::Vector2d::Zero(), 0.0, false);
  room.fly({6.8, 1.6}, {6.8, 3.4}, Eigen::Vector2d::Zero(), 0.0, false);
  const std::vector<char> after = room.elevated.region(room.grid, &suspected);
  CHECK(room.inRegion(after, {5.5, 2.5}));
  CHECK(nearestCandidate(
            room.elevated.lookCandidates(room.grid, after, suspected, {}, frontier_params, look),
            {5.5, 2.5}) > 0.5);
}

TEST_CASE("a desk against an outer wall near the room's corner is a pocket worth a look") {
  // The wall goes on for 0.7 m past the desk, then meets the east wall and the outside.
  WallRoom room(R"(name: corner_desk_room
world:
  size: [4, 6]
  wall_thickness: 0.1
  objects:
    - {type: desk, center: [2.5, 5.55], size: [1.6, 0.8], height: 0.72}
robots: [{name: u, type: ugv, pose: [2, 3, 0]}]
)");
  room.mapFloor({{2.0, 3.0}, {0.4, 2.5}, {3.6, 2.5}, {2.0, 4.4}});
  std::vector<char> look, suspected;
  const std::vector<char> region = room.elevated.region(room.grid, &suspected);
  const auto candidates = room.elevated.lookCandidates(room.grid, region, suspected, {},
                                                       planner::FrontierParams{}, look);
  CHECK(nearestCandidate(candidates, {2.5, 5.55}) < 1.3);
  CHECK(nearestCandidate(candidates, {0.5, 0.5}) > 0.8);
}

TEST_CASE(
    "a group of the region is a low obstacle when found too close from above and without tops") {
  planner::OccupancyParams grid_params;
  grid_params.resolution = 0.1;
  const planner::OccupancyGrid grid(Eigen::Vector2d::Zero(), 20, 10, grid_params);
  planner::AerialMap aerial(grid, planner::AerialParams{});
  // Three 4 x 4 groups: columns 1-4, 8-11 and 15-18, rows 2-5.
  std::vector<char> region(200, 0);
  for (int row = 2; row <= 5; ++row)
    for (const int first : {1, 8, 15})
      for (int column = first; column < first + 4; ++column) region[row * 20 + column] = 1;
  // Group 1: 12 cells too close, no top. Group 2: the same and one top (1 of 16 cells, above
  // 5 %). Group 3: 9 cells too close (below the 10 needed).
  for (int i = 0; i < 12; ++i) {
    aerial.markTooClose(1 + i % 4, 2 + i / 4);
    aerial.markTooClose(8 + i % 4, 2 + i / 4);
    if (i < 9) aerial.markTooClose(15 + i % 4, 2 + i / 4);
  }
  sensors::DepthCloud top;
  top.points = {Eigen::Vector3d(1.05, 0.25, 0.8)};  // over cell (10, 2), identity camera pose
  REQUIRE(aerial.addFrame(top, Eigen::Isometry3d::Identity()) == 1);
  REQUIRE(aerial.hasTop(10, 2));

  planner::ElevatedParams params;
  const std::vector<char> low = planner::lowObstacleCells(grid, region, aerial, params);
  for (int row = 2; row <= 5; ++row) {
    for (int column = 1; column <= 4; ++column) CHECK(low[row * 20 + column]);
    for (int column = 8; column <= 11; ++column) CHECK_FALSE(low[row * 20 + column]);
    for (int column = 15; column <= 18; ++column) CHECK_FALSE(low[row * 20 + column]);
  }
  CHECK(std::count(low.begin(), low.end(), 1) == 16);
  params.low_max_top_fraction = 0.1;  // one top of 16 cells allowed now
  params.low_min_too_close = 9;
  const std::vector<char> looser = planner::lowObstacleCells(grid, region, aerial, params);
  CHECK(std::count(looser.begin(), looser.end(), 1) == 48);
}

TEST_CASE("a cell of A seen without a top is not mapped from above unless it lies at A's edge") {
  planner::OccupancyParams grid_params;
  grid_params.resolution = 0.1;
  const planner::OccupancyGrid grid(Eigen::Vector2d::Zero(), 20, 10, grid_params);
  planner::AerialMap aerial(grid, planner::AerialParams{});
  // A desk of 10 x 6 cells: columns 5-14, rows 2-7. Every cell of the grid was seen.
  std::vector<char> area(200, 0);
  for (int row = 2; row <= 7; ++row)
    for (int column = 5; column <= 14; ++column) area[row * 20 + column] = 1;
  for (int row = 0; row < 10; ++row)
    for (int column = 0; column < 20; ++column) aerial.markSeen(column, row);
  // Tops on all of it but four cells: (9, 4) and (10, 4) inside, (5, 4) on the edge, (6, 3)
  // one cell in; and (12, 5) inside, found too close.
  sensors::DepthCloud tops;
  for (int row = 2; row <= 7; ++row) {
    for (int column = 5; column <= 14; ++column) {
      const bool bare = (row == 4 && (column == 9 || column == 10 || column == 5)) ||
                        (row == 3 && column == 6) || (row == 5 && column == 12);
      if (!bare)
        tops.points.push_back(Eigen::Vector3d(0.1 * column + 0.05, 0.1 * row + 0.05, 0.75));
    }
  }
  REQUIRE(aerial.addFrame(tops, Eigen::Isometry3d::Identity()) == 55);
  aerial.markTooClose(12, 5);

  const std::vector<char> mapped = planner::mappedFromAbove(grid, area, aerial);
  CHECK_FALSE(mapped[4 * 20 + 9]);
  CHECK_FALSE(mapped[4 * 20 + 10]);
  CHECK(mapped[4 * 20 + 5]);   // on A's edge: its top is lost to edge dropouts
  CHECK(mapped[3 * 20 + 6]);   // within kToplessInset of the edge
  CHECK(mapped[5 * 20 + 12]);  // too close: mapped, without a top
  CHECK(std::count(mapped.begin(), mapped.end(), 1) == 198);  // the floor around stays seen
  // The two cells are a hole to visit, and unmapped A.
  CHECK(std::count(mapped.begin(), mapped.end(), 0) == 2);
  const std::vector<char> unmapped = planner::unmappedElevated(area, mapped);
  CHECK(std::count(unmapped.begin(), unmapped.end(), 1) == 2);
  const std::vector<planner::Candidate> holes =
      planner::holeCandidates(grid, area, mapped, planner::ElevatedParams{});
  REQUIRE(holes.size() == 1);
  CHECK(holes[0].hole);
  CHECK(holes[0].position.y() == Approx(0.45));
}

TEST_CASE("a hole from above is a group of unseen region cells that seen region cells enclose") {
  planner::OccupancyParams grid_params;
  grid_params.resolution = 0.05;
  const planner::OccupancyGrid grid(Eigen::Vector2d::Zero(), 40, 20, grid_params);
  // The region: columns 5-30, rows 4-15. Everything seen from above except a 3 x 3 hole
  // (columns 10-12, rows 8-10) and a notch open to the region's edge (columns 20-22, rows 4-6).
  std::vector<char> region(800, 0), seen(800, 1);
  for (int row = 4; row <= 15; ++row)
    for (int column = 5; column <= 30; ++column) region[row * 40 + column] = 1;
  for (int row = 8; row <= 10; ++row)
    for (int column = 10; column <= 12; ++column) seen[row * 40 + column] = 0;
  for (int row = 4; row <= 6; ++row)
    for (int column = 20; column <= 22; ++column) seen[row * 40 + column] = 0;
  const std::vector<planner::Candidate> holes =
      planner::holeCandidates(grid, region, seen, planner::ElevatedParams{});
  REQUIRE(holes.size() == 1);  // the notch is a passive MAV frontier's, not a hole
  CHECK(holes[0].kind == planner::CandidateKind::Mav);
  CHECK(holes[0].hole);
  CHECK((holes[0].position - grid.centre(11, 9)).norm() < 1e-9);
  CHECK(holes[0].gain == Approx(9 * 0.05 * 0.05));  // the hole's 9 cells lie in the footprint
  // Seen all over: no hole.
  const std::vector<char> all_seen(800, 1);
  CHECK(planner::holeCandidates(grid, region, all_seen, planner::ElevatedParams{}).empty());
}

TEST_CASE("the faces around a pocket that joined the region join it too, a wall's do not") {
  // A desk seen by the LRF as a ring of occupied cells two cells thick around an unknown
  // inside (columns 20-51, rows 12-27 of 0.05 m cells), the sonar's marks on the inner ring's
  // south and east sides only: the pocket joins (half of what borders it is marked), the ring as
  // a whole is less than half marked, so only the rule for a pocket's outline brings the rest.
  for (const bool wall : {false, true}) {
    INFO("against a 4 m wall: " << wall);
    planner::OccupancyParams grid_params;
    grid_params.resolution = 0.05;
    planner::OccupancyGrid grid(Eigen::Vector2d::Zero(), 120, 40, grid_params);
    for (int row = 0; row < 40; ++row)
      for (int column = 0; column < 120; ++column) grid.set(column, row, planner::CellState::Free);
    auto ring = [](int column, int row, int thickness) {
      const bool outer = column >= 20 && column <= 51 && row >= 12 && row <= 27;
      const bool inner = column >= 20 + thickness && column <= 51 - thickness &&
                         row >= 12 + thickness && row <= 27 - thickness;
      return outer && !inner;
    };
    for (int row = 12; row <= 27; ++row) {
      for (int column = 20; column <= 51; ++column)
        grid.set(column, row,
                 ring(column, row, 2) ? planner::CellState::Occupied : planner::CellState::Unknown);
    }
    if (wall) {
      for (int column = 10; column <= 100; ++column)
        grid.set(column, 28, planner::CellState::Occupied);
    }
    planner::ElevatedMap elevated(grid);
    // Inner ring (columns 21-50, rows 13-26): its south row and east column.
    for (int column = 21; column <= 50; ++column) elevated.markElevated(column, 13);
    for (int row = 13; row <= 26; ++row) elevated.markElevated(50, row);
    const std::vector<char> region = elevated.region(grid);
    auto in = [&](int column, int row) {
      return region[static_cast<std::size_t>(row) * 120 + column] != 0;
    };
    CHECK(in(35, 20));  // the pocket
    CHECK(in(35, 13));  // a mark
    // The unmarked faces: the outer ring's west and north sides, the inner ring's west side.
    CHECK(in(20, 20) != wall);
    CHECK(in(21, 20) != wall);
    CHECK(in(35, 27) != wall);
    CHECK_FALSE(in(60, 28));  // the wall itself never
  }
}
