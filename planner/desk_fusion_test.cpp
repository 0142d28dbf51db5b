#include "planner/desk_fusion.hpp"

#include <algorithm>
#include <catch2/catch.hpp>
#include <filesystem>

#include "world/scene.hpp"

namespace planner = ugvmav::planner;
namespace world = ugvmav::world;

namespace {

world::Scene office() {
  return world::loadScene(std::filesystem::path(UGVMAV_SOURCE_DIR) / "assets/scenes/office_1.yaml");
}

// The state of the grid's cell under a floor point.
signed char stateAt(const planner::GridCells& grid, double x, double y) {
  int column = 0, row = 0;
  REQUIRE(grid.cellOf({x, y}, column, row));
  return grid.at(column, row);
}

}  // namespace

TEST_CASE("the LRF's grid of a scene: a solid desk's faces occupied, its inside unknown",
          "[fusion]") {
  const world::Scene scene = office();
  const planner::GridCells grid = planner::lrfGrid(scene, 0.05, 0.30);
  CHECK(grid.width == 400);  // office_1 is 20 m x 14 m
  CHECK(grid.height == 280);
  // The desk at (1.6, 1.4), 1.6 x 0.8: unknown inside, occupied along its edges, free beside it.
  CHECK(stateAt(grid, 1.6, 1.4) == -1);
  CHECK(stateAt(grid, 0.82, 1.4) == 1);
  CHECK(stateAt(grid, 1.6, 1.78) == 1);
  CHECK(stateAt(grid, 1.6, 2.0) == 0);
  // The meeting room's table on legs (11.0, 3.0): free under its top, a leg occupied.
  CHECK(stateAt(grid, 11.0, 3.0) == 0);
  CHECK(stateAt(grid, 11.0 - 1.2 + 0.025, 3.0 - 0.6 + 0.025) != 0);
  // Its unknown region with the outline spans the desk's top.
  const auto inside = planner::unknownRegionNear(grid, {1.6, 1.4}, 0.5);
  const auto whole = planner::unknownRegionNear(grid, {1.6, 1.4}, 0.5, true);
  CHECK(inside.size() == 30u * 14u);
  CHECK(whole.size() == 32u * 16u - 4u);  // the outline's four corner cells touch no inside cell
  CHECK_THROWS_AS(planner::lrfGrid(scene, 0.0, 0.3), std::invalid_argument);
}

TEST_CASE("a MAV flown over a desk maps it from its camera: scale, placement and fusion",
          "[fusion][render]") {
  const world::Scene scene = office();
  planner::DeskFlightParams flight;
  const std::vector<planner::DeskFlight> flights = planner::flyOverDesks(
      scene, ugvmav::sensors::MarkerParams{},
      ugvmav::sensors::defaultCameraParams(ugvmav::sensors::CameraKind::Down),
      ugvmav::robots::DriftParams{}, flight, planner::CameraMappingParams{}, {0});
  REQUIRE(flights.size() == 1);
  const planner::DeskFlight& f = flights[0];
  INFO("skipped: " << f.skipped);
  REQUIRE(f.skipped.empty());
  CHECK(f.frames > 200);
  CHECK(f.fixes > f.frames / 2);
  REQUIRE_FALSE(f.segments.empty());
  // The segment with the most keyframes (tracking may be lost and start again).
  const planner::SegmentResult& s =
      *std::max_element(f.segments.begin(), f.segments.end(),
                        [](const auto& a, const auto& b) { return a.keyframes < b.keyframes; });
  INFO("keyframes " << s.keyframes << ", scale " << s.scale.scale << " true " << s.true_scale
                    << ", placed " << s.rotation_error_deg << "° " << s.translation_error
                    << " m, region points " << s.region_points << ", ICP alone "
                    << s.icp_alone_rotation_error_deg << "° " << s.icp_alone_translation_error
                    << " m, PCA θ " << s.pca.rotation << " s " << s.pca.scale << ", ended "
                    << s.ended);
  CHECK(s.keyframes >= 30);
  // Eq. 15 and the Eq. 13 placement from the drifting, marker-fixed estimate.
  CHECK(std::abs(s.scale.scale / s.true_scale - 1.0) < 0.05);
  CHECK(s.rotation_error_deg < 5.0);
  CHECK(s.translation_error < 0.05);
  // The cloud's elevated points over the desk's region (its unknown inside and outline), the
  // UGV's top and the neighbouring desk's papers left out; ICP alone keeps the placement.
  CHECK(s.region_cells == 32 * 16 - 4);
  CHECK(s.region_points > 300);
  CHECK(s.region_points < s.elevated_points);
  CHECK(s.icp_alone_translation_error < 0.05);
  // PCA ran; its correction is refused when the cloud does not sample the region (here the
  // cloud is the papers on the desk, not its bare wood: docs/mapping.md).
  CHECK(s.pca_measured);
  CHECK(s.region_coverage > 0.0);
  if (s.region_coverage < planner::CameraMappingParams{}.pca_min_coverage) {
    CHECK(s.pca_refused);
    CHECK_THAT(s.refusal, Catch::Contains("covers"));
  }
  // The visit: its placed segments fused together sample the whole top, and PCA is kept.
  const planner::SegmentResult& visit = f.visit;
  INFO("visit: keyframes " << visit.keyframes << ", coverage " << visit.region_coverage << ", PCA "
                           << visit.pca_rotation_error_deg << "° " << visit.pca_translation_error
                           << " m");
  REQUIRE(visit.placed);
  CHECK(visit.keyframes >= s.keyframes);
  CHECK(visit.region_coverage >= s.region_coverage);
  CHECK(visit.region_coverage > 0.85);
  CHECK(visit.fused);
  CHECK(visit.pca_rotation_error_deg < 5.0);
  CHECK(visit.pca_translation_error < 0.1);
  CHECK_THROWS_AS(planner::flyOverDesks(scene, {}, {}, {}, flight, {}, {9999}),
                  std::invalid_argument);
}

TEST_CASE("a visit's segments fused together: two halves of a desk's top make the whole",
          "[fusion]") {
  const world::Scene scene = office();
  const planner::GridCells grid = planner::lrfGrid(scene, 0.05, 0.30);
  // Two placed segments over the desk at (1.6, 1.4), 1.6 x 0.8 x 0.75, each sampling one half
  // of its top every 2 cm; their keyframes placed on their true centres.
  auto half = [](double x0, double x1) {
    planner::SegmentResult segment;
    segment.placed = true;
    segment.keyframes = 20;
    segment.frames = 60;
    segment.scale.scale = 1.0;
    segment.scale.pairs = 10;
    segment.true_scale = 1.0;
    for (double x = x0; x < x1; x += 0.02)
      for (double y = 1.01; y < 1.79; y += 0.02) segment.placed_cloud.emplace_back(x, y, 0.75);
    segment.points = static_cast<int>(segment.placed_cloud.size());
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector3d centre(x0 + 0.2 * k, 1.4, 1.45);
      segment.placed_keyframes.push_back(centre);
      segment.true_keyframes.push_back(centre);
    }
    return segment;
  };
  const std::vector<planner::SegmentResult> halves = {half(0.81, 1.6), half(1.6, 2.39)};
  const planner::CameraMappingParams params;
  const planner::SegmentResult one = planner::fuseVisit({halves[0]}, &grid, {}, params);
  const planner::SegmentResult both = planner::fuseVisit(halves, &grid, {}, params);
  REQUIRE(one.placed);
  REQUIRE(both.placed);
  // One half covers half of the region: PCA is measured (and off: half a desk is not the
  // desk), but refused.
  CHECK(one.region_coverage < 0.6);
  CHECK(one.pca_refused);
  CHECK(one.pca_translation_error > 0.2);
  // Both halves: the whole top, PCA kept and within a cell; the counts are the sums.
  CHECK(both.keyframes == 40);
  CHECK(both.frames == 120);
  CHECK(both.points == halves[0].points + halves[1].points);
  CHECK(both.region_coverage > 0.9);
  CHECK(both.fused);
  CHECK(both.rotation_error_deg == Approx(0.0).margin(1e-9));
  CHECK(both.pca_rotation_error_deg < 1.0);
  CHECK(both.pca_translation_error < 0.05);
  CHECK(std::abs(both.pca.scale - 1.0) < 0.03);
  // A segment that Eq. 15 gave too few pairs is left out; none placed: nothing.
  planner::SegmentResult few = halves[1];
  few.scale.pairs = 1;
  CHECK(planner::fuseVisit({halves[0], few}, &grid, {}, params).keyframes == 20);
  CHECK_FALSE(planner::fuseVisit({few}, &grid, {}, params).placed);
  CHECK_FALSE(planner::fuseVisit({}, &grid, {}, params).placed);
}
