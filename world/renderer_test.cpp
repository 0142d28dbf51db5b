#include "world/renderer.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>

#include "world/ray_caster.hpp"
#include "world/scene.hpp"
#include "world/textures.hpp"

namespace world = ugvmav::world;

namespace {

const std::string kEmptyRoom = R"(name: empty
world:
  size: [6, 4]
robots:
  - {name: u1, type: ugv, pose: [1, 1, 0]}
)";

world::Scene office() {
  return world::loadScene(std::filesystem::path(UGVMAV_SOURCE_DIR) / "assets/scenes/office_1.yaml");
}

// The optical pose of a camera at `position` looking along yaw (rad) tilted down by pitch (rad).
Eigen::Isometry3d lookingAlong(const Eigen::Vector3d& position, double yaw, double pitch) {
  const Eigen::Vector3d z(std::cos(pitch) * std::cos(yaw), std::cos(pitch) * std::sin(yaw),
                          -std::sin(pitch));
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear().col(0) = x;
  pose.linear().col(1) = z.cross(x);
  pose.linear().col(2) = z;
  pose.translation() = position;
  return pose;
}

// The ray caster's depth (m along the optical axis, 0 for a miss) of every pixel, row by row.
std::vector<float> rayCastDepth(const world::RayCaster& caster, const Eigen::Isometry3d& X_WC,
                                const world::CameraIntrinsics& intrinsics, int ignore_robot) {
  std::vector<world::Ray> rays;
  std::vector<double> axial;
  for (int v = 0; v < intrinsics.height; ++v) {
    for (int u = 0; u < intrinsics.width; ++u) {
      const Eigen::Vector3d optical((u - intrinsics.cx) / intrinsics.fx,
                                    (v - intrinsics.cy) / intrinsics.fy, 1.0);
      const Eigen::Vector3d direction = X_WC.linear() * optical.normalized();
      world::Ray ray;
      ray.origin = X_WC.translation().cast<float>();
      ray.direction = direction.cast<float>();
      ray.range_min = 0.0f;
      ray.range_max = static_cast<float>(intrinsics.far_plane);
      rays.push_back(ray);
      axial.push_back(optical.normalized().z());
    }
  }
  std::vector<world::RayHit> hits;
  caster.cast(rays, hits, ignore_robot);
  std::vector<float> depth(hits.size(), 0.0f);
  for (std::size_t i = 0; i < hits.size(); ++i)
    if (hits[i].kind != world::HitKind::Miss)
      depth[i] = static_cast<float>(hits[i].range * axial[i]);
  return depth;
}

}  // namespace

TEST_CASE("intrinsics from a field of view and back", "[renderer]") {
  const auto intrinsics = world::CameraIntrinsics::fromHorizontalFov(640, 480, 70.0 * M_PI / 180);
  CHECK(intrinsics.fovHorizontal() == Approx(70.0 * M_PI / 180));
  CHECK(intrinsics.fx == Approx(320.0 / std::tan(35.0 * M_PI / 180)));
  CHECK(intrinsics.fy == intrinsics.fx);
  CHECK(intrinsics.cx == 319.5);
  CHECK(intrinsics.cy == 239.5);
  CHECK_NOTHROW(intrinsics.validate());
  world::CameraIntrinsics bad = intrinsics;
  bad.width = 0;
  CHECK_THROWS_WITH(bad.validate("cam"), "cam.width: out of range (0)");
  bad = intrinsics;
  bad.far_plane = bad.near_plane;
  CHECK_THROWS_AS(bad.validate(), std::invalid_argument);
}

TEST_CASE("depth in millimetres", "[renderer]") {
  world::RenderedFrame frame;
  frame.depth = {0.0f, 1.5f, 1.0004f, 70.0f, -1.0f};
  CHECK(frame.depthMillimetres() == std::vector<std::uint16_t>{0, 1500, 1000, 65535, 0});
}

TEST_CASE("an EGL device that does not exist is refused with the devices there are", "[renderer]") {
  const world::Scene scene = world::parseScene(kEmptyRoom, "empty.yaml", ".");
  world::RendererOptions options;
  options.egl_device = 999;
  CHECK_THROWS_WITH(world::Renderer(scene, options),
                    Catch::Contains("EGL device 999 does not exist on this machine"));
}

TEST_CASE("a camera 1.5 m above the floor looking down sees the floor at 1500 mm", "[renderer]") {
  const world::Scene scene = world::parseScene(kEmptyRoom, "empty.yaml", ".");
  world::Renderer renderer(scene);
  INFO(renderer.device().describe());
  CHECK(!renderer.device().renderer.empty());
  const auto intrinsics = world::CameraIntrinsics::fromHorizontalFov(320, 240, 64.0 * M_PI / 180);
  const world::RenderedFrame frame =
      renderer.render(lookingAlong({3.0, 2.0, 1.5}, 0.3, M_PI / 2), intrinsics);
  REQUIRE(frame.width == 320);
  REQUIRE(frame.height == 240);
  const std::vector<std::uint16_t> millimetres = frame.depthMillimetres();
  int inside = 0;
  for (const std::uint16_t value : millimetres) inside += value >= 1495 && value <= 1505;
  CHECK(inside == static_cast<int>(millimetres.size()));
  // The carpet is textured: not one flat colour.
  int distinct = 0;
  for (std::size_t i = 3; i < frame.rgb.size(); i += 3)
    distinct += frame.rgb[i] != frame.rgb[0] || frame.rgb[i + 1] != frame.rgb[1];
  CHECK(distinct > 1000);
}

TEST_CASE("rendered depth agrees with the ray caster within 1 cm on 99% of pixels", "[renderer]") {
  const world::Scene scene = office();
  world::Renderer renderer(scene);
  const auto caster = world::makeRayCaster(world::defaultRayCasterBackend(), scene);
  // The robots at their starts, a MAV in the air above the first UGV.
  std::vector<world::RobotBody> bodies;
  std::vector<world::RenderRobot> robots;
  for (const world::RobotSpec& robot : scene.robots) {
    world::RenderRobot render;
    render.type = robot.type;
    render.body.position = robot.position;
    render.body.yaw = robot.yaw;
    render.body.radius = world::defaultFootprintRadius(robot.type);
    const double height = world::defaultBodyHeight(robot.type);
    render.body.z_min = robot.type == world::RobotType::Mav ? 1.5 - 0.5 * height : 0.0;
    render.body.z_max = render.body.z_min + height;
    render.marker_size = robot.type == world::RobotType::Mav ? 0.15 : 0.0;
    robots.push_back(render);
    bodies.push_back(render.body);
  }
  caster->setRobotBodies(bodies);
  renderer.setRobots(robots);
  const auto intrinsics = world::CameraIntrinsics::fromHorizontalFov(320, 240, 70.0 * M_PI / 180);
  const Eigen::Vector2d start = scene.robots.front().position;
  const std::vector<Eigen::Isometry3d> poses = {
      lookingAlong({start.x() + 0.5, start.y(), 1.5}, 0.0, 0.0),
      lookingAlong({start.x() + 0.5, start.y() + 0.3, 1.5}, 1.2, 0.3),
      lookingAlong({start.x() - 0.4, start.y(), 0.4}, 0.3, -0.6),  // a Kinect looking up
      lookingAlong({0.5 * (scene.bounds_min.x() + scene.bounds_max.x()),
                    0.5 * (scene.bounds_min.y() + scene.bounds_max.y()), 1.5},
                   2.5, 0.2),
      lookingAlong({start.x() + 1.0, start.y() + 1.0, 1.5}, -0.7, M_PI / 2),
  };
  for (std::size_t p = 0; p < poses.size(); ++p) {
    const world::RenderedFrame frame = renderer.render(poses[p], intrinsics);
    const std::vector<float> expected = rayCastDepth(*caster, poses[p], intrinsics, -1);
    int hits = 0, agree = 0, misses_agree = 0, misses = 0;
    for (std::size_t i = 0; i < expected.size(); ++i) {
      if (expected[i] > 0.0f) {
        ++hits;
        agree += std::abs(frame.depth[i] - expected[i]) <= 0.01f;
      } else {
        ++misses;
        misses_agree += frame.depth[i] == 0.0f;
      }
    }
    INFO("pose " << p << ": " << agree << " of " << hits << " hits agree, " << misses_agree
                 << " of " << misses << " misses");
    REQUIRE(hits > 1000);
    CHECK(agree >= 0.99 * hits);
    CHECK(misses_agree >= 0.99 * misses);
  }
}

TEST_CASE("the same frame rendered twice, or by a second renderer, has identical pixels",
          "[renderer]") {
  const world::Scene scene = office();
  const auto intrinsics = world::CameraIntrinsics::fromHorizontalFov(320, 240, 70.0 * M_PI / 180);
  const Eigen::Vector2d start = scene.robots.front().position;
  const Eigen::Isometry3d pose = lookingAlong({start.x() + 0.5, start.y(), 1.5}, 0.4, 0.2);
  world::RenderedFrame first, second, third;
  {
    world::Renderer renderer(scene);
    renderer.render(pose, intrinsics, first);
    renderer.render(lookingAlong({start.x(), start.y(), 1.0}, 2.0, 0.0), intrinsics, second);
    renderer.render(pose, intrinsics, second);
  }
  world::Renderer again(scene);
  again.render(pose, intrinsics, third);
  CHECK(first.rgb == second.rgb);
  CHECK(first.depth == second.depth);
  CHECK(first.rgb == third.rgb);
  CHECK(first.depth == third.depth);
}
