#include "robots/mav.hpp"

#include <catch2/catch.hpp>
#include <cmath>

#include "robots/drive.hpp"

namespace world = ugvmav::world;
namespace robots = ugvmav::robots;

namespace {

const std::string kRoom = R"(name: flight_room
world:
  size: [8, 6]
  objects:
    - {type: desk, center: [4.0, 3.0], size: [1.6, 0.8], height: 0.75}
robots:
  - {name: u1, type: ugv, pose: [1, 5, 0]}
  - {name: m1, type: mav, pose: [1, 3, 0], partner: u1}
)";

struct Setup {
  world::World world;
  std::vector<std::unique_ptr<robots::MavBody>> mavs;
  std::vector<std::unique_ptr<robots::UgvBody>> ugvs;
  explicit Setup(const robots::MavParams& params = {})
      : world(world::parseScene(kRoom, "room.yaml", ".")) {
    mavs.push_back(std::make_unique<robots::MavBody>(world, params, Eigen::Vector2d(1, 3), 0.0, 1,
                                                     world::Rng::stream(1, "m1", "thrust")));
    world.step(20);
  }
};

}  // namespace

TEST_CASE("a MAV takes off to altitude, flies over a desk to a goal and hovers there") {
  Setup setup;
  const std::vector<Eigen::Vector3d> path = {{1, 3, 1.5}, {6.5, 3, 1.5}};
  const auto result = robots::flyMav(setup.world, setup.mavs, setup.ugvs, 0, path, 60.0);
  INFO("final " << result.final_pose.position.transpose() << " status " << int(result.status));
  CHECK(result.arrived);
  CHECK(result.collisions.empty());
  CHECK((result.final_pose.position - Eigen::Vector3d(6.5, 3, 1.5)).norm() <= 0.15);
  // It went over the desk (x 3.2..4.8) near flight altitude, never below 1.2 m there.
  for (const auto& sample : result.trajectory) {
    if (sample.position.x() > 3.2 && sample.position.x() < 4.8) CHECK(sample.position.z() > 1.2);
  }
  // Horizontal speed limit.
  for (std::size_t i = 1; i < result.trajectory.size(); ++i) {
    const auto& a = result.trajectory[i - 1];
    const auto& b = result.trajectory[i];
    if (b.time > a.time)
      CHECK((b.position - a.position).head<2>().norm() / (b.time - a.time) <= 1.0 + 0.05);
  }
  // Hover: 5 s later it is still there.
  robots::MavBody& mav = *setup.mavs[0];
  for (int i = 0; i < 1000; ++i) {
    mav.applyControl(0.005);
    setup.world.step(1);
  }
  CHECK((mav.pose().translation() - Eigen::Vector3d(6.5, 3, 1.5)).norm() < 0.05);
  CHECK(mav.velocity().norm() < 0.05);
  // Level within a degree.
  CHECK(mav.pose().linear()(2, 2) > std::cos(M_PI / 180.0));
}

TEST_CASE("a MAV flown into a wall collides, stops and stays short of it") {
  Setup setup;
  const auto result =
      robots::flyMav(setup.world, setup.mavs, setup.ugvs, 0, {{1, 3, 1.5}, {1, 7, 1.5}}, 60.0);
  CHECK_FALSE(result.arrived);
  REQUIRE(result.collisions.size() >= 1);
  CHECK(result.collisions[0].other_robot == -1);
  CHECK(result.final_pose.position.y() + 0.26 <= 6.0 + 0.02);
  for (int i = 0; i < 600; ++i) {
    setup.mavs[0]->applyControl(0.005);
    setup.world.step(1);
  }
  CHECK(setup.mavs[0]->pose().translation().y() + 0.26 <= 6.0 + 0.02);
  CHECK(setup.mavs[0]->pose().translation().z() > 1.0);  // still flying
}

TEST_CASE("thrust noise and wind are seeded and disturb the hover only a little") {
  robots::MavParams params;
  params.thrust_noise = 0.05;
  params.wind = Eigen::Vector3d(0.2, 0, 0);
  Setup a(params), b(params);
  const auto first = robots::flyMav(a.world, a.mavs, a.ugvs, 0, {{1, 3, 1.5}}, 30.0);
  const auto second = robots::flyMav(b.world, b.mavs, b.ugvs, 0, {{1, 3, 1.5}}, 30.0);
  CHECK(first.arrived);
  CHECK(first.final_pose.position == second.final_pose.position);  // same seed, same flight
}
