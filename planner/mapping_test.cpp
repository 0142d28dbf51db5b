#include "planner/mapping.hpp"

#include <catch2/catch.hpp>
#include <fstream>

#include "robots/pose_estimate.hpp"
#include "sensors/frames.hpp"
#include "sensors/mounts.hpp"

namespace world = ugvmav::world;
namespace sensors = ugvmav::sensors;
namespace robots = ugvmav::robots;
namespace planner = ugvmav::planner;

namespace {

const std::string kRoom = R"(name: aerial_room
world:
  size: [8, 6]
  objects:
    - {type: desk, center: [3.0, 2.0], size: [1.6, 0.8], height: 0.75}
    - {type: box, center: [3.0, 4.5], size: [0.6, 0.6], height: 1.9}
robots: [{name: u, type: ugv, pose: [1, 3, 0]}]
)";

const Eigen::Vector2d kDesk(3.0, 2.0), kCabinet(3.0, 4.5);

// The room mapped by a UGV's LRF from four places and by a passive MAV's sonar from the same
// places: every face of the desk is seen and passed over.
struct Room {
  world::Scene scene = world::parseScene(kRoom, "room.yaml", ".");
  std::unique_ptr<world::RayCaster> caster =
      world::makeRayCaster(world::defaultRayCasterBackend(), scene);
  planner::TeamMap map;
  sensors::DepthParams depth_params;
  world::Rng rng{7};

  explicit Room(planner::MappingParams params = {}) : map(scene, params, world::Rng(3)) {
    sensors::LrfParams lrf_params;
    lrf_params.noise.enabled = false;
    const sensors::Lrf lrf(lrf_params, rng);
    sensors::SonarParams sonar_params;
    sonar_params.noise.enabled = false;
    const sensors::Sonar sonar(sonar_params, rng);
    const std::vector<Eigen::Vector2d> places = {{1.0, 3.0}, {3.0, 0.7}, {5.2, 2.0}, {3.0, 3.3}};
    for (const Eigen::Vector2d& at : places) {
      for (const double yaw : {0.0, M_PI / 2, M_PI, -M_PI / 2}) {
        const Eigen::Isometry3d X_WS =
            sensors::lrfPose(sensors::planarPose(at.x(), at.y(), 0.0, yaw), lrf.params());
        map.addScan(lrf.measure(*caster, X_WS, -1, rng), X_WS);
      }
    }
    for (const Eigen::Vector2d& at : places) {
      for (const double yaw : {0.0, 0.2, 0.4, 0.6}) {  // the ring turning as the MAV hovers
        const Eigen::Isometry3d X_WS = sensors::planarPose(at.x(), at.y(), 1.5, yaw);
        map.addSonar(sonar.measure(*caster, X_WS, -1, rng), sonar_params, at);
      }
    }
    depth_params.noise_enabled = true;
  }

  sensors::DepthCloud depthAt(const Eigen::Isometry3d& X_WB) {
    const sensors::DepthSensor depth(depth_params);
    return depth.measure(*caster, sensors::depthOpticalPose(X_WB), -1, rng);
  }

  // Active depth frames along a lawnmower over the desk (lines along x, 0.3 m apart).
  void lawnmower() {
    for (double y = 1.55; y <= 2.46; y += 0.3) {
      for (double x = 2.0; x <= 4.01; x += 0.2) {
        const Eigen::Isometry3d X_WB = sensors::planarPose(x, y, 1.5, 0.0);
        map.addActiveDepth(depthAt(X_WB), sensors::depthOpticalPose(X_WB));
      }
    }
  }

  bool at(const std::vector<char>& mask, const Eigen::Vector2d& point) const {
    int column = 0, row = 0;
    return map.grid().cellOf(point, column, row) &&
           mask[static_cast<std::size_t>(row) * map.grid().width() + column];
  }
};

std::size_t near(const std::vector<planner::Candidate>& candidates, const Eigen::Vector2d& point,
                 double radius) {
  std::size_t count = 0;
  for (const auto& candidate : candidates) count += (candidate.position - point).norm() < radius;
  return count;
}

// The map's elevated marks on the cabinet: cells whose centre lies within 0.3 m of its centre
// on both axes (its 0.6 m square).
int marksOnCabinet(const planner::TeamMap& map) {
  const auto& grid = map.grid();
  int count = 0;
  for (int row = 0; row < grid.height(); ++row) {
    for (int column = 0; column < grid.width(); ++column) {
      count += map.elevated().elevated(column, row) &&
               (grid.centre(column, row) - kCabinet).cwiseAbs().maxCoeff() <= 0.3;
    }
  }
  return count;
}

}  // namespace

TEST_CASE("the desk's faces are passed over, its inside is part of the elevated region") {
  Room room;
  const std::vector<char> region = room.map.elevated().region(room.map.grid());
  CHECK(room.at(region, {2.21, 2.0}));  // west face: an elevated mark
  CHECK(room.at(region, kDesk));        // inside: unknown, enclosed by elevated marks
  CHECK_FALSE(room.at(region, kCabinet));
  CHECK_FALSE(room.at(region, {1.0, 1.0}));  // open floor
  // MAV traversable space: over the desk yes, through the cabinet or a wall no.
  const std::vector<char> open = room.map.mavTraversable();
  CHECK(room.at(open, kDesk));
  CHECK(room.at(open, {1.0, 1.0}));
  CHECK_FALSE(room.at(open, kCabinet));
  CHECK_FALSE(room.at(open, {2.75, 4.5}));   // within a MAV radius of the cabinet's face
  CHECK_FALSE(room.at(open, {-0.05, 3.0}));  // the outer wall
}

TEST_CASE("a MAV flying a lawnmower over a desk maps its top and removes its MAV frontier") {
  Room room;
  const std::vector<Eigen::Vector2d> ugvs = {{1.0, 3.0}}, mavs = {{1.0, 3.5}};
  planner::FrontierSet before = room.map.frontiers(ugvs, mavs);
  CHECK(near(before.passive_mav, kDesk, 1.2) > 0);
  CHECK(near(before.passive_mav, kCabinet, 0.8) == 0);
  CHECK(before.mav.empty());  // no aerial cloud yet

  // One frame over the desk's west end: a blob whose contour borders the unmapped rest.
  const Eigen::Isometry3d X_WB = sensors::planarPose(2.5, 2.0, 1.5, 0.0);
  CHECK(room.map.addActiveDepth(room.depthAt(X_WB), sensors::depthOpticalPose(X_WB)) > 1000);
  const planner::FrontierSet partial = room.map.frontiers(ugvs, mavs);
  REQUIRE(near(partial.mav, kDesk, 1.2) > 0);
  // Towards the unmapped east of the top; the floor right beside the west edge, which the top
  // hides from a MAV above it, may ask for a look too (the outline is complete once everything
  // next to it has been seen).
  std::size_t east = 0;
  for (const auto& candidate : partial.mav)
    east += candidate.position.x() > 2.3 && std::cos(candidate.yaw) > 0.2;
  CHECK(east > 0);

  room.lawnmower();
  const planner::FrontierSet after = room.map.frontiers(ugvs, mavs);
  CHECK(near(after.mav, kDesk, 1.2) == 0);
  CHECK(near(after.passive_mav, kDesk, 1.2) == 0);

  const world::GroundTruth truth =
      planner::TeamMap::truthFor(room.scene, room.map.grid(), world::GroundTruthParams{});
  const planner::MapQuality quality = room.map.quality(truth, world::sceneSolids(room.scene));
  INFO("coverage A " << quality.coverage_A << ", rms " << quality.aerial_rms_m);
  CHECK(quality.coverage_A >= 0.95);  // A is the desk's top here (the cabinet is too tall)
  CHECK(quality.aerial_rms_m < 0.02);
  CHECK(quality.coverage_F > 0.5);
  CHECK(quality.map_error_F < 0.01);
}

TEST_CASE("with pose drift and no marker fixes the aerial RMS error grows") {
  const world::Scene scene = world::parseScene(kRoom, "room.yaml", ".");
  const auto caster = world::makeRayCaster(world::defaultRayCasterBackend(), scene);
  const std::vector<world::Solid> solids = world::sceneSolids(scene);
  sensors::DepthParams depth_params;
  depth_params.noise_enabled = false;
  const sensors::DepthSensor depth(depth_params);
  world::Rng rng(11);
  robots::DriftParams drift;
  const Eigen::Isometry3d start = sensors::planarPose(2.0, 1.6, 1.5, 0.0);
  robots::MavPoseEstimate estimate(drift, start, world::Rng(5));
  const planner::OccupancyGrid grid =
      planner::OccupancyGrid::forScene(scene, planner::OccupancyParams{});
  // Repeated passes over the desk; the cloud of each pass is kept apart.
  std::vector<double> rms;
  for (int pass = 0; pass < 6; ++pass) {
    planner::AerialMap aerial(grid, planner::AerialParams{});
    for (double y = 1.6; y <= 2.41; y += 0.4) {
      for (double x = 2.0; x <= 4.01; x += 0.1) {
        const Eigen::Isometry3d X_WB = sensors::planarPose(x, y, 1.5, 0.0);
        estimate.update(X_WB);
        const sensors::DepthCloud cloud =
            depth.measure(*caster, sensors::depthOpticalPose(X_WB), -1, rng);
        aerial.addFrame(cloud, sensors::depthOpticalPose(estimate.pose()));
      }
    }
    double sum = 0.0;
    const auto& points = aerial.points();
    REQUIRE(!points.empty());
    for (const auto& point : points) {
      const double d = world::distanceToSurfaces(solids, point.cast<double>());
      sum += d * d;
    }
    rms.push_back(std::sqrt(sum / points.size()));
  }
  INFO("rms per pass: " << rms[0] << " " << rms[1] << " ... " << rms.back());
  CHECK(estimate.distanceSinceFix() > 20.0);
  CHECK(rms.back() > 2.0 * rms.front());
  CHECK(rms.back() > 0.02);

  // The same flight without drift stays accurate.
  robots::DriftParams none;
  none.enabled = false;
  robots::MavPoseEstimate exact(none, start, world::Rng(5));
  planner::AerialMap aerial(grid, planner::AerialParams{});
  for (double x = 2.0; x <= 4.01; x += 0.1) {
    const Eigen::Isometry3d X_WB = sensors::planarPose(x, 2.0, 1.5, 0.0);
    exact.update(X_WB);
    aerial.addFrame(depth.measure(*caster, sensors::depthOpticalPose(X_WB), -1, rng),
                    sensors::depthOpticalPose(exact.pose()));
  }
  double worst = 0.0;
  for (const auto& point : aerial.points())
    worst = std::max(worst, world::distanceToSurfaces(solids, point.cast<double>()));
  CHECK(worst < 0.03);  // a voxel's half diagonal
}

TEST_CASE("a passive MAV's depth frame marks a flat desk top elevated, not a cabinet's face") {
  for (const bool detection : {true, false}) {
    planner::MappingParams params;
    params.passive_depth_detection = detection;
    Room room(params);
    const std::size_t marks_before = room.map.elevated().elevatedCount();
    const Eigen::Isometry3d over_desk = sensors::planarPose(3.0, 2.0, 1.5, 0.0);
    const std::size_t marks =
        room.map.addPassiveDepth(room.depthAt(over_desk), sensors::depthOpticalPose(over_desk));
    const Eigen::Isometry3d by_cabinet = sensors::planarPose(3.0, 3.85, 1.5, M_PI / 2);
    room.map.addPassiveDepth(room.depthAt(by_cabinet), sensors::depthOpticalPose(by_cabinet));
    if (!detection) {
      CHECK(marks == 0);
      CHECK(room.map.elevated().elevatedCount() == marks_before);
      continue;
    }
    CHECK(marks > 100);
    // Elevated marks lie on the desk (its faces included), never on the cabinet.
    CHECK(marksOnCabinet(room.map) == 0);
    // The aerial cloud is for active MAVs only.
    CHECK(room.map.aerial().size() == 0);
  }
}

TEST_CASE("an active MAV's depth frame marks a desk top elevated too, unless switched off") {
  for (const bool detection : {true, false}) {
    planner::MappingParams params;
    params.active_depth_detection = detection;
    Room room(params);
    const std::size_t marks_before = room.map.elevated().elevatedCount();
    const Eigen::Isometry3d over_desk = sensors::planarPose(3.0, 2.0, 1.5, 0.0);
    room.map.addActiveDepth(room.depthAt(over_desk), sensors::depthOpticalPose(over_desk));
    CHECK(room.map.aerial().size() > 0);  // the cloud either way
    if (!detection) {
      CHECK(room.map.elevated().elevatedCount() == marks_before);
      continue;
    }
    CHECK(room.map.elevated().elevatedCount() > marks_before + 100);
    CHECK(marksOnCabinet(room.map) == 0);
  }
}

TEST_CASE("a passive depth mark needs the top over the cell's centre (a desk's edge at a wall)") {
  // A desk top at 0.75 m from x = 0.5 m to its edge; 0.05 m cells. The cell [1.00, 1.05) has its
  // centre at x = 1.025: with the top's points up to 1.02 m (a desk ending there, the wall behind
  // it) that cell is no mark; with points up to 1.04 m (the desk reaching over its centre) it is.
  planner::OccupancyParams grid_params;
  grid_params.resolution = 0.05;
  const planner::OccupancyGrid grid(Eigen::Vector2d::Zero(), 40, 40, grid_params);
  const planner::AerialParams params;
  for (const double edge : {1.02, 1.04}) {
    sensors::DepthCloud cloud;
    for (double x = 0.504; x <= edge + 1e-9; x += 0.008) {
      for (double y = 0.504; y < 1.0; y += 0.008) {
        cloud.points.emplace_back(x, y, 0.75);
        cloud.robot_hit.push_back(-1);
      }
    }
    const std::vector<planner::Cell> marks =
        planner::passiveDepthMarks(grid, cloud, Eigen::Isometry3d::Identity(), params);
    bool edge_cell = false;
    for (const planner::Cell& cell : marks) {
      CHECK(cell.column >= 10);
      CHECK(cell.column <= 20);
      CHECK(cell.row >= 10);
      CHECK(cell.row <= 19);
      edge_cell = edge_cell || cell.column == 20;
    }
    CHECK(marks.size() == (edge < 1.025 ? 100u : 110u));
    CHECK(edge_cell == (edge > 1.025));
  }
}

TEST_CASE("a target that failed max_failures times is dropped with its reason") {
  Room room;
  planner::Candidate target;
  target.kind = planner::CandidateKind::Ugv;
  target.position = {1.0, 1.0};
  CHECK_FALSE(room.map.recordFailure(target, "stuck"));
  target.position = {1.1, 1.0};  // the same place
  CHECK(room.map.recordFailure(target, "stuck"));
  REQUIRE(room.map.dropped().size() == 1);
  CHECK(room.map.dropped()[0].reason == "stuck");
  // A MAV target there is another target.
  target.kind = planner::CandidateKind::Mav;
  CHECK_FALSE(room.map.recordFailure(target, "unreachable"));
}

TEST_CASE("the aerial cloud is voxel down-sampled and written as PCD") {
  Room room;
  std::size_t raw = 0;
  for (double y = 1.55; y <= 2.46; y += 0.3) {
    for (double x = 2.0; x <= 4.01; x += 0.2) {
      const Eigen::Isometry3d X_WB = sensors::planarPose(x, y, 1.5, 0.0);
      raw += room.map.addActiveDepth(room.depthAt(X_WB), sensors::depthOpticalPose(X_WB));
    }
  }
  auto& aerial = room.map.aerial();
  const std::size_t kept = aerial.points().size();
  CHECK(kept < raw / 4);  // many frames see the same top
  const std::size_t area_voxels =
      static_cast<std::size_t>(1.6 * 0.8 / (0.05 * 0.05));  // one layer over the desk top
  CHECK(kept > area_voxels * 8 / 10);
  CHECK(kept < area_voxels * 4);  // the top lies on a voxel boundary (0.75 m): two layers
  char name[] = "/tmp/ugvmav_aerial_test_XXXXXX";
  const std::filesystem::path directory = mkdtemp(name);
  aerial.writePcd(directory / "aerial.pcd");
  std::ifstream file(directory / "aerial.pcd", std::ios::binary);
  std::string line, points;
  while (std::getline(file, line) && line.rfind("DATA", 0) != 0) {
    if (line.rfind("POINTS ", 0) == 0) points = line.substr(7);
  }
  CHECK(points == std::to_string(kept));
  CHECK(line == "DATA binary");
  std::filesystem::remove_all(directory);
}

TEST_CASE("pose noise on the scans raises the map error, and off, the poses are exact") {
  double error_exact = 0.0, error_noisy = 0.0;
  for (const bool noisy : {false, true}) {
    planner::MappingParams params;
    params.pose_noise.enabled = noisy;
    params.pose_noise.position_stddev = 0.05;
    params.pose_noise.yaw_stddev = 0.03;
    Room room(params);
    const world::GroundTruth truth =
        planner::TeamMap::truthFor(room.scene, room.map.grid(), world::GroundTruthParams{});
    const planner::MapQuality quality = room.map.quality(truth, world::sceneSolids(room.scene));
    (noisy ? error_noisy : error_exact) = quality.map_error_F;
  }
  INFO("map error exact " << error_exact << ", noisy " << error_noisy);
  CHECK(error_exact < 0.01);
  CHECK(error_noisy > 2.0 * error_exact);
  CHECK(error_noisy > 0.01);
}

TEST_CASE("team maps merge: each one's knowledge joins, a copy merged back changes nothing") {
  // Two teams from the same start: one mapped the room with LRF and sonar, the other flew over
  // the desk from an empty map.
  Room mapped;
  Room flown;
  planner::TeamMap empty(flown.scene, planner::MappingParams{}, world::Rng(3));
  std::swap(flown.map, empty);  // flown.map starts empty
  flown.lawnmower();
  REQUIRE(flown.map.grid().count(planner::CellState::Free) == 0);
  REQUIRE(mapped.map.aerial().size() == 0);

  // Idempotent: a map merged with a copy of itself is unchanged.
  planner::TeamMap copy = mapped.map;
  copy.mergeFrom(mapped.map);
  CHECK(copy.grid().states() == mapped.map.grid().states());
  CHECK(copy.elevated().elevatedCount() == mapped.map.elevated().elevatedCount());
  planner::TeamMap cloud_copy = flown.map;
  cloud_copy.mergeFrom(flown.map);
  CHECK(cloud_copy.aerial().points() == flown.map.aerial().points());

  // Merged: the grid of the one, the cloud and the seen cells of the other, and the elevated
  // marks of both (the one's sonar's, the other's depth frames' over the desk).
  planner::TeamMap merged = mapped.map;
  merged.mergeFrom(flown.map);
  CHECK(merged.grid().states() == mapped.map.grid().states());
  REQUIRE(flown.map.elevated().elevatedCount() > 0);
  const auto& grid = merged.grid();
  for (int row = 0; row < grid.height(); ++row) {
    for (int column = 0; column < grid.width(); ++column) {
      CHECK(merged.elevated().elevated(column, row) ==
            (mapped.map.elevated().elevated(column, row) ||
             flown.map.elevated().elevated(column, row)));
    }
  }
  CHECK(merged.aerial().size() == flown.map.aerial().size());
  CHECK(merged.aerial().seenMask() == flown.map.aerial().seenMask());
  // The merged map plans as both: the desk's frontiers are gone.
  const std::vector<Eigen::Vector2d> ugvs = {{1.0, 3.0}}, mavs = {{1.0, 3.5}};
  CHECK(near(mapped.map.frontiers(ugvs, mavs).passive_mav, kDesk, 1.2) > 0);
  const planner::FrontierSet after = merged.frontiers(ugvs, mavs);
  CHECK(near(after.mav, kDesk, 1.2) == 0);
  CHECK(near(after.passive_mav, kDesk, 1.2) == 0);

  // The more certain cell wins, either way round.
  planner::OccupancyGrid a = mapped.map.grid();
  planner::OccupancyGrid b = a;
  b.set(0, 0, planner::CellState::Occupied);
  a.set(0, 0, planner::CellState::Unknown);
  a.mergeFrom(b);
  CHECK(a.state(0, 0) == planner::CellState::Occupied);
  b.set(0, 0, planner::CellState::Unknown);
  b.mergeFrom(a);
  CHECK(b.state(0, 0) == planner::CellState::Occupied);

  // Maps of another geometry are refused.
  world::Scene smaller = mapped.scene;
  smaller.bounds_max = smaller.bounds_min + Eigen::Vector2d(4.0, 3.0);
  planner::TeamMap other(smaller, planner::MappingParams{}, world::Rng(3));
  CHECK_THROWS_AS(merged.mergeFrom(other), std::invalid_argument);
}

TEST_CASE("a reached target that stays a frontier is dropped after max_failures visits, then closed") {
  // One LRF scan from the room's west end, facing east: frontiers where its view ends.
  const world::Scene scene = world::parseScene(kRoom, "room.yaml", ".");
  const auto caster = world::makeRayCaster(world::defaultRayCasterBackend(), scene);
  planner::TeamMap map(scene, planner::MappingParams{}, world::Rng(3));
  world::Rng rng(7);
  sensors::LrfParams lrf_params;
  lrf_params.noise.enabled = false;
  const sensors::Lrf lrf(lrf_params, rng);
  const Eigen::Isometry3d X_WS =
      sensors::lrfPose(sensors::planarPose(1.0, 3.0, 0.0, 0.0), lrf.params());
  map.addScan(lrf.measure(*caster, X_WS, -1, rng), X_WS);
  const std::vector<Eigen::Vector2d> ugvs = {{1.0, 3.0}};
  const planner::FrontierSet before = map.frontiers(ugvs, {});
  REQUIRE(before.ugv.size() >= 2);
  // A target reached whose frontier went away (nothing offered near it): nothing remembered.
  planner::Candidate gone;
  gone.kind = planner::CandidateKind::Ugv;
  gone.position = {-1.0, -1.0};
  for (double x = 0.5; x < 8.0 && gone.position.x() < 0.0; x += 0.5) {
    for (double y = 0.5; y < 6.0; y += 0.5) {
      if (near(before.ugv, {x, y}, 1.0) > 0) continue;
      gone.position = {x, y};
      break;
    }
  }
  REQUIRE(gone.position.x() > 0.0);
  map.noteReached(gone);
  CHECK(map.frontiers(ugvs, {}).ugv.size() == before.ugv.size());
  CHECK(map.dropped().empty());
  // A target reached that the next call still offers: a failure; reached and still offered
  // max_failures (2) times, dropped with its reason.
  const planner::Candidate stayed = before.ugv.front();
  map.noteReached(stayed);
  CHECK(near(map.frontiers(ugvs, {}).ugv, stayed.position, 0.01) == 1);
  CHECK(map.dropped().empty());
  map.noteReached(stayed);
  const planner::FrontierSet after = map.frontiers(ugvs, {});
  REQUIRE(map.dropped().size() == 1);
  CHECK(map.dropped()[0].reason == "reached, but it stayed a frontier");
  CHECK(near(after.ugv, stayed.position, map.params().failure_radius) == 0);
  CHECK(!after.ugv.empty());  // the other places stay
  // Its frontier cells are closed for good: no later call offers a candidate near it, however
  // the frontier is cut into pieces (a smaller cluster length moves every piece's target).
  CHECK(near(map.frontiers(ugvs, {}).ugv, stayed.position, map.params().failure_radius) == 0);
  planner::MappingParams finer;
  finer.frontiers.cluster_length = 0.3;
  planner::TeamMap fine(scene, finer, world::Rng(3));
  fine.addScan(lrf.measure(*caster, X_WS, -1, rng), X_WS);
  for (int visit = 0; visit < 2; ++visit) {
    fine.noteReached(stayed);
    fine.frontiers(ugvs, {});
  }
  REQUIRE(fine.dropped().size() == 1);
  for (const planner::Candidate& candidate : fine.frontiers(ugvs, {}).ugv)
    CHECK((candidate.position - stayed.position).norm() > 0.45);
}

TEST_CASE("elevated precision allows one cell at the border of A, recall and full-height are exact") {
  // 6 x 4 cells: A is the block of columns 1-2, rows 1-2; a wall fills column 5.
  const int width = 6, height = 4;
  std::vector<char> area(width * height, 0), wall(width * height, 0), marked(width * height, 0);
  auto at = [&](int column, int row) { return static_cast<std::size_t>(row * width + column); };
  for (int row = 1; row <= 2; ++row)
    for (int column = 1; column <= 2; ++column) area[at(column, row)] = 1;
  for (int row = 0; row < height; ++row) wall[at(5, row)] = 1;

  const planner::ElevatedAgreement none = planner::elevatedAgreement(marked, area, wall, width, height);
  CHECK(none.precision == 1.0);  // nothing marked: nothing wrong
  CHECK(none.recall == 0.0);
  CHECK(none.marked == 0u);

  marked[at(1, 1)] = marked[at(2, 1)] = marked[at(1, 2)] = 1;  // three of A's four cells
  marked[at(3, 2)] = 1;                                          // next to A: within tolerance
  marked[at(4, 0)] = 1;                                          // two cells off: wrong
  marked[at(5, 3)] = 1;                                          // on the wall: wrong, counted
  const planner::ElevatedAgreement some = planner::elevatedAgreement(marked, area, wall, width, height);
  CHECK(some.marked == 6u);
  CHECK(some.precision == Approx(4.0 / 6.0));
  CHECK(some.recall == Approx(3.0 / 4.0));
  CHECK(some.full_height == 1u);

  const std::vector<char> empty(width * height, 0);
  CHECK(planner::elevatedAgreement(empty, empty, empty, width, height).recall == 1.0);  // no A
  CHECK_THROWS_AS(planner::elevatedAgreement(marked, area, wall, width, height + 1),
                  std::invalid_argument);
}

TEST_CASE("once no UGV frontier is left, the pockets no MAV has looked at become passive MAV targets") {
  for (const bool look : {true, false}) {
    planner::MappingParams params;
    params.look_from_above = look;
    const world::Scene scene = world::parseScene(kRoom, "room.yaml", ".");
    const auto caster = world::makeRayCaster(world::defaultRayCasterBackend(), scene);
    planner::TeamMap map(scene, params, world::Rng(3));
    world::Rng rng(7);
    sensors::LrfParams lrf_params;
    lrf_params.noise.enabled = false;
    const sensors::Lrf lrf(lrf_params, rng);
    auto scanFrom = [&](const Eigen::Vector2d& at) {
      for (const double yaw : {0.0, M_PI / 2, M_PI, -M_PI / 2}) {
        const Eigen::Isometry3d X_WS =
            sensors::lrfPose(sensors::planarPose(at.x(), at.y(), 0.0, yaw), lrf.params());
        map.addScan(lrf.measure(*caster, X_WS, -1, rng), X_WS);
      }
    };
    const std::vector<Eigen::Vector2d> ugvs = {{1.0, 3.0}}, mavs = {{1.0, 3.4}};
    // A UGV that has seen the room from one place only: its frontiers come first.
    scanFrom({1.0, 3.0});
    const planner::FrontierSet partial = map.frontiers(ugvs, mavs);
    REQUIRE_FALSE(partial.ugv.empty());
    CHECK(partial.passive_mav.empty());
    // The whole room mapped by the LRF, no sonar reading: the desk's inside is unknown.
    for (const Eigen::Vector2d& at :
         {Eigen::Vector2d(3.0, 0.7), Eigen::Vector2d(5.2, 2.0), Eigen::Vector2d(3.0, 3.3),
          Eigen::Vector2d(6.5, 4.5), Eigen::Vector2d(6.5, 1.0), Eigen::Vector2d(1.0, 5.3),
          Eigen::Vector2d(5.0, 5.3)})
      scanFrom(at);
    const planner::FrontierSet mapped = map.frontiers(ugvs, mavs);
    REQUIRE(mapped.ugv.empty());
    if (look) {
      REQUIRE(near(mapped.passive_mav, kDesk, 1.3) > 0);
      for (const planner::Candidate& candidate : mapped.passive_mav) CHECK(candidate.look);
    } else {
      CHECK(mapped.empty());
    }
  }
}

TEST_CASE(
    "a sideboard too high to map from flight altitude leaves the elevated area once flown over") {
  // The desk room with a 1.2 m sideboard: the sonar at 1.5 m passes over it, so it joins the
  // elevated region, but its top is closer to a MAV above it than the depth sensor's minimum
  // range (ground truth: a low obstacle, not A).
  const std::string scene_text = R"(name: sideboard_room
world:
  size: [8, 6]
  objects:
    - {type: desk, center: [3.0, 2.0], size: [1.6, 0.8], height: 0.75}
    - {type: box, center: [6.0, 4.0], size: [0.5, 1.6], height: 1.2}
robots: [{name: u, type: ugv, pose: [1, 3, 0]}]
)";
  const world::Scene scene = world::parseScene(scene_text, "sideboard.yaml", ".");
  const auto caster = world::makeRayCaster(world::defaultRayCasterBackend(), scene);
  planner::TeamMap map(scene, planner::MappingParams{}, world::Rng(3));
  world::Rng rng(7);
  sensors::LrfParams lrf_params;
  lrf_params.noise.enabled = false;
  const sensors::Lrf lrf(lrf_params, rng);
  sensors::SonarParams sonar_params;
  sonar_params.noise.enabled = false;
  const sensors::Sonar sonar(sonar_params, rng);
  const std::vector<Eigen::Vector2d> places = {{1.0, 3.0}, {3.0, 0.7}, {5.2, 2.0}, {3.0, 3.3},
                                               {4.8, 4.0}, {7.2, 4.0}, {6.0, 2.5}, {6.0, 5.5}};
  for (const Eigen::Vector2d& at : places) {
    for (const double yaw : {0.0, M_PI / 2, M_PI, -M_PI / 2}) {
      const Eigen::Isometry3d X_WS =
          sensors::lrfPose(sensors::planarPose(at.x(), at.y(), 0.0, yaw), lrf.params());
      map.addScan(lrf.measure(*caster, X_WS, -1, rng), X_WS);
    }
    for (const double yaw : {0.0, 0.2, 0.4, 0.6}) {
      const Eigen::Isometry3d X_WS = sensors::planarPose(at.x(), at.y(), 1.5, yaw);
      map.addSonar(sonar.measure(*caster, X_WS, -1, rng), sonar_params, at);
    }
  }
  const Eigen::Vector2d sideboard(6.0, 4.0);
  auto inMask = [&](const std::vector<char>& mask, const Eigen::Vector2d& point) {
    int column = 0, row = 0;
    return map.grid().cellOf(point, column, row) &&
           mask[static_cast<std::size_t>(row) * map.grid().width() + column] != 0;
  };
  const std::vector<Eigen::Vector2d> ugvs = {{1.0, 3.0}}, mavs = {{1.0, 3.5}};
  REQUIRE(inMask(map.elevated().region(map.grid()), sideboard));
  CHECK(inMask(map.elevatedArea(), sideboard));  // nothing seen from above yet
  CHECK(near(map.frontiers(ugvs, mavs).passive_mav, sideboard, 1.2) > 0);

  // An active MAV flies along the sideboard, a little off its middle line and turned so that the
  // frame's wide side lies across it (each frame sees the floor beside it), and over the desk:
  // below it the sideboard's top is too close to measure, the desk's top is mapped.
  sensors::DepthParams depth_params;
  const sensors::DepthSensor depth(depth_params);
  auto frameAt = [&](double x, double y, double yaw) {
    const Eigen::Isometry3d X_WB = sensors::planarPose(x, y, 1.5, yaw);
    const Eigen::Isometry3d X_WC = sensors::depthOpticalPose(X_WB);
    map.addActiveDepth(depth.measure(*caster, X_WC, -1, rng), X_WC);
  };
  for (double y = 3.4; y <= 4.61; y += 0.2) frameAt(5.91, y, M_PI / 2);
  for (double x = 2.4; x <= 3.61; x += 0.3) frameAt(x, 2.0, 0.0);
  const std::vector<char> area = map.elevatedArea();
  CHECK(map.elevated().region(map.grid()) != area);
  CHECK_FALSE(inMask(area, sideboard));
  CHECK_FALSE(inMask(area, {6.0, 3.35}));  // the sideboard's unvisited ends go with it
  CHECK_FALSE(inMask(area, {6.0, 4.65}));
  CHECK(inMask(area, {3.0, 2.0}));  // the desk stays
  CHECK(near(map.frontiers(ugvs, mavs).passive_mav, sideboard, 1.2) == 0);

  const world::GroundTruth truth =
      planner::TeamMap::truthFor(scene, map.grid(), world::GroundTruthParams{});
  CHECK(map.quality(truth, world::sceneSolids(scene)).elevated_precision > 0.98);

  // The rule itself: too few too-close cells, or tops on the group, keep it in.
  planner::ElevatedParams strict;
  strict.low_min_too_close = 100000 - 1;
  CHECK(planner::lowObstacleCells(map.grid(), map.elevated().region(map.grid()), map.aerial(),
                                  strict) == std::vector<char>(area.size(), 0));
}

TEST_CASE("a hole left in a mapped top is offered last, and dropped when a visit leaves it") {
  // A small room with a desk, mapped whole by the LRF and the sonar; then depth points (a cloud
  // made by hand, no pixels: every point is a top) over the floor and the desk but for a 0.2 m
  // square in the desk's middle. Variants: visits that leave the hole; a later frame that fills
  // it; the usual minimum gain for holes too.
  const std::string scene_text = R"(name: hole_room
world:
  size: [3, 3]
  objects:
    - {type: desk, center: [1.5, 1.5], size: [1.2, 0.8], height: 0.75}
robots: [{name: u, type: ugv, pose: [0.4, 0.4, 0]}]
)";
  const world::Scene scene = world::parseScene(scene_text, "hole.yaml", ".");
  const auto caster = world::makeRayCaster(world::defaultRayCasterBackend(), scene);
  for (const std::string variant : {"left", "filled", "usual minimum"}) {
    INFO(variant);
    planner::MappingParams params;
    if (variant == "usual minimum") params.min_hole_gain = params.min_gain;
    planner::TeamMap map(scene, params, world::Rng(3));
    world::Rng rng(7);
    sensors::LrfParams lrf_params;
    lrf_params.noise.enabled = false;
    const sensors::Lrf lrf(lrf_params, rng);
    sensors::SonarParams sonar_params;
    sonar_params.noise.enabled = false;
    const sensors::Sonar sonar(sonar_params, rng);
    for (const Eigen::Vector2d& at : {Eigen::Vector2d(0.4, 0.4), Eigen::Vector2d(2.6, 0.4),
                                      Eigen::Vector2d(2.6, 2.6), Eigen::Vector2d(0.4, 2.6)}) {
      for (const double yaw : {0.0, M_PI / 2, M_PI, -M_PI / 2}) {
        const Eigen::Isometry3d X_WS =
            sensors::lrfPose(sensors::planarPose(at.x(), at.y(), 0.0, yaw), lrf.params());
        map.addScan(lrf.measure(*caster, X_WS, -1, rng), X_WS);
      }
      for (const double yaw : {0.0, 0.2, 0.4, 0.6}) {
        const Eigen::Isometry3d X_WS = sensors::planarPose(at.x(), at.y(), 1.5, yaw);
        map.addSonar(sonar.measure(*caster, X_WS, -1, rng), sonar_params, at);
      }
    }
    const std::vector<Eigen::Vector2d> ugvs = {{0.4, 0.4}}, mavs = {{0.4, 0.9}};
    const Eigen::Vector2d hole(1.5, 1.5);
    auto cloudOver = [&](bool with_hole) {
      sensors::DepthCloud cloud;
      for (double x = 0.01; x < 3.0; x += 0.02) {
        for (double y = 0.01; y < 3.0; y += 0.02) {
          const bool on_desk = std::abs(x - 1.5) < 0.6 && std::abs(y - 1.5) < 0.4;
          if (with_hole && std::abs(x - hole.x()) < 0.1 && std::abs(y - hole.y()) < 0.1) continue;
          cloud.points.emplace_back(x, y, on_desk ? 0.75 : 0.0);
          cloud.robot_hit.push_back(-1);
        }
      }
      return cloud;
    };
    const planner::FrontierSet before = map.frontiers(ugvs, mavs);
    REQUIRE(before.ugv.empty());
    REQUIRE(near(before.passive_mav, hole, 1.0) > 0);  // the desk, not yet seen from above
    map.addActiveDepth(cloudOver(true), Eigen::Isometry3d::Identity());
    const planner::FrontierSet holed = map.frontiers(ugvs, mavs);
    CHECK(holed.passive_mav.empty());
    if (variant == "usual minimum") {
      CHECK(holed.empty());  // too small a gain for any other target
      continue;
    }
    REQUIRE(holed.mav.size() == 1);  // nothing else left: the hole
    CHECK(holed.mav[0].hole);
    CHECK((holed.mav[0].position - hole).norm() < 0.05);
    CHECK(holed.mav[0].gain < map.params().min_gain);
    map.noteReached(holed.mav[0]);
    if (variant == "filled") {
      map.addActiveDepth(cloudOver(false), Eigen::Isometry3d::Identity());
      CHECK(map.frontiers(ugvs, mavs).empty());
      CHECK(map.dropped().empty());
      continue;
    }
    // Visited twice without filling it (a top the sensor never returns from): dropped.
    CHECK(map.frontiers(ugvs, mavs).mav.size() == 1);
    map.noteReached(holed.mav[0]);
    CHECK(map.frontiers(ugvs, mavs).empty());
    REQUIRE(map.dropped().size() == 1);
    CHECK(map.dropped()[0].reason == "reached, but it stayed a frontier");
  }
}

TEST_CASE("a camera view shows the cells near its surface samples, with their heights") {
  planner::TeamMap map(world::parseScene(kRoom, "room.yaml", "."), {}, world::Rng(3));
  // A view over the desk's left edge (x = 2.2): floor samples left of it, desk-top samples right.
  const std::array<Eigen::Vector2d, 4> view = {Eigen::Vector2d(1.6, 1.6), Eigen::Vector2d(2.8, 1.6),
                                               Eigen::Vector2d(2.8, 2.4),
                                               Eigen::Vector2d(1.6, 2.4)};  // counter-clockwise
  std::vector<Eigen::Vector3d> samples, tops;
  for (double y = 1.65; y < 2.4; y += 0.1) {
    samples.emplace_back(1.95, y, 0.0);
    samples.emplace_back(2.45, y, 0.75);
    tops.push_back(samples.back());
  }
  const std::size_t joined = map.addCameraMap(tops, {view}, {samples}, 0.2);
  CHECK(joined == tops.size());
  const planner::OccupancyGrid& grid = map.grid();
  auto cellAt = [&](double x, double y) {
    int column = 0, row = 0;
    REQUIRE(grid.cellOf({x, y}, column, row));
    return std::make_pair(column, row);
  };
  const auto [floor_c, floor_r] = cellAt(1.9, 2.0);
  CHECK(map.aerial().seen(floor_c, floor_r));
  CHECK_FALSE(map.aerial().hasTop(floor_c, floor_r));  // the nearest sample is the floor's
  const auto [top_c, top_r] = cellAt(2.55, 2.0);       // no cloud point in it: its height is filled
  CHECK(map.aerial().seen(top_c, top_r));
  REQUIRE(map.aerial().hasTop(top_c, top_r));
  CHECK(map.aerial().top(top_c, top_r) == Approx(0.75));
  const auto [far_c, far_r] = cellAt(2.75, 2.0);  // in the view, 0.3 m from every sample
  CHECK_FALSE(map.aerial().seen(far_c, far_r));
  const auto [out_c, out_r] = cellAt(3.2, 2.0);  // outside the view
  CHECK_FALSE(map.aerial().seen(out_c, out_r));
  CHECK_THROWS_AS(map.addCameraMap({}, {view}, {}, 0.2), std::invalid_argument);
}
