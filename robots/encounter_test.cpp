// Scripted encounters the safety layer must end without contact (issue 19): two UGVs head-on in
// a doorway, a UGV overtaking a slower one, two MAVs crossing, a MAV with a drifted estimate
// along a wall, a UGV past a table's legs, a UGV backing off towards a wall's end it no longer sees
// and towards a table leg only its team has mapped.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>

#include "robots/fleet.hpp"

namespace world = ugvmav::world;
namespace robots = ugvmav::robots;
namespace sensors = ugvmav::sensors;

namespace {

struct Encounter {
  explicit Encounter(const std::string& text, const robots::FleetParams& params = {})
      : scene(world::parseScene(text, "encounter.yaml", ".")),
        config(sensors::readSensorConfig(scene)),
        world(scene),
        fleet(world, config, world::defaultRayCasterBackend(), params) {}
  world::Scene scene;
  sensors::SensorConfig config;
  world::World world;
  robots::Fleet fleet;
};

std::string describe(const robots::Fleet& fleet) {
  std::string text;
  for (const robots::CollisionEvent& event : fleet.collisions())
    text += "collision at " + std::to_string(event.time) + " s of " +
            fleet.agents()[static_cast<std::size_t>(event.robot)]->name() + " with " +
            (event.other_robot >= 0 ? "robot " + std::to_string(event.other_robot)
                                    : "solid " + std::to_string(event.solid)) +
            "\n";
  return text;
}

}  // namespace

TEST_CASE("two UGVs meeting head-on in a doorway pass without contact") {
  Encounter encounter(R"(name: doorway
world:
  size: [4, 8]
  walls:
    - [[0.0, 4.0], [1.55, 4.0]]
    - [[2.45, 4.0], [4.0, 4.0]]
robots:
  - {name: a, type: ugv, pose: [2.0, 2.0, 90]}
  - {name: b, type: ugv, pose: [2.0, 6.0, -90]}
)");
  robots::Fleet& fleet = encounter.fleet;
  // Straight through the 0.9 m door, each towards where the other starts, then aside.
  fleet.driveTo(0, {{2.0, 2.0}, {2.0, 5.5}, {1.0, 7.0}});
  fleet.driveTo(1, {{2.0, 6.0}, {2.0, 2.5}, {3.0, 1.0}});
  fleet.run(60.0);
  INFO(describe(fleet));
  CHECK(fleet.collisions().empty());
  // The first (priority) gets through; the second yielded, backed off for it, then went on.
  CHECK(fleet.agents()[0]->follower().status() == robots::FollowStatus::Arrived);
  CHECK(fleet.agents()[1]->follower().status() == robots::FollowStatus::Arrived);
  CHECK(fleet.agents()[1]->state().yields >= 1);
}

TEST_CASE("a UGV catching up with a slower one keeps its distance") {
  Encounter encounter(R"(name: corridor
world: {size: [12, 2]}
robots:
  - {name: slow, type: ugv, pose: [3.0, 1.0, 0]}
  - {name: fast, type: ugv, pose: [1.0, 1.0, 0]}
)");
  robots::Fleet& fleet = encounter.fleet;
  // The one in front stops halfway and stays; the one behind is sent right through it.
  fleet.driveTo(0, {{3.0, 1.0}, {6.0, 1.0}});
  fleet.driveTo(1, {{1.0, 1.0}, {11.0, 1.0}});
  fleet.run(30.0);
  INFO(describe(fleet));
  CHECK(fleet.collisions().empty());
  const double gap = (fleet.agents()[0]->pose().translation() -
                      fleet.agents()[1]->pose().translation())
                         .head<2>()
                         .norm();
  CHECK(gap > 0.5);
  // The blocked one stopped and gave its path up (the planner re-routes it).
  CHECK(fleet.agents()[1]->state().safety_stops >= 1);
  CHECK(fleet.agents()[1]->follower().status() == robots::FollowStatus::Stuck);
}

TEST_CASE("two MAVs whose flights cross do not touch") {
  Encounter encounter(R"(name: crossing
world: {size: [8, 8]}
robots:
  - {name: g1, type: ugv, pose: [0.6, 0.6, 0]}
  - {name: q1, type: mav, pose: [1.0, 4.0, 0], partner: g1}
  - {name: g2, type: ugv, pose: [7.4, 0.6, 0]}
  - {name: q2, type: mav, pose: [4.0, 1.0, 0], partner: g2}
)");
  robots::Fleet& fleet = encounter.fleet;
  fleet.run(4.0);  // take off
  fleet.flyTo(1, {{1.0, 4.0, 1.5}, {7.0, 4.0, 1.5}});
  fleet.flyTo(3, {{4.0, 1.0, 1.5}, {4.0, 7.0, 1.5}});
  fleet.run(25.0);
  INFO(describe(fleet));
  CHECK(fleet.collisions().empty());
  CHECK(fleet.agents()[1]->pose().translation().x() > 6.0);
  CHECK(fleet.agents()[3]->pose().translation().y() > 6.0);
}

TEST_CASE("a MAV with a drifted estimate flying along a wall keeps off it") {
  robots::FleetParams params;
  params.drift.position_walk = 0.06;  // twice the default: it drifts quickly
  Encounter encounter(R"(name: wall
world: {size: [12, 4]}
robots:
  - {name: g, type: ugv, pose: [0.6, 0.6, 0]}
  - {name: q, type: mav, pose: [1.0, 2.0, 0], partner: g}
)",
                      params);
  robots::Fleet& fleet = encounter.fleet;
  fleet.run(4.0);
  // Along the wall at y = 4 (inner face at 3.95), waypoints 0.28 m from it: the hull (0.26 m)
  // would graze it; the path is off by the estimate's error as a planner's would be.
  const robots::Agent& mav = *fleet.agents()[1];
  fleet.flyTo(1, {{1.0, 3.67, 1.5}, {11.0, 3.67, 1.5}, {11.0, 2.0, 1.5}, {1.0, 2.0, 1.5},
                  {1.0, 3.67, 1.5}, {11.0, 3.67, 1.5}});
  double highest = 0.0;  // the largest y the body centre reached
  for (int k = 0; k < 600; ++k) {
    fleet.run(0.1);
    highest = std::max(highest, mav.pose().translation().y());
  }
  INFO(describe(fleet));
  CHECK(mav.estimate().distanceSinceFix() > 10.0);
  CHECK(fleet.collisions().empty());
  // Held off the wall by more than its margin (0.12 m) beyond the hull, less a sonar noise.
  CHECK(highest < 3.95 - 0.26 - 0.08);
  CHECK(mav.state().safety_stops >= 1);
}

TEST_CASE("a UGV sent between a table's legs that leave no room stops short of them") {
  Encounter encounter(R"(name: table
world:
  size: [6, 4]
  objects:
    - {type: desk, center: [3.0, 2.0], size: [1.2, 0.55], height: 0.72, legs: true}
robots:
  - {name: g, type: ugv, pose: [1.0, 2.0, 0]}
)");
  robots::Fleet& fleet = encounter.fleet;
  // Under the table lengthwise: its legs stand 0.5 m apart across it, the body is 0.5 m wide.
  fleet.driveTo(0, {{1.0, 2.0}, {5.0, 2.0}});
  fleet.run(20.0);
  INFO(describe(fleet));
  CHECK(fleet.collisions().empty());
  CHECK(fleet.agents()[0]->state().safety_stops >= 1);
  CHECK(fleet.agents()[0]->pose().translation().x() < 3.0 - 0.6 + 0.05);
}

TEST_CASE("a UGV passing beside a table's leg with room to spare goes on") {
  Encounter encounter(R"(name: table
world:
  size: [6, 4]
  objects:
    - {type: desk, center: [3.0, 2.6], size: [1.2, 0.7], height: 0.72, legs: true}
robots:
  - {name: g, type: ugv, pose: [1.0, 1.6, 0]}
)");
  robots::Fleet& fleet = encounter.fleet;
  // Along the table's side: the legs' line is at y = 2.25, the body's edge at 1.85.
  fleet.driveTo(0, {{1.0, 1.6}, {5.0, 1.6}});
  fleet.run(20.0);
  INFO(describe(fleet));
  CHECK(fleet.collisions().empty());
  CHECK(fleet.agents()[0]->follower().status() == robots::FollowStatus::Arrived);
}

TEST_CASE("a UGV backing off to make room does not reverse into a wall's end it saw earlier") {
  Encounter encounter(R"(name: wall_end
world:
  size: [5, 4]
  walls:
    - [[1.0, 1.6], [1.0, 4.0]]
robots:
  - {name: a, type: ugv, pose: [4.4, 1.5, 180]}
  - {name: b, type: ugv, pose: [0.9, 0.6, 56]}
)");
  robots::Fleet& fleet = encounter.fleet;
  // b drives past the wall's end (ahead of it on the way) and stops with the end behind it.
  fleet.driveTo(1, {{0.9, 0.6}, {1.5, 1.5}});
  fleet.run(8.0);
  REQUIRE(fleet.agents()[1]->follower().status() == robots::FollowStatus::Arrived);
  // Then b turns east, its LRF away from the wall, and a (first in priority) comes head-on: b
  // yields and backs away west, towards the wall's end 0.5 m behind it, seconds after its LRF
  // last saw it.
  fleet.driveTo(1, {{1.5, 1.5}, {3.5, 1.5}});
  fleet.driveTo(0, {{4.4, 1.5}, {0.6, 1.5}});
  fleet.run(20.0);
  INFO(describe(fleet));
  CHECK(fleet.collisions().empty());
  CHECK(fleet.agents()[1]->state().yields >= 1);
}

TEST_CASE("a UGV backing off to make room keeps clear of a table leg only its team has mapped") {
  // b faces east with a table leg 0.55 m behind it, outside its 180-degree LRF: it never saw it
  // (it drove there in reverse), but a team mate mapped it.
  const std::string scene = R"(name: leg_behind
world:
  size: [6, 3]
  objects:
    - {type: cylinder, center: [1.75, 1.5], radius: 0.025, height: 0.72}
robots:
  - {name: a, type: ugv, pose: [3.9, 1.5, 180]}
  - {name: b, type: ugv, pose: [2.3, 1.5, 0]}
)";
  const auto meet = [](robots::Fleet& fleet) {
    // b sets off east, a (first in priority) comes head-on: b yields and backs away west.
    fleet.driveTo(1, {{2.3, 1.5}, {5.0, 1.5}});
    fleet.driveTo(0, {{3.9, 1.5}, {1.0, 1.5}});
    fleet.run(15.0);
  };
  SECTION("with the team's map it stops short of the leg") {
    Encounter encounter(scene);
    robots::Fleet& fleet = encounter.fleet;
    int calls = 0;
    fleet.setMappedObstacles([&](int agent, const Eigen::Vector2d& centre, double reach) {
      if (agent == 1) ++calls;
      std::vector<robots::Obstacle> mapped;
      const Eigen::Vector2d leg(1.75, 1.5);
      if ((leg - centre).norm() <= reach) mapped.push_back({leg, 0.025});
      return mapped;
    });
    meet(fleet);
    INFO(describe(fleet));
    CHECK(fleet.collisions().empty());
    CHECK(fleet.agents()[1]->state().yields >= 1);
    CHECK(calls > 0);
  }
  SECTION("without it, the same encounter ends with b reversing into the leg") {
    // The control: shows the scene does put the leg in b's way (the test above can fail).
    Encounter encounter(scene);
    meet(encounter.fleet);
    const auto& events = encounter.fleet.collisions();
    CHECK(std::any_of(events.begin(), events.end(), [](const robots::CollisionEvent& event) {
      return event.robot == 1 && event.other_robot < 0;
    }));
  }
}

TEST_CASE("a MAV keeps clear of a post in its sonar ring's blind sector that its team has mapped") {
  // The post stays 22.5 degrees off the MAV's heading as it flies at it: between two beams of
  // its ring (30 degrees wide every 45), never heard.
  const std::string scene = R"(name: post
world:
  size: [6, 4]
  objects:
    - {type: cylinder, center: [3.5, 2.0], radius: 0.03, height: 2.4}
robots:
  - {name: g, type: ugv, pose: [0.5, 0.5, 0]}
  - {name: q, type: mav, pose: [1.0, 2.0, -22.5], partner: g}
)";
  robots::FleetParams params;
  params.drift.enabled = false;
  auto fly = [&](bool mapped) {
    Encounter encounter(scene, params);
    robots::Fleet& fleet = encounter.fleet;
    if (mapped) {
      // As a team map has it: the post's cells (every 5 cm within its disc and round it).
      fleet.setMappedObstacles([](int, const Eigen::Vector2d& centre, double reach) {
        std::vector<robots::Obstacle> cells;
        for (const Eigen::Vector2d& cell :
             {Eigen::Vector2d(3.475, 1.975), Eigen::Vector2d(3.525, 1.975),
              Eigen::Vector2d(3.475, 2.025), Eigen::Vector2d(3.525, 2.025)}) {
          if ((cell - centre).norm() <= reach) cells.push_back({cell, 0.0});
        }
        return cells;
      });
    }
    fleet.flyTo(1, {{1.0, 2.0, 1.5}, {5.5, 2.0, 1.5}});
    const robots::Agent& mav = *fleet.agents()[1];
    double closest = 1e9;  // m, from the body's centre to the post's axis
    for (int k = 0; k < 300; ++k) {
      fleet.run(0.1);
      closest = std::min(closest,
                         (mav.pose().translation().head<2>() - Eigen::Vector2d(3.5, 2.0)).norm());
    }
    INFO(describe(fleet));
    return std::make_pair(fleet.collisions().size(), closest);
  };
  const auto [without_contacts, without_closest] = fly(false);
  CHECK(without_contacts >= 1);  // its sonar alone never hears the post: it flies into it
  const auto [contacts, closest] = fly(true);
  CHECK(contacts == 0);
  // Its hull (0.26 m) and margin (0.12 m) off the post (0.03 m), less a little braking.
  CHECK(closest > 0.26 + 0.03 + 0.08);
  CHECK(without_closest < closest);
}
