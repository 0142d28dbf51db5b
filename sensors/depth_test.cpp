#include "sensors/depth.hpp"

#include <catch2/catch.hpp>
#include <cmath>

#include "sensors/frames.hpp"

namespace world = ugvmav::world;
namespace sensors = ugvmav::sensors;

namespace {

const std::string kRoom = R"(name: depth_room
world:
  size: [6, 6]
  objects:
    - {type: desk, center: [3.0, 3.0], size: [1.6, 0.8], height: 0.75}
robots: [{name: u, type: ugv, pose: [0.5, 0.5, 0]}]
)";

// Optical pose of the downward sensor of a MAV at (x, y, z) with yaw.
Eigen::Isometry3d opticalPose(double x, double y, double z, double yaw) {
  Eigen::Isometry3d pose = sensors::planarPose(x, y, z, yaw);
  pose.linear() = pose.linear() * sensors::DepthSensor::bodyToOptical();
  return pose;
}

}  // namespace

TEST_CASE("the depth sensor over a desk returns points at the desk top height") {
  const auto caster = world::makeRayCaster(world::defaultRayCasterBackend(),
                                           world::parseScene(kRoom, "room.yaml", "."));
  sensors::DepthParams params;
  params.noise_enabled = false;
  const sensors::DepthSensor depth(params);
  world::Rng rng(1);
  const Eigen::Isometry3d X_WC = opticalPose(3.0, 3.0, 1.5, 0.3);
  const auto cloud = depth.measure(*caster, X_WC, -1, rng);
  CHECK(cloud.points.size() == 80u * 60u);  // floor at 1.5 m and desk at 0.75 m: all in range
  int on_desk = 0, on_floor = 0;
  for (const Eigen::Vector3d& point : cloud.points) {
    const Eigen::Vector3d world_point = X_WC * point;
    const bool over_desk =
        std::abs(world_point.x() - 3.0) < 0.79 && std::abs(world_point.y() - 3.0) < 0.39;
    if (over_desk) {
      CHECK(world_point.z() == Approx(0.75).margin(1e-4));
      ++on_desk;
    } else if (std::abs(world_point.z()) < 1e-4) {
      ++on_floor;
    }
  }
  CHECK(on_desk > 500);
  CHECK(on_desk + on_floor >=
        static_cast<int>(cloud.points.size()) - 200);  // the rest on desk edges
  // The image's up is the body's forward axis: the first row lies ahead of the MAV.
  const Eigen::Vector3d first = X_WC * cloud.points.front();
  const Eigen::Vector2d ahead(std::cos(0.3), std::sin(0.3));
  CHECK((first.head<2>() - Eigen::Vector2d(3.0, 3.0)).dot(ahead) > 0.0);
}

TEST_CASE("depth noise follows the Kinect model, edges drop out, a seed fixes it") {
  const auto caster = world::makeRayCaster(world::defaultRayCasterBackend(),
                                           world::parseScene(kRoom, "room.yaml", "."));
  sensors::DepthParams params;
  const sensors::DepthSensor depth(params);
  world::Rng rng = world::Rng::stream(5, "m", "depth");
  // Over open floor at 2.0 m: sigma = 0.0012 + 0.0019 * 1.6^2.
  const Eigen::Isometry3d floor_pose = opticalPose(1.2, 4.8, 2.0, 0.0);
  double sum = 0, sum_squares = 0;
  int count = 0;
  for (int frame = 0; frame < 20; ++frame) {
    for (const Eigen::Vector3d& point : depth.measure(*caster, floor_pose, -1, rng).points) {
      const double error = (floor_pose * point).z();  // the floor is z = 0
      sum += error, sum_squares += error * error, ++count;
    }
  }
  CHECK(count > 20 * 4000);
  CHECK(sum / count == Approx(0.0).margin(0.0002));
  CHECK(std::sqrt(sum_squares / count) == Approx(sensors::kinectDepthStddev(2.0)).epsilon(0.05));
  // Over the desk edge some pixels are lost with noise on.
  params.edge_dropout = 1.0;
  const sensors::DepthSensor edgy(params);
  const auto noisy = edgy.measure(*caster, opticalPose(3.0, 3.0, 1.5, 0.0), -1, rng);
  CHECK(noisy.points.size() < 80u * 60u - 100u);
  world::Rng a = world::Rng::stream(5, "m", "depth"), b = world::Rng::stream(5, "m", "depth");
  const auto cloud_a = depth.measure(*caster, floor_pose, -1, a);
  const auto cloud_b = depth.measure(*caster, floor_pose, -1, b);
  REQUIRE(cloud_a.points.size() == cloud_b.points.size());
  CHECK(cloud_a.points == cloud_b.points);
}
