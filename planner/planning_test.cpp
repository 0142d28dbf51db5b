#include "planner/planning.hpp"

#include <catch2/catch.hpp>

#include "sensors/frames.hpp"
#include "sensors/mounts.hpp"

namespace world = ugvmav::world;
namespace sensors = ugvmav::sensors;
namespace planner = ugvmav::planner;

namespace {

planner::PlanningGrid openGrid(int width, int height) {
  planner::PlanningGrid grid;
  grid.width = width;
  grid.height = height;
  grid.resolution = 0.1;
  grid.open.assign(static_cast<std::size_t>(width) * height, 1);
  return grid;
}

const std::string kRoom = R"(name: planning_room
world:
  size: [8, 6]
  walls:
    - [[5.0, 0.0], [5.0, 4.0]]
  objects:
    - {type: desk, center: [3.0, 2.0], size: [1.6, 0.8], height: 0.75}
robots: [{name: u, type: ugv, pose: [1, 3, 0]}]
)";

// The room mapped by LRF scans from a few places (exact sensors), and sonar round the desk.
struct Mapped {
  world::Scene scene = world::parseScene(kRoom, "room.yaml", ".");
  planner::TeamMap map{scene, planner::MappingParams{}, world::Rng(1)};
  Mapped() {
    const auto caster = world::makeRayCaster(world::defaultRayCasterBackend(), scene);
    world::Rng rng(2);
    sensors::LrfParams lrf_params;
    lrf_params.noise.enabled = false;
    const sensors::Lrf lrf(lrf_params, rng);
    sensors::SonarParams sonar_params;
    sonar_params.noise.enabled = false;
    const sensors::Sonar sonar(sonar_params, rng);
    for (const Eigen::Vector2d& at :
         {Eigen::Vector2d(1.0, 3.0), Eigen::Vector2d(3.0, 0.7), Eigen::Vector2d(3.0, 3.4),
          Eigen::Vector2d(4.4, 2.0), Eigen::Vector2d(6.5, 2.0)}) {
      for (const double yaw : {0.0, M_PI / 2, M_PI, -M_PI / 2}) {
        const Eigen::Isometry3d X_WS =
            sensors::lrfPose(sensors::planarPose(at.x(), at.y(), 0.0, yaw), lrf.params());
        map.addScan(lrf.measure(*caster, X_WS, -1, rng), X_WS);
      }
    }
    // A MAV flies round the desk (a reading every 0.2 m), as it does in a run.
    for (double x = 1.4; x <= 4.6 + 1e-9; x += 0.2) {
      for (const double y : {0.8, 3.2}) {
        map.addSonar(sonar.measure(*caster, sensors::planarPose(x, y, 1.5, 0.0), -1, rng),
                     sonar_params, {x, y});
      }
    }
    for (double y = 1.0; y <= 3.0 + 1e-9; y += 0.2) {
      for (const double x : {1.4, 4.6}) {
        map.addSonar(sonar.measure(*caster, sensors::planarPose(x, y, 1.5, 0.0), -1, rng),
                     sonar_params, {x, y});
      }
    }
  }
};

}  // namespace

TEST_CASE("distance fields give path lengths: straight, diagonal, around a wall, unreachable") {
  planner::PlanningGrid grid = openGrid(100, 100);
  const planner::DistanceField field(grid, {0.55, 0.55});
  CHECK(field.at({8.55, 0.55}) == Approx(8.0).margin(1e-9));
  CHECK(field.at({6.55, 6.55}) == Approx(6.0 * std::sqrt(2.0)).epsilon(0.011));
  CHECK(field.at({0.55, 0.55}) == 0.0);
  CHECK(std::isinf(field.at({20.0, 0.5})));
  // A wall at x = 5 m from y = 0 to 8 m: the path goes round its end.
  for (int row = 0; row < 80; ++row) grid.open[static_cast<std::size_t>(row) * 100 + 50] = 0;
  const planner::DistanceField around(grid, {4.55, 0.55});
  // The octile metric is exact along axes and diagonals and up to 8 % long in between (here
  // the legs are steep: 3 %).
  const double detour = 2.0 * std::hypot(0.5, 7.5);
  CHECK(around.at({5.55, 0.55}) >= detour);
  CHECK(around.at({5.55, 0.55}) == Approx(detour).epsilon(0.04));
  // An enclosed pocket is unreachable.
  for (int k = 0; k < 10; ++k) {
    grid.open[static_cast<std::size_t>(90) * 100 + 80 + k] = 0;
    grid.open[static_cast<std::size_t>(99) * 100 + 80 + k] = 0;
    grid.open[static_cast<std::size_t>(90 + k) * 100 + 80] = 0;
    grid.open[static_cast<std::size_t>(90 + k) * 100 + 89] = 0;
  }
  const planner::DistanceField walled(grid, {0.55, 0.55});
  CHECK(std::isinf(walled.at({8.45, 9.45})));
  // A closed target cell is reached through its best open neighbour.
  CHECK(walled.at({5.05, 0.55}) == Approx(walled.at({4.95, 0.55}) + 0.1));
  // No corner cutting: a cell reachable only diagonally past two closed cells is unreachable.
  planner::PlanningGrid corner = openGrid(2, 2);
  corner.open[1] = corner.open[2] = 0;
  const planner::DistanceField cornered(corner, {0.05, 0.05});
  CHECK(std::isinf(cornered.at({0.15, 0.15})));
  CHECK(cornered.at({0.15, 0.05}) == Approx(0.1));  // closed, next to the start: through it
  // Stopping once the goals are settled gives the same values.
  const planner::DistanceField early(grid, {0.55, 0.55}, {{3.05, 2.05}, {7.55, 1.05}});
  CHECK(early.at({3.05, 2.05}) == walled.at({3.05, 2.05}));
  CHECK(early.at({7.55, 1.05}) == walled.at({7.55, 1.05}));
}

TEST_CASE("paths follow the distance field around a wall and simplify to straight legs") {
  planner::PlanningGrid grid = openGrid(100, 100);
  for (int row = 0; row < 80; ++row) grid.open[static_cast<std::size_t>(row) * 100 + 50] = 0;
  const Eigen::Vector2d start(4.55, 0.55), goal(5.55, 0.55);
  const planner::DistanceField field(grid, start);
  const std::vector<Eigen::Vector2d> path = field.pathTo(goal);
  REQUIRE(path.size() > 2);
  CHECK((path.front() - start).norm() < 1e-9);
  CHECK((path.back() - goal).norm() < 1e-9);
  // Every step is one cell (straight or diagonal) through open cells, and the length of the
  // walk is the field's distance.
  double length = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) {
    const double step = (path[i] - path[i - 1]).norm();
    CHECK(step <= 0.1 * std::sqrt(2.0) + 1e-9);
    length += step;
    int column = 0, row = 0;
    REQUIRE(grid.cellOf(path[i], column, row));
    CHECK(grid.open[static_cast<std::size_t>(row) * 100 + column]);
  }
  CHECK(length == Approx(field.at(goal)).epsilon(0.02));
  // The walk passes the wall's end (y > 8 m).
  double highest = 0.0;
  for (const Eigen::Vector2d& point : path) highest = std::max(highest, point.y());
  CHECK(highest > 8.0);
  const std::vector<Eigen::Vector2d> simple = planner::simplifyPath(grid, path);
  CHECK(simple.size() <= 4);
  CHECK((simple.front() - start).norm() < 1e-9);
  CHECK((simple.back() - goal).norm() < 1e-9);
  // Unreachable: no path.
  grid.open.assign(grid.open.size(), 1);
  for (int column = 0; column < 100; ++column)
    grid.open[static_cast<std::size_t>(50) * 100 + column] = 0;
  const planner::DistanceField blocked(grid, start);
  CHECK(blocked.pathTo({5.0, 9.0}).empty());
  // Erosion closes the cells next to the wall and keeps the rest.
  const planner::PlanningGrid eroded = planner::erode(grid);
  CHECK(!eroded.open[static_cast<std::size_t>(49) * 100 + 10]);
  CHECK(!eroded.open[static_cast<std::size_t>(51) * 100 + 10]);
  CHECK(eroded.open[static_cast<std::size_t>(48) * 100 + 10]);
  CHECK(!eroded.open[0]);  // the border
}

TEST_CASE("visibility follows the tracker's model and the line of sight through the maps") {
  Mapped mapped;
  const planner::VisibilityModel visibility(mapped.map, sensors::MarkerParams{}, 1.5, 0.1, 0.8);
  CHECK(visibility.visible({1.0, 3.0}, {2.2, 3.5}));        // near, in view, over free floor
  CHECK_FALSE(visibility.visible({1.0, 3.0}, {1.0, 3.0}));  // straight above: out of view
  CHECK_FALSE(visibility.visible({1.0, 3.0}, {7.0, 3.0}));  // beyond the range
  CHECK_FALSE(visibility.visible({4.5, 2.0}, {6.0, 2.0}));  // through the wall at x = 5
  CHECK(visibility.visible({3.0, 3.4}, {3.0, 2.0}));        // over the desk's far side
  CHECK(visibility.visible({6.5, 2.0}, {6.5, 3.5}));
}

TEST_CASE("an instance built from the maps has path lengths and visibility pairs") {
  Mapped mapped;
  std::vector<planner::AllocationAgent> agents = {
      {"u", planner::AgentRole::Ugv, {1.0, 3.0}, -1, std::nullopt},
      {"m", planner::AgentRole::ActiveMav, {1.0, 3.6}, 0, std::nullopt},
      {"u2", planner::AgentRole::Ugv, {6.5, 2.0}, -1, std::nullopt}};
  // Candidates: UGV targets north of the desk and in the far corner, MAV targets over the desk
  // and inside the wall (unreachable for a MAV).
  planner::FrontierSet frontiers;
  auto candidate = [](planner::CandidateKind kind, double x, double y) {
    planner::Candidate c;
    c.kind = kind;
    c.position = {x, y};
    c.gain = 1.0;
    return c;
  };
  frontiers.ugv = {candidate(planner::CandidateKind::Ugv, 3.0, 3.2),
                   candidate(planner::CandidateKind::Ugv, 7.5, 0.5)};
  frontiers.passive_mav = {candidate(planner::CandidateKind::PassiveMav, 3.0, 2.0),
                           candidate(planner::CandidateKind::PassiveMav, 5.05, 2.0)};
  const planner::VisibilityModel visibility(mapped.map, sensors::MarkerParams{}, 1.5, 0.1, 0.8);
  planner::PlanningTimes times;
  const planner::AllocationInstance instance = planner::buildInstance(
      mapped.map, agents, frontiers, visibility, planner::PlanningParams{}, &times);
  instance.validate();
  CHECK(instance.targets.size() == frontiers.all().size());
  int reachable = 0;
  for (std::size_t a = 0; a < agents.size(); ++a) {
    for (std::size_t j = 0; j < instance.targets.size(); ++j) {
      const double d = instance.distance[a][j];
      if (!std::isfinite(d)) continue;
      ++reachable;
      CHECK(instance.targets[j].mav == (agents[a].role != planner::AgentRole::Ugv));
      // A path is never shorter than the straight line (less a cell for the grid).
      CHECK(d >= (instance.targets[j].position - agents[a].position).norm() - 0.15);
    }
  }
  CHECK(reachable >= 4);
  CHECK(std::isinf(instance.distance[1][3]));  // inside the wall
  CHECK(std::isinf(instance.distance[0][2]));  // a UGV has no MAV target
  // u2 to the far corner: the octile path, at most 8 % and a cell longer than the line.
  CHECK(instance.distance[2][1] >= std::hypot(1.0, 1.5) - 0.1);
  CHECK(instance.distance[2][1] <= 1.08 * std::hypot(1.0, 1.5) + 0.15);
  CHECK(std::isfinite(instance.agent_distance[1][0]));             // the MAV can reach its UGV
  CHECK(instance.ff == std::vector<std::pair<int, int>>{{0, 2}});  // from north of the desk
  // The agents' fields computed on a pool's threads give the same instance.
  ugvmav::world::ThreadPool pool(3);
  const planner::AllocationInstance pooled =
      planner::buildInstance(mapped.map, agents, frontiers, visibility, planner::PlanningParams{},
                             nullptr, nullptr, &pool);
  CHECK(pooled.distance == instance.distance);
  CHECK(pooled.agent_distance == instance.agent_distance);
  CHECK(pooled.ff == instance.ff);
  CHECK(pooled.cf == instance.cf);
  // CF holds exactly the (UGV, MAV target) pairs the model calls visible.
  for (const int u : {0, 2}) {
    for (const int q : {2, 3}) {
      const bool listed = std::find(instance.cf.begin(), instance.cf.end(),
                                    std::pair<int, int>{u, q}) != instance.cf.end();
      CHECK(listed == visibility.visible(agents[static_cast<std::size_t>(u)].position,
                                         instance.targets[static_cast<std::size_t>(q)].position));
    }
  }
  for (const auto& [g, q] : instance.ff)
    CHECK(visibility.visible(instance.targets[g].position, instance.targets[q].position));
  const planner::Allocation allocation = planner::solveIp(instance);
  CHECK(allocation.status == "optimal");
  CHECK(planner::violations(instance, allocation).empty());
  CHECK(times.distances_ms >= 0.0);
}
