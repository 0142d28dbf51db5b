#include "planner/team_manager.hpp"

#include <catch2/catch.hpp>
#include <memory>

#include "world/scene.hpp"

namespace world = ugvmav::world;
namespace planner = ugvmav::planner;

namespace {

const char* kHall = R"(name: hall
world:
  size: [16, 4]
robots: [{name: u, type: ugv, pose: [1, 2, 0]}]
)";

// Teams of agents 0-5: UGVs 0, 2, 4 with their MAVs 1, 3, 5 (partners as given).
struct Hall {
  world::Scene scene = world::parseScene(kHall, "hall.yaml", ".");
  planner::TeamManager teams{
      std::make_unique<planner::TeamMap>(scene, planner::MappingParams{}, world::Rng(3)),
      {1, 0, 3, 2, 5, 4}};
};

// A graph of three UGVs with these distances, m.
planner::UgvGraph graphOf(double d01, double d02, double d12) {
  planner::UgvGraph graph;
  graph.positions.assign(3, Eigen::Vector2d::Zero());
  graph.distance = {{0.0, d01, d02}, {d01, 0.0, d12}, {d02, d12, 0.0}};
  graph.visible.assign(3, std::vector<char>(3, 0));
  return graph;
}

planner::TeamPartition partitionOf(std::vector<int> team, int teams, std::int64_t cut) {
  planner::TeamPartition partition;
  partition.team = std::move(team);
  partition.teams = teams;
  partition.cut = cut;
  partition.metis_called = true;
  partition.metis_cut = cut;
  return partition;
}

planner::Candidate ugvTarget(double x, double y) {
  planner::Candidate candidate;
  candidate.position = {x, y};
  return candidate;
}

}  // namespace

TEST_CASE("the first team holds every agent and the one map") {
  Hall hall;
  REQUIRE(hall.teams.teams().size() == 1);
  const planner::Team& team = hall.teams.teams().front();
  CHECK(team.id == 0);
  CHECK(team.members == std::vector<int>{0, 1, 2, 3, 4, 5});
  CHECK(hall.teams.teamIds() == std::vector<int>(6, 0));
  CHECK(&hall.teams.teamOf(4) == &team);
  CHECK(&hall.teams.map() == team.map.get());  // one team: its own map, no copy
  CHECK(hall.teams.maps() == std::vector<const planner::TeamMap*>{team.map.get()});
  CHECK(!hall.teams.allDone());
  CHECK(hall.teams.partitionEvents() == 0);
  CHECK(hall.teams.mergeEvents() == 0);
  CHECK(hall.teams.events().empty());
}

TEST_CASE("a split gives each part a new id, a copy of the map, the cool-downs and its D") {
  Hall hall;
  planner::Team& first = hall.teams.teams().front();
  first.cooldowns.push_back({planner::CandidateKind::Ugv, {5.0, 1.0}, 40.0});
  first.next_plan_time = 12.5;
  first.last_iteration_time = 11.0;
  first.someone_freed = false;
  // UGVs 0 and 2 stay together (3 m apart), UGV 4 goes; MAV 5 with it, MAVs 1 and 3 with theirs.
  hall.teams.split(0, {0, 2, 4}, graphOf(3.0, 10.0, 9.0), partitionOf({0, 0, 1}, 2, 17),
                   {0, 0, 0, 0, 1, 1}, 12.5);
  const std::vector<planner::Team>& teams = hall.teams.teams();
  REQUIRE(teams.size() == 2);
  CHECK(teams[0].id == 1);
  CHECK(teams[1].id == 2);
  CHECK(teams[0].members == std::vector<int>{0, 1, 2, 3});
  CHECK(teams[1].members == std::vector<int>{4, 5});
  CHECK(hall.teams.teamIds() == std::vector<int>{1, 1, 1, 1, 2, 2});
  CHECK(&hall.teams.teamOf(5) == &teams[1]);
  CHECK(teams[0].spread == 3.0);  // d_02 of the pair kept together
  CHECK(teams[1].spread == 0.0);
  CHECK(teams[0].map != teams[1].map);
  for (const planner::Team& made : teams) {
    REQUIRE(made.cooldowns.size() == 1);
    CHECK(made.cooldowns.front().until == 40.0);
    CHECK(made.next_plan_time == 12.5);
    CHECK(made.last_iteration_time == 11.0);
    CHECK(made.someone_freed);
    CHECK(!made.done);
  }
  CHECK(hall.teams.partitionEvents() == 1);
  REQUIRE(hall.teams.events().size() == 1);
  const planner::TeamEvent& event = hall.teams.events().front();
  CHECK(event.kind == "split");
  CHECK(event.time == 12.5);
  CHECK(event.teams == std::vector<int>{1, 2});
  CHECK(event.members == std::vector<std::vector<int>>{{0, 1, 2, 3}, {4, 5}});
  CHECK(event.spread == 22.0);  // D of the whole team: 3 + 10 + 9
  CHECK(event.cut == 17);
  CHECK(hall.teams.maps().size() == 2);
  // Two teams: the map is both merged, a map of its own.
  const planner::TeamMap& merged = hall.teams.map();
  CHECK(&merged != teams[0].map.get());
  CHECK(merged.grid().states() == teams[0].map->grid().states());
}

TEST_CASE("a merge keeps the lower id, sorts the agents and keeps shared cool-downs once") {
  Hall hall;
  hall.teams.teams().front().cooldowns.push_back({planner::CandidateKind::Mav, {2.0, 2.0}, 30.0});
  // Three teams: {0, 1}, {2, 3}, {4, 5} with ids 1, 2, 3.
  hall.teams.split(0, {0, 2, 4}, graphOf(9.0, 10.0, 9.0), partitionOf({0, 1, 2}, 3, 30),
                   {0, 0, 1, 1, 2, 2}, 5.0);
  std::vector<planner::Team>& teams = hall.teams.teams();
  REQUIRE(teams.size() == 3);
  teams[2].cooldowns.push_back({planner::CandidateKind::Ugv, {14.0, 1.0}, 50.0});
  teams[2].next_plan_time = 21.0;
  teams[0].next_plan_time = 20.0;
  teams[0].done = true;
  teams[0].someone_freed = false;
  hall.teams.merge(0, 2, 20.0);  // the first and the last
  REQUIRE(teams.size() == 2);
  CHECK(teams[0].id == 1);
  CHECK(teams[0].members == std::vector<int>{0, 1, 4, 5});
  CHECK(teams[1].id == 2);
  CHECK(hall.teams.teamIds() == std::vector<int>{1, 1, 2, 2, 1, 1});
  CHECK(&hall.teams.teamOf(4) == &teams[0]);
  REQUIRE(teams[0].cooldowns.size() == 2);  // the inherited one once, and the other's own
  CHECK(teams[0].cooldowns[1].until == 50.0);
  CHECK(teams[0].next_plan_time == 21.0);
  CHECK(!teams[0].done);
  CHECK(teams[0].someone_freed);
  CHECK(hall.teams.mergeEvents() == 1);
  REQUIRE(hall.teams.events().size() == 2);
  const planner::TeamEvent& event = hall.teams.events().back();
  CHECK(event.kind == "merge");
  CHECK(event.time == 20.0);
  CHECK(event.teams == std::vector<int>{1, 3});
  CHECK(event.members == std::vector<std::vector<int>>{{0, 1, 4, 5}});
  // The two left merge into one.
  hall.teams.merge(0, 1, 30.0);
  REQUIRE(teams.size() == 1);
  CHECK(teams[0].id == 1);
  CHECK(teams[0].members == std::vector<int>{0, 1, 2, 3, 4, 5});
  CHECK(hall.teams.teamIds() == std::vector<int>(6, 1));
  CHECK(hall.teams.events().back().teams == std::vector<int>{1, 2});
}

TEST_CASE("the last candidates of every team are listed together, and done when all are") {
  Hall hall;
  hall.teams.split(0, {0, 2, 4}, graphOf(3.0, 10.0, 9.0), partitionOf({0, 0, 1}, 2, 17),
                   {0, 0, 0, 0, 1, 1}, 1.0);
  std::vector<planner::Team>& teams = hall.teams.teams();
  teams[0].last_frontiers.ugv = {ugvTarget(1.0, 1.0)};
  teams[0].last_frontiers.unreachable = 1;
  teams[1].last_frontiers.ugv = {ugvTarget(15.0, 1.0), ugvTarget(15.0, 3.0)};
  teams[1].last_frontiers.unreachable = 2;
  const planner::FrontierSet all = hall.teams.lastFrontiers();
  REQUIRE(all.ugv.size() == 3);
  CHECK(all.ugv[0].position.x() == 1.0);
  CHECK(all.ugv[2].position.y() == 3.0);
  CHECK(all.unreachable == 3);
  teams[0].done = true;
  CHECK(!hall.teams.allDone());
  teams[1].done = true;
  CHECK(hall.teams.allDone());
}
