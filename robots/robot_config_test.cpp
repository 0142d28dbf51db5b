#include "robots/robot_config.hpp"

#include <catch2/catch.hpp>

namespace world = ugvmav::world;
namespace robots = ugvmav::robots;

namespace {

const std::string kHead = R"(name: fleet
world: {size: [10, 8]}
robots:
  fleet:
    - {name: ugv1, type: ugv, pose: [1, 1, 0]}
    - {name: mav1, type: mav, pose: [1, 1.7, 0], partner: ugv1}
)";

robots::FleetParams read(const std::string& settings) {
  return robots::readFleetParams(world::parseScene(kHead + settings, "fleet.yaml", "."));
}

std::vector<std::string> errorsOf(const std::string& settings) {
  try {
    read(settings);
  } catch (const world::SceneError& error) {
    std::vector<std::string> messages;
    for (const auto& diagnostic : error.diagnostics()) messages.push_back(diagnostic.str());
    return messages;
  }
  FAIL("the settings were accepted");
  return {};
}

}  // namespace

TEST_CASE("robot settings set the fleet's parameters, and none keep the defaults") {
  const robots::FleetParams defaults;
  const robots::FleetParams plain = robots::readFleetParams(world::parseScene(
      "name: plain\nworld: {size: [10, 8]}\nrobots: [{name: u, type: ugv, pose: [1, 1, 0]}]\n",
      "plain.yaml", "."));
  CHECK(plain.drift.enabled == defaults.drift.enabled);
  CHECK(plain.ugv.max_speed == defaults.ugv.max_speed);
  const robots::FleetParams params = read(R"(  ugv:
    {max_speed: 0.4, max_turn_rate_deg: 90, yield_distance: 3}
  mav:
    pose_drift: false
    thrust_noise: 0.05
    wind_x: 0.3
    drift: {position_walk: 0.05}
    separation: 1.5
  follower: {lookahead: 0.5}
  wait_limit: 20
)");
  CHECK(params.ugv.max_speed == 0.4);
  CHECK(params.ugv.max_turn_rate == Approx(M_PI / 2));
  CHECK(params.yield_distance == 3.0);
  CHECK_FALSE(params.drift.enabled);
  CHECK(params.mav.thrust_noise == 0.05);
  CHECK(params.mav.wind.x() == 0.3);
  CHECK(params.mav.wind.y() == 0.0);
  CHECK(params.drift.position_walk == 0.05);
  CHECK(params.mav_separation == 1.5);
  CHECK(params.follower.lookahead == 0.5);
  CHECK(params.wait_limit == 20.0);
  CHECK(params.mav.max_speed == defaults.mav.max_speed);
}

TEST_CASE("bad robot settings give FILE:LINE: messages, unknown keys first") {
  const auto errors = errorsOf("  mav: {pose_drift: maybe, thrust_noise: 1}\n  ugvv: {}\n");
  REQUIRE(errors.size() == 3);
  CHECK(errors[0] == "fleet.yaml:8: unknown key 'robots.ugvv' (did you mean 'robots.ugv'?)");
  CHECK(errors[1] == "fleet.yaml:7: robots.mav.thrust_noise: must lie in [0, 1) (1)");
  CHECK(errors[2] == "fleet.yaml:7: robots.mav.pose_drift: must be true or false (maybe)");
}

TEST_CASE("the fleet's validate() checks the ranges of the robot keys") {
  robots::FleetParams params;
  CHECK_NOTHROW(params.ugv.validate());
  params.mav.thrust_noise = 2.0;
  CHECK_THROWS_WITH(params.mav.validate(), "robots.mav.thrust_noise: out of range (2)");
  params = {};
  params.wait_limit = 0.0;
  CHECK_THROWS_WITH(robots::readFleetParams(world::parseScene(kHead, "fleet.yaml", "."), params),
                    Catch::Contains("robots.wait_limit: out of range (0)"));
}
