#include "planner/planner_config.hpp"

#include <catch2/catch.hpp>

namespace world = ugvmav::world;
namespace planner = ugvmav::planner;

TEST_CASE("the planner section sets mapping, planning and IP settings, and round-trips") {
  const std::string text = R"(name: configured
world: {size: [8, 6]}
robots: [{name: u, type: ugv, pose: [1, 3, 0]}]
planner:
  passive_depth_detection: false
  constraints: relaxed
  min_gain: 0.25
  cluster_length: 2.0
  resolution: 0.2
  min_distance_ugv: 1.5
  pose_noise: {enabled: true, position_stddev: 0.03, yaw_stddev_deg: 2}
  ip: {node_limit: 500, time_limit: 0.5}
)";
  const world::Scene scene = world::parseScene(text, "configured.yaml", ".");
  const planner::PlannerConfig config = planner::readPlannerConfig(scene);
  CHECK_FALSE(config.mapping.passive_depth_detection);
  CHECK(config.planning.relaxed);
  CHECK(config.mapping.min_gain == 0.25);
  CHECK(config.mapping.frontiers.cluster_length == 2.0);
  CHECK(config.planning.resolution == 0.2);
  CHECK(config.planning.min_distance_ugv == 1.5);
  CHECK(config.planning.min_distance_mav == planner::PlanningParams{}.min_distance_mav);
  CHECK(config.mapping.pose_noise.enabled);
  CHECK(config.mapping.pose_noise.position_stddev == 0.03);
  CHECK(config.mapping.pose_noise.yaw_stddev == Approx(2.0 * M_PI / 180.0));
  CHECK(config.ip.node_limit == 500);
  CHECK(config.ip.time_limit == 0.5);
  // Written and read back, the scene gives the same settings.
  const world::Scene again = world::parseScene(world::writeScene(scene), "again.yaml", ".");
  CHECK(again.planner == scene.planner);
  CHECK(planner::readPlannerConfig(again).planning.relaxed);
  // No section: the defaults.
  const world::Scene plain = world::parseScene(
      "name: plain\nworld: {size: [8, 6]}\nrobots: [{name: u, type: ugv, pose: [1, 3, 0]}]\n",
      "plain.yaml", ".");
  CHECK(planner::readPlannerConfig(plain).mapping.passive_depth_detection);
  CHECK_FALSE(planner::readPlannerConfig(plain).planning.relaxed);
}

TEST_CASE("a planning resolution that is not a whole number of map cells is refused") {
  const world::Scene scene = world::parseScene(
      "name: odd\nworld: {size: [8, 6]}\nrobots: [{name: u, type: ugv, pose: [1, 3, 0]}]\n"
      "planner: {resolution: 0.12}\n",
      "odd.yaml", ".");
  CHECK_THROWS_WITH(planner::readPlannerConfig(scene),
                    Catch::Contains("odd.yaml:4: planner.resolution: must be a whole multiple"));
}
