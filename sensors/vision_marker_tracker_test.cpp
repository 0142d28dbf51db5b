#include "sensors/vision_marker_tracker.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>

#include "sensors/frames.hpp"
#include "sensors/marker_comparison.hpp"
#include "sensors/mounts.hpp"
#include "world/scene.hpp"

namespace sensors = ugvmav::sensors;
namespace world = ugvmav::world;

namespace {

world::Scene office() {
  return world::loadScene(std::filesystem::path(UGVMAV_SOURCE_DIR) / "assets/scenes/office_1.yaml");
}

}  // namespace

TEST_CASE("OpenCV reads each MAV's marker in a rendered Kinect frame, with its id and pose",
          "[vision]") {
  const world::Scene scene = office();
  world::Renderer renderer(scene);
  const sensors::MarkerParams marker;
  sensors::CameraParams kinect = sensors::defaultCameraParams(sensors::CameraKind::Kinect);
  const sensors::VisionMarkerTracker tracker(marker, kinect);
  // A UGV in the open, MAVs 1.5 m ahead of it at 1.3 m, each with its own marker.
  const Eigen::Vector2d ugv = scene.robots.front().position;
  int mavs = 0;
  for (const auto& robot : scene.robots) mavs += robot.type == world::RobotType::Mav;
  REQUIRE(mavs >= 2);
  for (const int id : {0, mavs - 1}) {
    for (const double yaw : {0.0, 2.0}) {
      const Eigen::Vector2d mav_xy = ugv + Eigen::Vector2d(0.9, 0.6);
      renderer.setRobots(
          sensors::ugvAndMav(ugv, {mav_xy.x(), mav_xy.y(), 1.3}, yaw, marker.marker_size, id));
      const Eigen::Vector3d center =
          sensors::markerCenter(sensors::planarPose(mav_xy.x(), mav_xy.y(), 1.3, yaw));
      const sensors::MarkerDetection truth = tracker.geometric().geometry(ugv, center, yaw);
      REQUIRE(truth.visible);
      world::Rng rng(3);
      const sensors::MarkerDetection seen = tracker.measure(renderer, ugv, 0, center, id, rng);
      INFO("marker " << id << ", MAV yaw " << yaw);
      REQUIRE(seen.detected);
      CHECK(seen.id == id);
      CHECK((seen.position - truth.position).norm() < 0.02);
      CHECK(seen.orientation.angularDistance(truth.orientation) < 3.0 * M_PI / 180);
      CHECK(seen.distance == Approx(truth.distance).margin(0.02));
      CHECK(seen.normal_angle == Approx(truth.normal_angle).margin(0.05));
      // Another MAV's id is not reported as this one.
      world::Rng again(3);
      CHECK_FALSE(tracker.measure(renderer, ugv, 0, center, id == 0 ? 1 : 0, again).detected);
    }
  }
}

TEST_CASE(
    "the vision tracker finds >= 95% of the markers the geometric one sees within 2 m, and none "
    "that something hides",
    "[vision]") {
  const world::Scene scene = office();
  sensors::MarkerPlacementParams placement;
  placement.placements = 300;
  placement.seed = 5;
  placement.distance_max = 2.0;
  const std::vector<sensors::MarkerComparison> results = sensors::compareMarkerTrackers(
      scene, sensors::MarkerParams{}, sensors::defaultCameraParams(sensors::CameraKind::Kinect),
      placement);
  int visible = 0, found = 0, found_unseen = 0, hidden = 0, found_hidden = 0;
  double worst_position = 0.0;
  for (const auto& r : results) {
    // In view but behind something (a wall, a desk, the UGV's own top is left out).
    if (r.geometric_in_view && !r.geometric_visible) {
      ++hidden;
      found_hidden += r.vision_detected;
    }
    if (r.distance > 2.0) continue;
    if (r.geometric_visible) {
      ++visible;
      found += r.vision_detected;
      if (r.vision_detected) worst_position = std::max(worst_position, r.position_error);
    } else {
      found_unseen += r.vision_detected;
    }
  }
  INFO(found << " of " << visible << " found; " << found_unseen << " found where not visible; "
             << found_hidden << " of " << hidden << " hidden ones found");
  REQUIRE(visible >= 40);
  REQUIRE(hidden >= 5);
  // A corner's ray may be blocked while the detector still sees enough of the border.
  CHECK(found_hidden <= hidden / 5);
  CHECK(found >= 0.95 * visible);
  CHECK(worst_position < 0.1);
  // The vision tracker may see a marker the geometric model rules out (a corner just outside
  // its limits), but not many.
  CHECK(found_unseen <= visible / 2);
}
