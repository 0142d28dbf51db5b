#include "planner/dispatch.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "sensors/sensor_config.hpp"
#include "world/scene.hpp"
#include "world/world.hpp"

namespace world = ugvmav::world;
namespace sensors = ugvmav::sensors;
namespace robots = ugvmav::robots;
namespace planner = ugvmav::planner;

namespace {

constexpr double kResolution = 0.1;  // m

// A planning grid of `width` x `height` cells of 0.1 m from the origin, every cell open.
planner::PlanningGrid openGrid(int width, int height) {
  planner::PlanningGrid grid;
  grid.width = width;
  grid.height = height;
  grid.resolution = kResolution;
  grid.open.assign(static_cast<std::size_t>(width) * height, 1);
  return grid;
}

void closeRow(planner::PlanningGrid& grid, int row) {
  for (int c = 0; c < grid.width; ++c)
    grid.open[static_cast<std::size_t>(row) * grid.width + c] = 0;
}

void closeColumn(planner::PlanningGrid& grid, int column) {
  for (int r = 0; r < grid.height; ++r)
    grid.open[static_cast<std::size_t>(r) * grid.width + column] = 0;
}

// The world centre of cell (column, row).
Eigen::Vector2d centre(int column, int row) {
  return {(column + 0.5) * kResolution, (row + 0.5) * kResolution};
}

// Whether a straight segment's samples (every 1/4 cell) all lie on cells of these rows.
bool staysWithinRows(const std::vector<Eigen::Vector2d>& path, int lowest, int highest) {
  for (std::size_t k = 1; k < path.size(); ++k) {
    const double length = (path[k] - path[k - 1]).norm();
    const int samples = std::max(1, static_cast<int>(std::ceil(length / (kResolution / 4))));
    for (int s = 0; s <= samples; ++s) {
      const Eigen::Vector2d point = path[k - 1] + (path[k] - path[k - 1]) * s / samples;
      const int row = static_cast<int>(std::floor(point.y() / kResolution));
      if (row < lowest || row > highest) return false;
    }
  }
  return true;
}

}  // namespace

TEST_CASE("a path keeps two cells of margin where the corridor allows, else less") {
  // A corridor of five open rows (1-5) between closed rows 0 and 6: two cells of margin leave
  // only the middle row.
  planner::PlanningGrid wide = openGrid(30, 7);
  closeRow(wide, 0);
  closeRow(wide, 6);
  const std::vector<Eigen::Vector2d> middle =
      planner::pathWithMargin(wide, centre(2, 2), centre(27, 4));
  REQUIRE(middle.size() >= 2);
  CHECK((middle.front() - centre(2, 2)).norm() < 1e-9);
  CHECK((middle.back() - centre(27, 4)).norm() < 1e-9);
  // Between its ends it runs along the middle row only (start and goal are off it).
  CHECK(staysWithinRows({middle.begin() + 1, middle.end() - 1}, 3, 3));
  // One open row: no margin is possible, the path runs along it all the same.
  planner::PlanningGrid narrow = openGrid(30, 3);
  closeRow(narrow, 0);
  closeRow(narrow, 2);
  const std::vector<Eigen::Vector2d> tight =
      planner::pathWithMargin(narrow, centre(2, 1), centre(27, 1));
  REQUIRE(!tight.empty());
  CHECK(staysWithinRows(tight, 1, 1));
  CHECK((tight.back() - centre(27, 1)).norm() < 1e-9);
  // A closed column between start and goal: no path.
  closeColumn(wide, 15);
  CHECK(planner::pathWithMargin(wide, centre(2, 3), centre(27, 3)).empty());
}

TEST_CASE("a disc of cells is closed round a point") {
  planner::PlanningGrid grid = openGrid(10, 10);
  // The corner shared by cells (4..5, 4..5): centres 0.05 and 0.15 m away along each axis.
  planner::closeDisc(grid, {0.5, 0.5}, 0.2);
  std::size_t closed = 0;
  for (const char open : grid.open) closed += open == 0;
  CHECK(closed == 12);  // the inner 4 and the 8 at (0.05, 0.15); the (0.15, 0.15) ones stay
  CHECK(grid.open[4 * 10 + 4] == 0);
  CHECK(grid.open[3 * 10 + 4] == 0);
  CHECK(grid.open[3 * 10 + 3] == 1);
  CHECK(grid.open[6 * 10 + 6] == 1);
}

TEST_CASE("a MAV's waypoints drop the start, fly at altitude and follow its estimate's error") {
  const std::vector<Eigen::Vector2d> path = {{0.0, 0.0}, {1.0, 0.0}, {1.0, 2.0}};
  const Eigen::Vector3d offset(0.1, -0.2, 0.3);
  const std::vector<Eigen::Vector3d> flight = planner::flightWaypoints(path, 1.5, offset);
  REQUIRE(flight.size() == 2);
  CHECK((flight[0] - Eigen::Vector3d(1.1, -0.2, 1.5)).norm() < 1e-12);
  CHECK((flight[1] - Eigen::Vector3d(1.1, 1.8, 1.5)).norm() < 1e-12);  // the height is not offset
  CHECK(planner::flightWaypoints({{0.0, 0.0}}, 1.5, offset).empty());
  CHECK(planner::flightWaypoints({}, 1.5, offset).empty());
}

namespace {

const char* kRoom = R"(name: empty_room
seed: 3
world:
  size: [6, 4]
robots:
  - {name: ugv1, type: ugv, pose: [1.0, 1.0, 0]}
  - {name: mav1, type: mav, pose: [1.0, 2.5, 0], partner: ugv1}
)";

// A fleet of one UGV and its MAV in an empty room, and planning grids over the room.
struct Room {
  world::Scene scene = world::parseScene(kRoom, "room.yaml", ".");
  sensors::SensorConfig sensors = sensors::readSensorConfig(scene);
  world::World world{scene};
  robots::Fleet fleet{world, sensors, world::defaultRayCasterBackend()};
  std::vector<planner::Task> tasks = std::vector<planner::Task>(2);
  planner::PlanningSpaces spaces{openGrid(60, 40), openGrid(60, 40)};
  std::vector<int> fleet_of = {0, 1};
  std::vector<planner::AllocationAgent> agents;
  std::vector<std::pair<int, std::string>> failed;
  std::vector<planner::Task::Kind> kind_at_failure;  ///< the failed agent's task then

  Room() {
    planner::AllocationAgent ugv;
    ugv.name = "ugv1";
    ugv.position = {1.0, 1.0};
    planner::AllocationAgent mav;
    mav.name = "mav1";
    mav.role = planner::AgentRole::PassiveMav;
    mav.position = {1.0, 2.5};
    mav.partner = 0;
    agents = {ugv, mav};
  }
  planner::Dispatcher::Failure failure() {
    return [this](int agent, const std::string& reason) {
      failed.emplace_back(agent, reason);
      kind_at_failure.push_back(tasks[static_cast<std::size_t>(agent)].kind);
    };
  }
};

planner::Candidate target(planner::CandidateKind kind, const Eigen::Vector2d& position) {
  planner::Candidate candidate;
  candidate.kind = kind;
  candidate.position = position;
  return candidate;
}

}  // namespace

TEST_CASE("the allocated agents are sent: the UGV drives, the MAV flies, and later joins") {
  Room room;
  const std::vector<planner::Candidate> candidates = {
      target(planner::CandidateKind::Ugv, {4.0, 1.0}),
      target(planner::CandidateKind::PassiveMav, {4.5, 3.0})};
  planner::Allocation allocation;
  allocation.target = {0, 1};
  allocation.helper = {-1, 0};
  planner::Dispatcher dispatch(room.fleet, room.tasks, 1.5, 3.0);
  CHECK(dispatch.toTargets(room.fleet_of, room.agents, allocation, candidates, room.spaces,
                           room.failure()) == 2);
  CHECK(room.failed.empty());
  const planner::Task& drive = room.tasks[0];
  CHECK(drive.kind == planner::Task::Kind::Drive);
  CHECK(drive.target.position == Eigen::Vector2d(4.0, 1.0));
  CHECK(drive.sent == 3.0);
  CHECK(room.fleet.agents()[0]->follower().status() == robots::FollowStatus::Following);
  const planner::Task& fly = room.tasks[1];
  CHECK(fly.kind == planner::Task::Kind::Fly);
  CHECK(fly.goal.z() == 1.5);
  CHECK((fly.goal.head<2>() - Eigen::Vector2d(4.5, 3.0)).norm() < 1e-9);  // no drift yet
  const robots::Agent& mav = *room.fleet.agents()[1];
  CHECK(mav.state().role == robots::MavRole::Active);
  REQUIRE(!mav.state().flight_path.empty());
  CHECK(mav.state().flight_path.back() == fly.goal);
  // The active MAV given no target but the UGV as its helper joins it.
  room.agents[1].role = planner::AgentRole::ActiveMav;
  room.agents[1].partner = -1;
  allocation.target = {-1, -1};
  CHECK(dispatch.joins(room.fleet_of, room.agents, allocation, room.spaces) == 1);
  CHECK(room.tasks[1].kind == planner::Task::Kind::Join);
  CHECK(mav.state().role == robots::MavRole::Passive);
  CHECK(mav.state().partner == 0);
  REQUIRE(!mav.state().flight_path.empty());
  CHECK((mav.state().flight_path.back().head<2>() - Eigen::Vector2d(1.0, 1.0)).norm() < 1e-9);
  CHECK(mav.state().flight_path.back().z() == 1.5);
  // Joining again is refused by the fleet (the UGV has its follower): nothing is sent.
  room.tasks[1].kind = planner::Task::Kind::None;
  CHECK(dispatch.joins(room.fleet_of, room.agents, allocation, room.spaces) == 0);
  CHECK(room.tasks[1].kind == planner::Task::Kind::None);
}

TEST_CASE("a passive MAV that lost its UGV is sent back round the wall between them") {
  Room room;
  // A wall at x = 3 m with a gap at y 3.2-4 m; the UGV at (1, 1), the MAV planning from (5, 1)
  // beyond the wall.
  for (int r = 0; r < 32; ++r) room.spaces.mav.open[static_cast<std::size_t>(r) * 60 + 30] = 0;
  const robots::Agent& mav = *room.fleet.agents()[1];
  planner::Dispatcher dispatch(room.fleet, room.tasks, 1.5, 3.0);
  REQUIRE(mav.state().role == robots::MavRole::Passive);
  CHECK(dispatch.rejoin(1, {5.0, 1.0}, room.spaces.mav));
  CHECK(mav.state().rejoins == 1);
  CHECK(mav.state().role == robots::MavRole::Passive);
  CHECK(mav.state().partner == 0);
  CHECK(room.tasks[1].kind == planner::Task::Kind::None);
  const std::vector<Eigen::Vector3d>& flight = mav.state().flight_path;
  REQUIRE(!flight.empty());
  CHECK((flight.back().head<2>() - Eigen::Vector2d(1.0, 1.0)).norm() < 1e-9);  // the UGV
  bool through_gap = false;
  for (const Eigen::Vector3d& waypoint : flight) {
    CHECK(waypoint.z() == 1.5);
    through_gap = through_gap || waypoint.y() > 3.2;
  }
  CHECK(through_gap);
  // The gap closed: no path, nothing sent.
  closeColumn(room.spaces.mav, 30);
  CHECK(!dispatch.rejoin(1, {5.0, 1.0}, room.spaces.mav));
  CHECK(mav.state().rejoins == 1);
}

TEST_CASE("an allocated agent without a path is failed with its task set") {
  Room room;
  closeColumn(room.spaces.ugv, 30);  // a wall at x = 3 m for the UGV only
  const std::vector<planner::Candidate> candidates = {
      target(planner::CandidateKind::Ugv, {4.0, 1.0})};
  planner::Allocation allocation;
  allocation.target = {0, -1};
  allocation.helper = {-1, -1};
  planner::Dispatcher dispatch(room.fleet, room.tasks, 1.5, 2.0);
  CHECK(dispatch.toTargets(room.fleet_of, room.agents, allocation, candidates, room.spaces,
                           room.failure()) == 0);
  REQUIRE(room.failed.size() == 1);
  CHECK(room.failed.front() == std::make_pair(0, std::string("no path")));
  // The failure sees the task it failed (the loop's cool-down needs its target).
  CHECK(room.kind_at_failure.front() == planner::Task::Kind::Drive);
  CHECK(room.tasks[0].target.position == Eigen::Vector2d(4.0, 1.0));
  CHECK(room.fleet.agents()[0]->follower().status() == robots::FollowStatus::Idle);
  CHECK(room.tasks[1].kind == planner::Task::Kind::None);
}
