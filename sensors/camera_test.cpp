#include "sensors/camera.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>

#include "sensors/frames.hpp"
#include "sensors/marker_tracker.hpp"
#include "sensors/mounts.hpp"
#include "world/geometry.hpp"
#include "world/ray_caster.hpp"
#include "world/scene.hpp"
#include "world/textures.hpp"

namespace sensors = ugvmav::sensors;
namespace world = ugvmav::world;

namespace {

world::Scene office() {
  return world::loadScene(std::filesystem::path(UGVMAV_SOURCE_DIR) / "assets/scenes/office_1.yaml");
}

const std::string kRoom = R"(name: room
world:
  size: [6, 4]
  objects:
    - {type: box, center: [4.5, 2.0], size: [0.5, 0.5], height: 1.0}
robots:
  - {name: u1, type: ugv, pose: [1, 1, 0]}
)";

// The pixel a point of the optical frame lands on.
Eigen::Vector2d project(const world::CameraIntrinsics& k, const Eigen::Vector3d& p) {
  return {k.fx * p.x() / p.z() + k.cx, k.fy * p.y() / p.z() + k.cy};
}

}  // namespace

TEST_CASE("camera settings: defaults, intrinsics, validation", "[camera]") {
  const sensors::CameraParams front = sensors::defaultCameraParams(sensors::CameraKind::Front);
  CHECK(front.width == 640);
  CHECK(front.height == 480);
  CHECK(front.intrinsics().fovHorizontal() == Approx(70.0 * M_PI / 180));
  const sensors::CameraParams kinect = sensors::defaultCameraParams(sensors::CameraKind::Kinect);
  CHECK(kinect.intrinsics().fovHorizontal() == Approx(62.0 * M_PI / 180));
  CHECK(sensors::defaultCameraParams(sensors::CameraKind::Down).width == 320);
  sensors::CameraParams given = front;
  given.fx = 500;
  given.fy = 510;
  given.cx = 300;
  given.cy = 200;
  const world::CameraIntrinsics k = given.intrinsics();
  CHECK(k.fx == 500);
  CHECK(k.fy == 510);
  CHECK(k.cx == 300);
  CHECK(k.cy == 200);
  given.fy = 0;
  CHECK_THROWS_WITH(given.validate("s"), Catch::StartsWith("s.fx: give fx and fy together"));
  sensors::CameraParams bad = front;
  bad.pixel_stddev = -1;
  CHECK_THROWS_WITH(bad.validate("s"), "s.noise.pixel_stddev: out of range (-1)");
  CHECK(sensors::parseCameraKind("down") == sensors::CameraKind::Down);
  CHECK(!sensors::parseCameraKind("rear"));
}

TEST_CASE("camera mounts", "[camera]") {
  const Eigen::Isometry3d X_WB = sensors::planarPose(1.0, 2.0, 1.5, M_PI / 2);
  const sensors::MarkerParams marker;
  const Eigen::Isometry3d front =
      sensors::cameraOpticalPose(sensors::CameraKind::Front, X_WB, marker);
  CHECK((front.linear().col(2) - Eigen::Vector3d(0, 1, 0)).norm() < 1e-12);   // looks along +y
  CHECK((front.linear().col(1) - Eigen::Vector3d(0, 0, -1)).norm() < 1e-12);  // image down
  CHECK((front.translation() - Eigen::Vector3d(1.0, 2.1, 1.5)).norm() < 1e-12);
  const Eigen::Isometry3d down =
      sensors::cameraOpticalPose(sensors::CameraKind::Down, X_WB, marker);
  CHECK((down.linear().col(2) - Eigen::Vector3d(0, 0, -1)).norm() < 1e-12);
  CHECK((down.translation() - sensors::markerCenter(X_WB)).norm() < 1e-12);
  const Eigen::Isometry3d kinect = sensors::cameraOpticalPose(
      sensors::CameraKind::Kinect, sensors::planarPose(1.0, 2.0, 0.0, M_PI / 2), marker);
  CHECK(kinect.translation().z() == Approx(marker.camera_height));
  CHECK(kinect.linear().col(2).y() == Approx(std::cos(marker.tilt)));
  CHECK(kinect.linear().col(2).z() == Approx(std::sin(marker.tilt)));
}

TEST_CASE("pixel noise is drawn from the camera's stream, and motion blur averages the exposure",
          "[camera]") {
  const world::Scene scene = world::parseScene(kRoom, "room.yaml", ".");
  world::Renderer renderer(scene);
  sensors::CameraParams params = sensors::defaultCameraParams(sensors::CameraKind::Front);
  params.width = 160;
  params.height = 120;
  const Eigen::Isometry3d X_WC = sensors::cameraOpticalPose(
      sensors::CameraKind::Front, sensors::planarPose(1.0, 2.0, 1.0, 0.0), sensors::MarkerParams());
  const sensors::Camera camera(sensors::CameraKind::Front, params);
  world::Rng a(7), b(7), c(8);
  world::RenderedFrame first, second, other, clean;
  camera.capture(renderer, X_WC, -1, a, first);
  camera.capture(renderer, X_WC, -1, b, second);
  camera.capture(renderer, X_WC, -1, c, other);
  renderer.render(X_WC, camera.intrinsics(), clean);
  CHECK(first.rgb == second.rgb);
  CHECK(first.rgb != other.rgb);
  CHECK(first.rgb != clean.rgb);
  CHECK(first.depth == clean.depth);
  double sum = 0, squares = 0;
  for (std::size_t i = 0; i < clean.rgb.size(); ++i) {
    const double d = double(first.rgb[i]) - clean.rgb[i];
    sum += d, squares += d * d;
  }
  const double n = static_cast<double>(clean.rgb.size());
  CHECK(std::abs(sum / n) < 0.1);
  CHECK(std::sqrt(squares / n) == Approx(params.pixel_stddev).epsilon(0.1));

  params.noise_enabled = false;
  params.motion_blur_samples = 8;
  const sensors::Camera blurred(sensors::CameraKind::Front, params);
  world::RenderedFrame still, moving;
  blurred.capture(renderer, X_WC, -1, a, still, &X_WC);
  CHECK(still.rgb == clean.rgb);
  const Eigen::Isometry3d turned = X_WC * Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitY());
  blurred.capture(renderer, X_WC, -1, a, moving, &turned);
  CHECK(moving.rgb != clean.rgb);
  CHECK(moving.depth == clean.depth);
}

TEST_CASE(
    "the marker's corners are in the Kinect frame, unoccluded, exactly where the tracker "
    "sees the marker",
    "[camera]") {
  const world::Scene scene = office();
  world::Renderer renderer(scene);
  const auto caster = world::makeRayCaster(world::defaultRayCasterBackend(), scene);
  const sensors::MarkerParams marker_params;
  const sensors::MarkerTracker tracker(marker_params);
  const world::CameraIntrinsics intrinsics =
      sensors::defaultCameraParams(sensors::CameraKind::Kinect).intrinsics();
  REQUIRE(intrinsics.fovVertical() >= marker_params.fov_vertical);
  world::Rng rng(11);
  const std::vector<world::Solid> solids = world::sceneSolids(scene);
  int visible = 0, occluded = 0, read = 0;
  for (int trial = 0; trial < 4000 && (visible < 25 || occluded < 8); ++trial) {
    const Eigen::Vector2d ugv(scene.bounds_min.x() + rng.uniform() * scene.size().x(),
                              scene.bounds_min.y() + rng.uniform() * scene.size().y());
    const double angle = 2 * M_PI * rng.uniform(), distance = 0.8 + 2.5 * rng.uniform();
    const Eigen::Vector2d mav_xy =
        ugv + distance * Eigen::Vector2d(std::cos(angle), std::sin(angle));
    const double mav_yaw = 2 * M_PI * rng.uniform() - M_PI;
    // Both robots where they can be: inside the walls, the UGV clear of every solid, the MAV of
    // every solid that reaches its flight height.
    auto inside = [&](const Eigen::Vector2d& p) {
      return (p.array() > scene.bounds_min.array() + 0.3).all() &&
             (p.array() < scene.bounds_max.array() - 0.3).all();
    };
    if (!inside(ugv) || !inside(mav_xy)) continue;
    bool clear_of_solids = true;
    for (const world::Solid& solid : solids) {
      if (solid.footprintOverlapsDisc(ugv, 0.3) ||
          (solid.z_max > 1.3 && solid.footprintOverlapsDisc(mav_xy, 0.3)))
        clear_of_solids = false;
    }
    if (!clear_of_solids) continue;
    const Eigen::Isometry3d X_WB_mav = sensors::planarPose(mav_xy.x(), mav_xy.y(), 1.5, mav_yaw);
    // The UGV and the MAV as bodies for both the ray caster and the renderer.
    const std::vector<world::RenderRobot> robots =
        sensors::ugvAndMav(ugv, {mav_xy.x(), mav_xy.y(), 1.5}, mav_yaw, marker_params.marker_size);
    caster->setRobotBodies({robots[0].body, robots[1].body});
    renderer.setRobots(robots);
    const Eigen::Vector3d center = sensors::markerCenter(X_WB_mav);
    const sensors::MarkerDetection geometry = tracker.geometry(ugv, center, mav_yaw);
    if (!geometry.visible) continue;
    const sensors::MarkerDetection seen = tracker.observe(*caster, ugv, 0, center, mav_yaw, 0);
    const world::RenderedFrame frame = renderer.render(seen.camera_pose, intrinsics, 0);
    // Points just inside each corner (15% of the way to the centre, in the marker's black
    // border), in the camera's optical frame.
    const Eigen::Isometry3d X_CW = seen.camera_pose.inverse();
    const Eigen::Vector3d x_axis(std::cos(mav_yaw), std::sin(mav_yaw), 0.0);
    const Eigen::Vector3d y_axis = Eigen::Vector3d(0, 0, -1).cross(x_axis);
    const double half = 0.5 * marker_params.marker_size;
    int clear = 0, dark = 0;
    for (const double sx : {-half, half}) {
      for (const double sy : {-half, half}) {
        const Eigen::Vector3d corner = X_CW * (center + sx * x_axis + sy * y_axis);
        const Eigen::Vector2d pixel = project(intrinsics, corner);
        INFO("corner pixel " << pixel.transpose());
        CHECK(pixel.x() >= -0.5);
        CHECK(pixel.x() <= intrinsics.width - 0.5);
        CHECK(pixel.y() >= -0.5);
        CHECK(pixel.y() <= intrinsics.height - 0.5);
        const Eigen::Vector3d inside = X_CW * (center + 0.85 * (sx * x_axis + sy * y_axis));
        const Eigen::Vector2d at = project(intrinsics, inside);
        const int u = static_cast<int>(std::lround(at.x())),
                  v = static_cast<int>(std::lround(at.y()));
        REQUIRE(u >= 0);
        REQUIRE(v >= 0);
        REQUIRE(u < intrinsics.width);
        REQUIRE(v < intrinsics.height);
        const std::size_t i = static_cast<std::size_t>(v) * intrinsics.width + u;
        // The marker plane seen at a slant: allow the depth change across a pixel.
        clear += std::abs(frame.depth[i] - inside.z()) <= 0.01 + 0.002 * inside.z();
        dark += frame.rgb[3 * i] < 90 && frame.rgb[3 * i + 1] < 90 && frame.rgb[3 * i + 2] < 90;
      }
    }
    INFO("trial " << trial << ": tracker visible " << seen.visible << ", clear corners " << clear);
    if (seen.visible) {
      ++visible;
      CHECK(clear == 4);
      CHECK(dark == 4);
      if (seen.distance < 2.5) {
        // The 6 x 6 code reads right way round: the centre of cell (row, column) of markerBits()
        // lies at x = (column + 0.5) / 8 - 0.5, y = 0.5 - (row + 0.5) / 8 marker sides (row 0 at
        // +y: x right and y up seen from below).
        const std::vector<int> bits = world::markerBits(robots[1].marker_id);
        int matching = 0;
        for (int row = 1; row < 7; ++row) {
          for (int column = 1; column < 7; ++column) {
            const Eigen::Vector3d cell =
                X_CW * (center + marker_params.marker_size * (((column + 0.5) / 8 - 0.5) * x_axis +
                                                              (0.5 - (row + 0.5) / 8) * y_axis));
            const Eigen::Vector2d at = project(intrinsics, cell);
            const std::size_t i = static_cast<std::size_t>(std::lround(at.y())) * intrinsics.width +
                                  static_cast<std::size_t>(std::lround(at.x()));
            const int brightness =
                (frame.rgb[3 * i] + frame.rgb[3 * i + 1] + frame.rgb[3 * i + 2]) / 3;
            matching +=
                (brightness > 110) == (bits[static_cast<std::size_t>(row * 8 + column)] != 0);
          }
        }
        INFO("marker cells read right: " << matching << " of 36");
        CHECK(matching >= 32);
        ++read;
      }
    } else {
      ++occluded;
      CHECK(clear < 4);
    }
  }
  CHECK(visible >= 25);
  CHECK(read >= 5);
  CHECK(occluded >= 8);
}
