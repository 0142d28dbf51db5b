#include "robots/ugv.hpp"

#include <catch2/catch.hpp>
#include <cmath>

#include "robots/drive.hpp"

namespace world = ugvmav::world;
namespace robots = ugvmav::robots;

namespace {

world::Scene room(const std::string& extra = "") {
  return world::parseScene("name: drive_room\nworld:\n  size: [8, 6]\n" + extra +
                               "robots:\n  - {name: u1, type: ugv, pose: [1, 1, 0]}\n"
                               "  - {name: u2, type: ugv, pose: [1, 5, 0]}\n",
                           "room.yaml", ".");
}

struct Setup {
  world::World world;
  std::vector<std::unique_ptr<robots::UgvBody>> bodies;
  explicit Setup(const world::Scene& scene) : world(scene) {
    for (std::size_t i = 0; i < scene.robots.size(); ++i) {
      bodies.push_back(std::make_unique<robots::UgvBody>(world, robots::UgvParams{},
                                                         scene.robots[i].position,
                                                         scene.robots[i].yaw, static_cast<int>(i)));
    }
    world.step(20);  // settle on the floor
  }
};

}  // namespace

TEST_CASE("a UGV drives to a reachable goal, its distance within 5 % of the straight line") {
  Setup setup(room());
  const auto result = robots::driveUgv(setup.world, setup.bodies, 0, {{1, 1}, {6, 3}},
                                       robots::FollowerParams{}, 60.0);
  INFO("status " << int(result.status) << " final " << result.final_pose.position.transpose());
  CHECK(result.arrived);
  CHECK(result.collisions.empty());
  CHECK((result.final_pose.position.head<2>() - Eigen::Vector2d(6, 3)).norm() <= 0.1 + 1e-9);
  const double straight = (Eigen::Vector2d(6, 3) - Eigen::Vector2d(1, 1)).norm();
  CHECK(result.distance == Approx(straight).epsilon(0.05));
  CHECK(std::abs(result.final_pose.position.z()) < 0.01);  // stays on the floor
  // Speed limit: no sample-to-sample speed above 0.6 m/s.
  for (std::size_t i = 1; i < result.trajectory.size(); ++i) {
    const auto& a = result.trajectory[i - 1];
    const auto& b = result.trajectory[i];
    if (b.time > a.time) CHECK((b.position - a.position).norm() / (b.time - a.time) <= 0.6 + 1e-3);
  }
  CHECK(result.time > straight / 0.6);
}

TEST_CASE("a UGV driven into a wall stops with a collision event and does not pass through") {
  Setup setup(room("  walls:\n    - [[4, 0], [4, 6]]\n"));
  const auto result = robots::driveUgv(setup.world, setup.bodies, 0, {{1, 1}, {7, 1}},
                                       robots::FollowerParams{}, 60.0);
  CHECK_FALSE(result.arrived);
  REQUIRE(result.collisions.size() >= 1);
  CHECK(result.collisions[0].other_robot == -1);
  CHECK(result.collisions[0].solid == 4);  // the inner wall comes after the four outer walls
  // The wall's west face is at x = 3.95; the body's edge may not cross it.
  CHECK(result.final_pose.position.x() + 0.25 <= 3.95 + 0.01);
  setup.world.step(200);
  CHECK(setup.bodies[0]->position().x() + 0.25 <= 3.95 + 0.01);
  CHECK(std::abs(setup.bodies[0]->speed()) < 1e-9);
}

TEST_CASE("a UGV driving into another robot records which one") {
  Setup setup(room());
  const auto result = robots::driveUgv(setup.world, setup.bodies, 0, {{1, 1}, {1, 5.5}},
                                       robots::FollowerParams{}, 60.0);
  REQUIRE(result.collisions.size() == 1);
  CHECK(result.collisions[0].other_robot == 1);
  CHECK(setup.bodies[0]->position().y() < 5.0 - 0.45);
}

TEST_CASE("a UGV that makes no progress backs off and reports stuck") {
  Setup setup(room());
  robots::FollowerParams params;
  params.stuck_time = 2.0;
  // Hold the robot in place: it cannot progress towards a goal it is commanded to but never
  // reaches.
  robots::PathFollower follower(params, 0.6, 1.5);
  follower.setPath({{1, 1}, {5, 1}}, 0.0);
  double time = 0.0;
  for (; time < 2.5 && follower.status() == robots::FollowStatus::Following; time += 0.005) {
    follower.update({1, 1}, 0.0, time);
  }
  CHECK(follower.status() == robots::FollowStatus::BackingOff);
  CHECK(time == Approx(2.0).margin(0.02));
  const auto command = follower.update({1, 1}, 0.0, time);
  CHECK(command.speed < 0.0);
  follower.update({0.65, 1}, 0.0, time + 2.0);
  CHECK(follower.status() == robots::FollowStatus::Stuck);
}

TEST_CASE("the same drive gives the same trajectory") {
  Setup a(room()), b(room());
  const auto first = robots::driveUgv(a.world, a.bodies, 0, {{1, 1}, {4, 4}, {6, 2}},
                                      robots::FollowerParams{}, 60.0);
  const auto second = robots::driveUgv(b.world, b.bodies, 0, {{1, 1}, {4, 4}, {6, 2}},
                                       robots::FollowerParams{}, 60.0);
  CHECK(first.arrived);
  REQUIRE(first.trajectory.size() == second.trajectory.size());
  for (std::size_t i = 0; i < first.trajectory.size(); ++i) {
    CHECK(first.trajectory[i].position == second.trajectory[i].position);
  }
}

TEST_CASE("the distance meter ignores jitter below its deadband") {
  robots::DistanceMeter meter(0.01);
  for (int i = 0; i < 1000; ++i) meter.add(Eigen::Vector3d(0.004 * (i % 2), 0, 0));
  CHECK(meter.total() == 0.0);
  for (int i = 0; i <= 100; ++i) meter.add(Eigen::Vector3d(0.02 * i, 0, 0));
  CHECK(meter.total() == Approx(2.0).margin(0.011));
}
