#include "planner/run_recorder.hpp"

#include <catch2/catch.hpp>
#include <memory>

#include "sensors/frames.hpp"
#include "sensors/lrf.hpp"
#include "sensors/mounts.hpp"
#include "world/ray_caster.hpp"
#include "world/scene.hpp"

namespace world = ugvmav::world;
namespace sensors = ugvmav::sensors;
namespace planner = ugvmav::planner;

namespace {

// A recorder over `cells` cells, all F, none A.
planner::RunRecorder allFree(std::size_t cells, std::size_t agents) {
  return planner::RunRecorder(std::vector<char>(cells, 1), std::vector<char>(cells, 0), agents);
}

planner::TrajectorySample sampleAt(double time, const Eigen::Vector3d& position,
                                   const Eigen::Vector3d& estimate) {
  planner::TrajectorySample sample;
  sample.time = time;
  sample.agent = 0;
  sample.position = position;
  sample.estimate = estimate;
  return sample;
}

}  // namespace

TEST_CASE("t90 and t99 are the first coverage samples at or over 90% and 99% of F") {
  planner::RunRecorder recorder = allFree(4, 1);
  CHECK(!recorder.t90());
  CHECK(!recorder.t99());
  recorder.recordCoverage(1.0, 0.5, 1.0);
  recorder.recordCoverage(2.0, 0.899, 2.0);
  CHECK(!recorder.t90());
  recorder.recordCoverage(3.0, 0.90, 3.0);  // exactly 0.90 counts
  recorder.recordCoverage(4.0, 0.95, 4.0);
  REQUIRE(recorder.t90());
  CHECK(*recorder.t90() == 3.0);
  CHECK(*recorder.distancePerAgentAt90() == 3.0);
  CHECK(!recorder.t99());
  CHECK(!recorder.distancePerAgentAt99());
  recorder.recordCoverage(5.0, 0.995, 5.5);
  recorder.recordCoverage(6.0, 1.0, 6.5);
  REQUIRE(recorder.t99());
  CHECK(*recorder.t99() == 5.0);
  CHECK(*recorder.distancePerAgentAt99() == 5.5);
  CHECK(*recorder.t90() == 3.0);  // kept
}

TEST_CASE("a jump over 99% of F sets t90 and t99 at once, and a later fall changes neither") {
  planner::RunRecorder recorder = allFree(4, 1);
  recorder.recordCoverage(2.0, 0.3, 0.5);
  recorder.recordCoverage(7.0, 0.999, 4.25);
  recorder.recordCoverage(8.0, 0.2, 5.0);
  recorder.recordCoverage(9.0, 1.0, 6.0);
  REQUIRE(recorder.t90());
  REQUIRE(recorder.t99());
  CHECK(*recorder.t90() == 7.0);
  CHECK(*recorder.t99() == 7.0);
  CHECK(*recorder.distancePerAgentAt90() == 4.25);
  CHECK(*recorder.distancePerAgentAt99() == 4.25);
}

TEST_CASE("the MAVs' pose error is averaged over their samples only") {
  planner::RunRecorder recorder = allFree(4, 2);
  CHECK(recorder.poseErrorMean() == 0.0);
  CHECK(recorder.poseErrorMax() == 0.0);
  // A UGV sample's estimate is its position; a wrong one would not count anyway.
  recorder.addSample(sampleAt(0.0, {1, 1, 0}, {9, 9, 0}), false);
  recorder.addSample(sampleAt(0.0, {0, 0, 1}, {3, 4, 1}), true);  // 5 m off
  recorder.addSample(sampleAt(0.1, {0, 0, 1}, {0, 1, 1}), true);  // 1 m off
  CHECK(recorder.trajectories().size() == 3);
  CHECK(recorder.poseErrorMean() == Approx(3.0));
  CHECK(recorder.poseErrorMax() == Approx(5.0));
  CHECK(recorder.trajectories()[1].estimate == Eigen::Vector3d(3, 4, 1));
}

TEST_CASE("overlap is the agents' observed cells over their union, minus one") {
  planner::RunRecorder recorder = allFree(4, 2);
  CHECK(recorder.overlapRatio() == 0.0);  // nothing observed
  recorder.observed(0)[0] = 1;
  recorder.observed(0)[1] = 1;
  CHECK(recorder.overlapRatio() == 0.0);  // one agent: no overlap
  recorder.observed(1)[1] = 1;
  recorder.observed(1)[2] = 1;
  CHECK(recorder.overlapRatio() == Approx(4.0 / 3.0 - 1.0));
  const planner::RunRecorder& view = recorder;
  CHECK(view.observed(1)[2] == 1);
  CHECK(view.observed(1)[3] == 0);
  CHECK_THROWS(view.observed(2));
}

TEST_CASE("IP fallbacks and violations are counted over the allocations") {
  planner::RunRecorder recorder = allFree(1, 1);
  recorder.countAllocation("optimal", -1);
  recorder.countAllocation("fallback", 0);
  recorder.countAllocation("infeasible", 2);
  recorder.countAllocation("greedy", -1);
  recorder.countAllocation("empty", -1);
  CHECK(recorder.ipFallbacks() == 2);
  CHECK(recorder.violations() == 2);
  CHECK_THROWS_AS(planner::RunRecorder(std::vector<char>(3, 1), std::vector<char>(2, 0), 1),
                  std::invalid_argument);
}

namespace {

const char* kRoom = R"(name: room
world:
  size: [6, 4]
  objects:
    - {type: box, center: [3.0, 2.0], size: [0.6, 0.6], height: 1.0}
robots: [{name: u, type: ugv, pose: [1, 2, 0]}]
)";

}  // namespace

TEST_CASE("coverage over several team maps counts a cell any of them knows") {
  const world::Scene scene = world::parseScene(kRoom, "room.yaml", ".");
  const std::unique_ptr<world::RayCaster> caster =
      world::makeRayCaster(world::defaultRayCasterBackend(), scene);
  planner::TeamMap unseen(scene, planner::MappingParams{}, world::Rng(3));
  planner::TeamMap scanned(scene, planner::MappingParams{}, world::Rng(3));
  world::Rng rng(7);
  sensors::LrfParams lrf_params;
  lrf_params.noise.enabled = false;
  const sensors::Lrf lrf(lrf_params, rng);
  const Eigen::Isometry3d X_WS =
      sensors::lrfPose(sensors::planarPose(1.0, 2.0, 0.0, 0.0), lrf.params());
  scanned.addScan(lrf.measure(*caster, X_WS, -1, rng), X_WS);
  // F: every cell, so coverage is the fraction of known cells.
  const std::size_t cells = scanned.grid().states().size();
  std::size_t known = 0;
  for (const planner::CellState state : scanned.grid().states())
    known += state != planner::CellState::Unknown;
  REQUIRE(known > 0);
  const planner::RunRecorder recorder = allFree(cells, 1);
  const double scanned_only = recorder.coverageF({&scanned});
  CHECK(scanned_only == Approx(static_cast<double>(known) / cells));
  CHECK(recorder.coverageF({&unseen}) < scanned_only);
  CHECK(recorder.coverageF({&unseen, &scanned}) == scanned_only);
  CHECK(recorder.coverageF({&scanned, &unseen}) == scanned_only);
  // The quick quality merges the maps the same way: the surer map's state per cell.
  const planner::MapQuality quality = recorder.quickQuality({&unseen, &scanned});
  CHECK(quality.coverage_F == scanned_only);
  CHECK(quality.known_cells == known);
  CHECK(quality.coverage_A == 0.0);  // no A at all
  CHECK(quality.map_error_F > 0.0);  // the walls and the box are known, and not F here
}
