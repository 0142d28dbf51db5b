#include "planner/iteration.hpp"

#include <catch2/catch.hpp>

#include "sensors/frames.hpp"
#include "sensors/sensor_config.hpp"
#include "world/scene.hpp"
#include "world/world.hpp"

namespace world = ugvmav::world;
namespace sensors = ugvmav::sensors;
namespace robots = ugvmav::robots;
namespace planner = ugvmav::planner;

namespace {

constexpr double kResolution = 0.1;  // m

Eigen::Vector2d centre(int column, int row) {
  return {(column + 0.5) * kResolution, (row + 0.5) * kResolution};
}

planner::Candidate candidate(planner::CandidateKind kind, double x, double y) {
  planner::Candidate c;
  c.kind = kind;
  c.position = {x, y};
  return c;
}

}  // namespace

TEST_CASE("a planning position moves to the nearest open cell within reach") {
  planner::OccupancyParams params;
  params.resolution = kResolution;
  const planner::OccupancyGrid grid(Eigen::Vector2d::Zero(), 10, 10, params);
  std::vector<char> open(100, 0);
  open[5 * 10 + 5] = 1;
  open[5 * 10 + 8] = 1;
  // From cell (3, 5): cell (5, 5) is 0.2 m away, (8, 5) 0.5 m.
  CHECK((planner::nearestOpen(grid, open, centre(3, 5), 0.25) - centre(5, 5)).norm() < 1e-12);
  CHECK((planner::nearestOpen(grid, open, centre(3, 5), 0.15) - centre(3, 5)).norm() < 1e-12);
  // On an open cell, or off the grid: where it is.
  const Eigen::Vector2d on_open(0.87, 0.52);
  CHECK(planner::nearestOpen(grid, open, on_open, 0.6) == on_open);
  const Eigen::Vector2d outside(-0.5, 0.5);
  CHECK(planner::nearestOpen(grid, open, outside, 0.6) == outside);
}

TEST_CASE("candidates near a cool-down of their kind or a held target of their kind are left out") {
  std::vector<planner::Cooldown> cooldowns = {
      {planner::CandidateKind::Ugv, {1.0, 1.0}, 10.0},
      {planner::CandidateKind::Mav, {5.0, 1.0}, 30.0}};
  planner::dropExpired(cooldowns, 10.0);  // the first ends now
  REQUIRE(cooldowns.size() == 1);
  CHECK(cooldowns.front().until == 30.0);

  std::vector<planner::Task> tasks(4);
  tasks[0].kind = planner::Task::Kind::Drive;
  tasks[0].target = candidate(planner::CandidateKind::Ugv, 2.0, 2.0);
  tasks[1].kind = planner::Task::Kind::Fly;
  tasks[1].target = candidate(planner::CandidateKind::PassiveMav, 8.0, 2.0);
  tasks[2].kind = planner::Task::Kind::Join;  // holds no target
  tasks[2].target = candidate(planner::CandidateKind::Ugv, 9.0, 9.0);
  tasks[3].kind = planner::Task::Kind::Drive;  // not a member below
  tasks[3].target = candidate(planner::CandidateKind::Ugv, 6.0, 6.0);
  const std::vector<planner::Candidate> held = planner::heldTargets(tasks, {0, 1, 2});
  REQUIRE(held.size() == 2);
  CHECK(held[0].position == Eigen::Vector2d(2.0, 2.0));
  CHECK(held[1].position == Eigen::Vector2d(8.0, 2.0));

  const planner::Exclusion exclusion{cooldowns, held, 0.5, 1.0, 1.5};
  planner::FrontierSet frontiers;
  frontiers.ugv = {candidate(planner::CandidateKind::Ugv, 2.5, 2.0),   // 0.5 from a held UGV one
                   candidate(planner::CandidateKind::Ugv, 3.0, 2.0),   // 1.0: not closer than C_G
                   candidate(planner::CandidateKind::Ugv, 8.0, 2.5),   // a MAV target holds there
                   candidate(planner::CandidateKind::Ugv, 5.0, 1.2),   // a MAV cool-down is there
                   candidate(planner::CandidateKind::Ugv, 9.0, 9.0)};  // the join holds nothing
  frontiers.passive_mav = {candidate(planner::CandidateKind::PassiveMav, 8.0, 3.4),  // 1.4 < C_Q
                           candidate(planner::CandidateKind::PassiveMav, 2.0, 2.0)};
  frontiers.mav = {candidate(planner::CandidateKind::Mav, 5.4, 1.0),  // within 0.5 of its cool-down
                   candidate(planner::CandidateKind::Mav, 5.6, 1.0),
                   candidate(planner::CandidateKind::Mav, 8.0, 3.6)};  // 1.6 from the held one
  frontiers.unreachable = 4;
  const planner::FrontierSet offered = planner::withoutExcluded(frontiers, exclusion);
  REQUIRE(offered.ugv.size() == 4);
  CHECK(offered.ugv[0].position.x() == 3.0);
  CHECK(offered.ugv[1].position == Eigen::Vector2d(8.0, 2.5));
  CHECK(offered.ugv[2].position == Eigen::Vector2d(5.0, 1.2));
  CHECK(offered.ugv[3].position == Eigen::Vector2d(9.0, 9.0));
  REQUIRE(offered.passive_mav.size() == 1);
  CHECK(offered.passive_mav[0].position == Eigen::Vector2d(2.0, 2.0));
  REQUIRE(offered.mav.size() == 2);
  CHECK(offered.mav[0].position.x() == 5.6);
  CHECK(offered.mav[1].position.y() == 3.6);
  CHECK(offered.unreachable == 4);
}

namespace {

const char* kRoom = R"(name: empty_room
seed: 3
world:
  size: [6, 4]
robots:
  - {name: ugv1, type: ugv, pose: [1.0, 1.0, 0]}
  - {name: mav1, type: mav, pose: [1.0, 2.5, 0], partner: ugv1}
  - {name: ugv2, type: ugv, pose: [4.0, 1.0, 0]}
)";

struct Room {
  world::Scene scene = world::parseScene(kRoom, "room.yaml", ".");
  sensors::SensorConfig sensors = sensors::readSensorConfig(scene);
  world::World world{scene};
  robots::Fleet fleet{world, sensors, world::defaultRayCasterBackend()};
  std::vector<planner::Task> tasks = std::vector<planner::Task>(3);
};

}  // namespace

TEST_CASE("free agents: no task, and a passive MAV only while its UGV is free") {
  Room room;
  const std::vector<int> everyone = {0, 1, 2};
  CHECK(planner::freeAgents(room.fleet, room.tasks, everyone) == everyone);
  CHECK(planner::freeAgents(room.fleet, room.tasks, {1, 2}) == std::vector<int>{1, 2});
  room.tasks[0].kind = planner::Task::Kind::Drive;  // mav1 follows a busy UGV
  CHECK(planner::freeAgents(room.fleet, room.tasks, everyone) == std::vector<int>{2});
  room.fleet.flyTo(1, {{3.0, 3.0, 1.5}});  // active now: free while it has no task
  CHECK(planner::freeAgents(room.fleet, room.tasks, everyone) == std::vector<int>{1, 2});
  room.tasks[1].kind = planner::Task::Kind::Fly;
  CHECK(planner::freeAgents(room.fleet, room.tasks, everyone) == std::vector<int>{2});
}

TEST_CASE("nothing is left when nothing is reachable, unless an active MAV may be in a pocket") {
  Room room;
  const std::vector<int> everyone = {0, 1, 2};
  planner::FrontierSet frontiers;
  CHECK(planner::nothingLeft(frontiers, room.fleet, everyone));
  frontiers.unreachable = 3;  // the passive MAV rides with its UGV: the map's, not a moment's
  CHECK(planner::nothingLeft(frontiers, room.fleet, everyone));
  room.fleet.flyTo(1, {{3.0, 3.0, 1.5}});  // active: what it reaches follows where it hovers
  CHECK_FALSE(planner::nothingLeft(frontiers, room.fleet, everyone));
  CHECK(planner::nothingLeft(frontiers, room.fleet, {0, 2}));  // a team without it
  frontiers.unreachable = 0;
  CHECK(planner::nothingLeft(frontiers, room.fleet, everyone));
  frontiers.mav.push_back(candidate(planner::CandidateKind::Mav, 3.0, 3.0));
  CHECK_FALSE(planner::nothingLeft(frontiers, room.fleet, everyone));
}

TEST_CASE("a long trip waits while the others' are short, not when it is the only one") {
  // ugv0 stays where it watches m1's target 0 (1 m away); ugv2 drives 1 m to target 2, from
  // where m3's target 1, 35 m from m3, is seen.
  planner::AllocationInstance instance;
  instance.agents = {{"ugv0", planner::AgentRole::Ugv, {0, 0}, -1, std::nullopt},
                     {"m1", planner::AgentRole::ActiveMav, {1, 0}, -1, std::nullopt},
                     {"ugv2", planner::AgentRole::Ugv, {30, 0}, -1, std::nullopt},
                     {"m3", planner::AgentRole::ActiveMav, {0, 1}, -1, std::nullopt}};
  instance.targets = {{true, {2, 0}, 0.4},
                      {true, {35, 0}, 0.2},
                      {false, {31, 0}, 0.01},
                      {false, {0, 3}, 0.01}};
  const double inf = planner::AllocationInstance::kUnreachable;
  instance.distance = {{inf, inf, inf, 3.0},
                       {1.0, 34.0, inf, inf},
                       {inf, inf, 1.0, inf},
                       {2.0, 35.0, inf, inf}};
  instance.agent_distance.assign(4, std::vector<double>(4, inf));
  instance.cf = {{0, 0}};
  instance.ff = {{2, 1}};
  planner::Allocation allocation;
  allocation.target = {-1, 0, 2, 1};
  allocation.helper = {-1, -1, -1, -1};
  REQUIRE(planner::violations(instance, allocation).empty());
  planner::Allocation held = allocation;
  CHECK(planner::holdBackLongTrips(instance, held, 10.0, 3.0) == 1);
  CHECK(held.target == std::vector<int>{-1, 0, 2, -1});
  // Not when its trip is within the ratio of another's (ugv2 drives 31 m) ...
  instance.distance[2][2] = 31.0;
  held = allocation;
  CHECK(planner::holdBackLongTrips(instance, held, 10.0, 3.0) == 0);
  // ... nor within long_trip, nor when nobody else is sent anywhere.
  instance.distance[2][2] = 1.0;
  held = allocation;
  CHECK(planner::holdBackLongTrips(instance, held, 40.0, 3.0) == 0);
  planner::Allocation alone = allocation;
  alone.target = {-1, -1, -1, 1};
  alone.helper = {-1, -1, -1, -1};
  instance.ff.push_back({2, 1});
  instance.cf.push_back({2, 1});  // ugv2 sees m3's target from where it stands
  REQUIRE(planner::violations(instance, alone).empty());
  held = alone;
  CHECK(planner::holdBackLongTrips(instance, held, 10.0, 3.0) == 0);
  // A UGV's long trip waits too, and with it the MAV it was to watch from there: ugv2 drives
  // 31 m while ugv0 drives 3 m and m1 flies 1 m.
  instance.distance[2][2] = 31.0;
  instance.distance[3][1] = 2.0;
  instance.cf = {{2, 0}};  // m1's target is seen by ugv2 where it stands, or ...
  instance.ff = {{2, 1}};  // ... m3's from ugv2's target
  allocation.target = {3, 0, 2, 1};
  REQUIRE(planner::violations(instance, allocation).size() == 1);  // m1 unseen: ugv2 leaves
  allocation.target = {3, -1, 2, 1};
  REQUIRE(planner::violations(instance, allocation).empty());
  held = allocation;
  CHECK(planner::holdBackLongTrips(instance, held, 10.0, 3.0) == 2);
  CHECK(held.target == std::vector<int>{3, -1, -1, -1});
  // A held UGV stays, and where it stands it sees m1's target: m1 keeps it.
  allocation.target = {3, -1, 2, -1};
  planner::Allocation with_m1 = allocation;
  with_m1.target = {3, 0, -1, -1};
  REQUIRE(planner::violations(instance, with_m1).empty());
  held = allocation;
  CHECK(planner::holdBackLongTrips(instance, held, 10.0, 3.0) == 1);
  CHECK(held.target == std::vector<int>{3, -1, -1, -1});
  // A passive MAV's long trip waits with its helper; a join counts as the other's trip.
  instance.distance[2][2] = 1.0;
  instance.distance[3][1] = 35.0;
  instance.cf = {{0, 1}};
  instance.ff.clear();
  instance.agents[3].role = planner::AgentRole::PassiveMav;
  instance.agents[3].partner = 0;
  instance.agent_distance[1][2] = 2.0;
  allocation.target = {-1, -1, -1, 1};
  allocation.helper = {-1, 2, -1, 0};
  REQUIRE(planner::violations(instance, allocation).empty());
  held = allocation;
  CHECK(planner::holdBackLongTrips(instance, held, 10.0, 3.0) == 1);
  CHECK(held.target == std::vector<int>{-1, -1, -1, -1});
  CHECK(held.helper == std::vector<int>{-1, 2, -1, -1});
}

TEST_CASE("the instance's agents: roles, partners as instance indices, planning positions") {
  Room room;
  const std::vector<Eigen::Vector2d> positions = {{1.0, 1.0}, {1.1, 2.4}, {4.0, 1.0}};
  const std::vector<planner::AllocationAgent> agents =
      planner::allocationAgents(room.fleet, {0, 1, 2}, positions);
  REQUIRE(agents.size() == 3);
  CHECK(agents[0].name == "ugv1");
  CHECK(agents[0].role == planner::AgentRole::Ugv);
  CHECK(agents[1].role == planner::AgentRole::PassiveMav);
  CHECK(agents[1].partner == 0);
  CHECK(agents[1].position == Eigen::Vector2d(1.1, 2.4));
  CHECK(agents[2].partner == -1);
  // Without its UGV in the instance a passive MAV's partner is -1 there; the UGVs shift down.
  const std::vector<planner::AllocationAgent> some =
      planner::allocationAgents(room.fleet, {1, 2}, positions);
  REQUIRE(some.size() == 2);
  CHECK(some[0].partner == -1);
  CHECK(some[1].name == "ugv2");
  room.fleet.flyTo(1, {{3.0, 3.0, 1.5}});
  CHECK(planner::allocationAgents(room.fleet, {1}, positions).front().role ==
        planner::AgentRole::ActiveMav);
}

TEST_CASE("MAVs plan from their estimates, UGVs from where they are") {
  Room room;
  planner::TeamMap map(room.scene, planner::MappingParams{}, world::Rng(3));
  const planner::PlanningPositions positions =
      planner::planningPositions(map, room.fleet, {0, 1});
  REQUIRE(positions.of.size() == 3);
  CHECK((positions.of[0] - Eigen::Vector2d(1.0, 1.0)).norm() < 1e-6);
  CHECK(positions.of[2] == Eigen::Vector2d::Zero());  // not in the team
  REQUIRE(positions.ugvs.size() == 1);
  REQUIRE(positions.mavs.size() == 1);
  CHECK(positions.ugvs[0] == positions.of[0]);
  CHECK(positions.mavs[0] == positions.of[1]);
  // Nothing is known yet: no open MAV cell within reach, the MAV stays at its estimate.
  const Eigen::Vector2d estimate =
      planner::estimatedPosition(*room.fleet.agents()[1]).head<2>();
  CHECK(positions.of[1] == estimate);
}

TEST_CASE("a UGV on an inflated cell plans from the nearest traversable cell within two radii") {
  Room room;
  planner::MappingParams params;
  params.pose_noise.enabled = false;
  planner::TeamMap map(room.scene, params, world::Rng(3));
  // A scan from ugv1 (1.0, 1.0): an obstacle 0.15 m east of it, open floor 2 m around otherwise.
  sensors::LaserScan scan;
  scan.angle_min = -M_PI;
  scan.angle_increment = 2.0 * M_PI / 720.0;
  scan.angle_max = scan.angle_min + 719 * scan.angle_increment;
  scan.range_min = 0.05;
  scan.range_max = 8.0;
  for (int k = 0; k < 720; ++k) {
    const double angle = scan.angle_min + k * scan.angle_increment;
    scan.ranges.push_back(std::abs(angle) < 0.05 ? 0.15 : 2.0);
    scan.robot_hit.push_back(-1);
  }
  const Eigen::Isometry3d X_WS = sensors::planarPose(1.0, 1.0, 0.3, 0.0);
  for (int repeat = 0; repeat < 5; ++repeat) map.addScan(scan, X_WS);
  const std::vector<char> open = map.ugvTraversable();
  int column = 0, row = 0;
  REQUIRE(map.grid().cellOf({1.0, 1.0}, column, row));
  REQUIRE(!open[static_cast<std::size_t>(row) * map.grid().width() + column]);  // inflated
  const planner::PlanningPositions positions = planner::planningPositions(map, room.fleet, {0});
  REQUIRE(positions.ugvs.size() == 1);
  const Eigen::Vector2d moved = positions.ugvs[0];
  REQUIRE(map.grid().cellOf(moved, column, row));
  CHECK(open[static_cast<std::size_t>(row) * map.grid().width() + column]);
  CHECK((moved - Eigen::Vector2d(1.0, 1.0)).norm() <=
        planner::kUgvSnapRadii * params.frontiers.robot_radius + 1e-9);
  CHECK(moved.x() < 1.0);  // away from the obstacle
  // From there the frontier wave reaches the open floor: the unknown beyond the scan's reach.
  CHECK(!map.frontiers(positions.ugvs, positions.mavs).ugv.empty());
}

TEST_CASE("a UGV in a small island of traversable cells plans from the large one it came from") {
  // 0.05 m cells, 80 x 60: a large open area (columns 0..79, rows 0..39) and a small island of
  // 10 x 10 cells (0.25 m², columns 30..39, rows 42..51) beyond a strip (rows 40..41) that is
  // free where the UGV came in (columns 30..39: the inflation of a gap's sides closed it behind
  // the UGV) and occupied elsewhere.
  planner::OccupancyParams grid_params;
  grid_params.resolution = 0.05;
  planner::OccupancyGrid grid(Eigen::Vector2d::Zero(), 80, 60, grid_params);
  std::vector<char> open(80 * 60, 0);
  auto build = [&](bool entry_free) {
    for (int row = 0; row < 60; ++row) {
      for (int column = 0; column < 80; ++column) {
        const bool large = row < 40;
        const bool island = row >= 42 && row <= 51 && column >= 30 && column <= 39;
        const bool entry = row >= 40 && row <= 41 && column >= 30 && column <= 39 && entry_free;
        open[static_cast<std::size_t>(row) * 80 + column] = large || island;
        grid.set(
            column, row,
            large || island || entry ? planner::CellState::Free : planner::CellState::Occupied);
      }
    }
  };
  const double radius = 0.25;
  const Eigen::Vector2d in_island = grid.centre(35, 45);
  build(true);
  // In the island, 0.3 m from the large area: it plans from the large area's nearest cell.
  CHECK((planner::ugvPlanningPosition(grid, open, in_island, radius) - grid.centre(35, 39)).norm() <
        1e-9);
  // In the large area it stays where it is.
  const Eigen::Vector2d in_large = grid.centre(10, 10);
  CHECK(planner::ugvPlanningPosition(grid, open, in_large, radius) == in_large);
  // Never through a wall: with the strip occupied all along, the large area is out of its way.
  build(false);
  CHECK(planner::ugvPlanningPosition(grid, open, in_island, radius) == in_island);
  // A large open area beyond the escape radius (rows 0..11, 1.7 m away; rows 12..39 free but
  // inflated): it stays too.
  build(true);
  for (int row = 12; row < 40; ++row)
    for (int column = 0; column < 80; ++column) {
      open[static_cast<std::size_t>(row) * 80 + column] = 0;
    }
  CHECK(planner::ugvPlanningPosition(grid, open, in_island, radius) == in_island);
}
