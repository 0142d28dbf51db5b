#include "planner/exploration.hpp"

#include <catch2/catch.hpp>

namespace world = ugvmav::world;
namespace sensors = ugvmav::sensors;
namespace planner = ugvmav::planner;

namespace {

const char* kRoom = R"(name: small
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
)";

struct Run {
  world::Scene scene;
  planner::PlannerConfig config;
  std::unique_ptr<planner::Exploration> exploration;
  explicit Run(const world::Scene& loaded, double max_sim_time = 600.0) : scene(loaded) {
    config = planner::readPlannerConfig(scene);
    config.exploration.check_allocations = true;
    config.exploration.max_sim_time = max_sim_time;
    exploration = std::make_unique<planner::Exploration>(scene, sensors::readSensorConfig(scene),
                                                         config, ugvmav::robots::FleetParams{},
                                                         world::defaultRayCasterBackend());
  }
};

}  // namespace

TEST_CASE("a room with a desk and a table on legs is explored to completion") {
  Run run(world::parseScene(kRoom, "small.yaml", "."));
  const planner::StopReason reason = run.exploration->run();
  const planner::ExplorationMetrics metrics = run.exploration->metrics();
  INFO("sim time " << metrics.sim_time << " iterations " << metrics.iterations << " F "
                   << metrics.quality.coverage_F << " A " << metrics.quality.coverage_A);
  CHECK(reason == planner::StopReason::Completed);
  CHECK(metrics.completed);
  CHECK(metrics.quality.coverage_F >= 0.99);
  CHECK(metrics.quality.coverage_A >= 0.95);
  CHECK(metrics.violations == 0);  // the checker ran on every IP iteration
  CHECK(metrics.role_transitions > 0);
  REQUIRE(metrics.t90);
  CHECK(*metrics.t90 <= metrics.sim_time);
  CHECK(metrics.distance_total > 0.0);
  CHECK(metrics.overlap_ratio >= 0.0);
  // Every iteration was recorded, with its allocator status.
  REQUIRE(run.exploration->iterations().size() == static_cast<std::size_t>(metrics.iterations));
  for (const planner::IterationRecord& record : run.exploration->iterations()) {
    CHECK(record.violations <= 0);
    CHECK(!record.status.empty());
  }
}

TEST_CASE("the same scene and seed give the same run, step for step") {
  const world::Scene scene = world::parseScene(kRoom, "small.yaml", ".");
  Run first(scene, 40.0), second(scene, 40.0);
  first.exploration->run();
  second.exploration->run();
  const auto& a = first.exploration->trajectories();
  const auto& b = second.exploration->trajectories();
  REQUIRE(a.size() == b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    CHECK(a[i].position == b[i].position);
    CHECK(a[i].estimate == b[i].estimate);
  }
  CHECK(first.exploration->iterations().size() == second.exploration->iterations().size());
  // Another seed gives another run.
  world::Scene reseeded = scene;
  reseeded.seed = 4;
  Run third(reseeded, 40.0);
  third.exploration->run();
  const auto& c = third.exploration->trajectories();
  bool differs = c.size() != a.size();
  for (std::size_t i = 0; i < std::min(a.size(), c.size()) && !differs; ++i)
    differs = a[i].estimate != c[i].estimate;
  CHECK(differs);
}

TEST_CASE("an elevated area no MAV can reach is left over, and the run still completes") {
  Run run(world::loadScene(std::string(UGVMAV_SOURCE_DIR) + "/tests/scenes/alcove.yaml"));
  const planner::StopReason reason = run.exploration->run();
  const planner::ExplorationMetrics metrics = run.exploration->metrics();
  CHECK(reason == planner::StopReason::Completed);
  CHECK(metrics.quality.coverage_F >= 0.99);
  // The open desk is mapped, the alcove's desk (0.48 of the 1.76 m² of A) is not.
  CHECK(metrics.quality.coverage_A > 0.6);
  CHECK(metrics.quality.coverage_A < 0.8);
  std::size_t unreachable = 0;
  for (const planner::LeftoverTarget& target : metrics.leftover) {
    if (target.reason.find("unreachable") == std::string::npos) continue;
    ++unreachable;
    CHECK(target.kind != planner::CandidateKind::Ugv);
    CHECK((target.position - Eigen::Vector2d(6.35, 4.5)).norm() < 1.0);  // at the alcove's desk
  }
  CHECK(unreachable > 0);
}

TEST_CASE("exploration settings are checked") {
  planner::ExplorationParams params;
  CHECK_NOTHROW(params.validate());
  params.max_sim_time = 0.0;
  CHECK_THROWS_AS(params.validate(), std::invalid_argument);
  params = {};
  params.idle_wait = 0.0;
  CHECK_THROWS_AS(params.validate(), std::invalid_argument);
}
