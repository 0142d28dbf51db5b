#include "sensors/marker_tracker.hpp"

#include <catch2/catch.hpp>
#include <cmath>

#include "sensors/frames.hpp"
#include "sensors/mounts.hpp"

namespace world = ugvmav::world;
namespace sensors = ugvmav::sensors;

namespace {

// A MAV's marker centre: body centre at 1.5 m, half the 0.10 m body below it.
constexpr double kMarkerHeight = 1.5 - 0.05;

world::Scene scene(const std::string& extra = "") {
  return world::parseScene("name: marker_room\nworld:\n  size: [10, 6]\n" + extra +
                               "robots: [{name: u, type: ugv, pose: [2, 3, 0]}]\n",
                           "room.yaml", ".");
}

sensors::MarkerParams quiet() {
  sensors::MarkerParams params;
  params.noise_enabled = false;
  return params;
}

}  // namespace

TEST_CASE("a UGV sees a MAV at 1.5 m from about 0.4 m to 1.8 m away") {
  const auto caster = world::makeRayCaster(world::defaultRayCasterBackend(), scene());
  const sensors::MarkerTracker tracker(quiet());
  double first = -1, last = -1;
  for (int step = 0; step <= 300; ++step) {
    const double d = 0.01 * step;
    for (const double direction : {0.0, 1.0, 2.5}) {
      const Eigen::Vector3d marker(2.0 + d * std::cos(direction), 3.0 + d * std::sin(direction),
                                   kMarkerHeight);
      const auto detection = tracker.observe(*caster, {2.0, 3.0}, -1, marker, direction, 4);
      // The pan makes visibility independent of where the MAV is around the UGV.
      if (direction > 0.0) continue;
      if (detection.visible && first < 0) first = d;
      if (detection.visible) last = d;
    }
  }
  INFO("visible from " << first << " m to " << last << " m");
  CHECK(first == Approx(0.45).margin(0.06));
  CHECK(last == Approx(1.8).margin(0.05));
  const auto detection =
      tracker.observe(*caster, {2.0, 3.0}, -1, {3.0, 3.0, kMarkerHeight}, 0.0, 4);
  CHECK(detection.detected);
  CHECK(detection.id == 4);
  CHECK(detection.probability == 1.0);
  // In the camera's optical frame the marker lies ahead (z > 0) at the right distance.
  CHECK(detection.position.norm() == Approx(std::hypot(1.0, kMarkerHeight - 0.4)).margin(1e-9));
  CHECK(detection.position.z() > 0.0);
}

TEST_CASE("the marker is hidden by walls and desks, and out of range, FOV or angle") {
  const sensors::MarkerTracker tracker(quiet());
  const Eigen::Vector3d marker(3.2, 3.0, kMarkerHeight);
  const auto open = world::makeRayCaster(world::defaultRayCasterBackend(), scene());
  CHECK(tracker.observe(*open, {2.0, 3.0}, -1, marker, 0.0, 0).visible);
  const auto walled = world::makeRayCaster(world::defaultRayCasterBackend(),
                                           scene("  walls:\n    - [[2.6, 0.0], [2.6, 6.0]]\n"));
  CHECK_FALSE(tracker.observe(*walled, {2.0, 3.0}, -1, marker, 0.0, 0).visible);
  const auto desk = world::makeRayCaster(
      world::defaultRayCasterBackend(),
      scene(
          "  objects:\n    - {type: desk, center: [2.6, 3.0], size: [0.6, 1.6], height: 0.75}\n"));
  CHECK_FALSE(tracker.observe(*desk, {2.0, 3.0}, -1, marker, 0.0, 0).visible);
  // A table on legs hides it too: the line of sight rises through its top.
  const auto table = world::makeRayCaster(
      world::defaultRayCasterBackend(), scene("  objects:\n    - {type: desk, center: [2.6, 3.0], "
                                              "size: [0.6, 1.6], height: 0.75, legs: true}\n"));
  CHECK_FALSE(tracker.observe(*table, {2.0, 3.0}, -1, marker, 0.0, 0).visible);
  sensors::MarkerParams short_range = quiet();
  short_range.range_max = 1.0;
  CHECK_FALSE(
      sensors::MarkerTracker(short_range).observe(*open, {2.0, 3.0}, -1, marker, 0.0, 0).visible);
  // Straight above: outside the field of view.
  CHECK_FALSE(tracker.observe(*open, {2.0, 3.0}, -1, {2.1, 3.0, kMarkerHeight}, 0.0, 0).visible);
  // 2.0 m away: in view (the view's lower edge is 21 degrees up) but past the 60-degree limit.
  const auto far = tracker.observe(*open, {2.0, 3.0}, -1, {4.0, 3.0, kMarkerHeight}, 0.0, 0);
  CHECK_FALSE(far.visible);
  CHECK(far.normal_angle > 60.0 * M_PI / 180.0);
  // Another robot's body in the way hides it; the UGV's own body does not.
  world::RobotBody body;
  body.position = Eigen::Vector2d(2.0, 3.0);
  body.radius = 0.25;
  body.z_max = 0.4;
  world::RobotBody blocker = body;
  blocker.position = Eigen::Vector2d(2.6, 3.0);
  blocker.z_max = 1.0;
  open->setRobotBodies({body, blocker});
  CHECK_FALSE(tracker.observe(*open, {2.0, 3.0}, 0, marker, 0.0, 0).visible);
  open->setRobotBodies({body});
  CHECK(tracker.observe(*open, {2.0, 3.0}, 0, marker, 0.0, 0).visible);
}

TEST_CASE("marker noise grows with distance and detections thin out") {
  const auto caster = world::makeRayCaster(world::defaultRayCasterBackend(), scene());
  const sensors::MarkerTracker tracker{sensors::MarkerParams{}};
  auto spread = [&](double d, double& detected_fraction) {
    world::Rng rng = world::Rng::stream(9, "u", "marker");
    const Eigen::Vector3d marker(2.0 + d, 3.0, kMarkerHeight);
    const Eigen::Vector3d truth = tracker.observe(*caster, {2.0, 3.0}, -1, marker, 0.0, 0).position;
    double sum_squares = 0;
    int detected = 0;
    const int n = 3000;
    for (int i = 0; i < n; ++i) {
      const auto detection = tracker.measure(*caster, {2.0, 3.0}, -1, marker, 0.0, 0, rng);
      sum_squares += (detection.position - truth).squaredNorm();
      detected += detection.detected;
    }
    detected_fraction = static_cast<double>(detected) / n;
    return std::sqrt(sum_squares / n / 3);
  };
  double near_fraction = 0, far_fraction = 0;
  const double near = spread(0.8, near_fraction), far = spread(1.7, far_fraction);
  const sensors::MarkerParams defaults;
  const double d = std::hypot(0.8, 1.05);
  CHECK(near == Approx(defaults.position_stddev + defaults.position_stddev_per_m * d +
                       defaults.position_stddev_per_m2 * d * d)
                    .epsilon(0.06));
  CHECK(far > near);
  CHECK(far_fraction < near_fraction);
  CHECK(near_fraction == Approx(0.843).margin(0.03));  // 1 - 0.05 * 0.82 - 0.3 * (37.3 / 60)^2
}

TEST_CASE("the tracker's marker pose is the mounts' marker frame seen from its camera (Eq. 12)") {
  const auto caster = world::makeRayCaster(world::defaultRayCasterBackend(), scene());
  const sensors::MarkerTracker tracker(quiet());
  for (const double yaw : {0.0, 1.0, -2.5}) {
    const Eigen::Isometry3d X_WB = sensors::planarPose(3.2, 3.3, 1.5, yaw);
    const sensors::MarkerDetection seen =
        tracker.observe(*caster, {2.0, 3.0}, -1, sensors::markerCenter(X_WB), yaw, 0);
    REQUIRE(seen.visible);
    // T_Marker^World = T_UGVcam^World x T_Marker^UGVcam.
    Eigen::Isometry3d T_marker_cam = Eigen::Isometry3d::Identity();
    T_marker_cam.linear() = seen.orientation.toRotationMatrix();
    T_marker_cam.translation() = seen.position;
    const Eigen::Isometry3d chained = seen.camera_pose * T_marker_cam;
    const Eigen::Isometry3d mounted = sensors::markerPose(X_WB);
    CHECK((chained.matrix() - mounted.matrix()).norm() < 1e-9);
  }
}
