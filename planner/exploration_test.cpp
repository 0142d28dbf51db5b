#include "planner/exploration.hpp"

#include <catch2/catch.hpp>

namespace world = ugvmav::world;
namespace planner = ugvmav::planner;

TEST_CASE("a small room is explored to completion") {
  const world::Scene scene = world::parseScene(R"(name: small
seed: 3
world:
  size: [8, 6]
  walls:
    - [[4.0, 0.0], [4.0, 4.0]]
  objects:
    - {type: desk, center: [2.0, 2.0], size: [1.6, 0.8], height: 0.75}
    - {type: desk, center: [6.0, 4.5], size: [1.2, 0.7], height: 0.72, legs: true}
robots:
  - {name: ugv1, type: ugv, pose: [1.0, 4.5, 0]}
  - {name: mav1, type: mav, pose: [1.0, 5.3, 0], partner: ugv1}
)",
                                               "small.yaml", ".");
  const ugvmav::sensors::SensorConfig sensors = ugvmav::sensors::readSensorConfig(scene);
  planner::PlannerConfig config = planner::readPlannerConfig(scene);
  config.exploration.check_allocations = true;
  config.exploration.max_sim_time = 600.0;
  planner::Exploration exploration(scene, sensors, config, {}, world::defaultRayCasterBackend());
  const planner::StopReason reason = exploration.run();
  for (const auto& r : exploration.iterations())
    WARN(r.index << " t=" << r.sim_time << " cand " << r.ugv_candidates << "/"
                 << r.passive_mav_candidates << "/" << r.mav_candidates << " unreach "
                 << r.unreachable << " agents " << r.agents << " sent " << r.sent << " joins "
                 << r.joins << " " << r.status << " F " << r.coverage_F);
  for (const auto& d : exploration.map().dropped())
    WARN("dropped " << toString(d.kind) << " " << d.position.transpose() << " " << d.reason);
  for (const auto& t : exploration.fleet().transitions())
    WARN("transition " << t.time << " " << t.mav << " -> " << t.partner);
  const planner::ExplorationMetrics metrics = exploration.metrics();
  INFO("sim time " << metrics.sim_time << " iterations " << metrics.iterations << " F "
                   << metrics.quality.coverage_F << " A " << metrics.quality.coverage_A);
  CHECK(reason == planner::StopReason::Completed);
  CHECK(metrics.quality.coverage_F >= 0.99);
  CHECK(metrics.quality.coverage_A >= 0.95);
  CHECK(metrics.violations == 0);
}
