#include "sensors/lrf.hpp"

#include <catch2/catch.hpp>
#include <cmath>

#include "sensors/frames.hpp"

namespace world = ugvmav::world;
namespace sensors = ugvmav::sensors;

namespace {

world::Scene room(const std::string& objects = "") {
  return world::parseScene("name: room\nworld:\n  size: [6, 4]\n  objects: [" + objects +
                               "]\nrobots: [{name: u, type: ugv, pose: [2, 1.5, 0]}]\n",
                           "room.yaml", ".");
}

sensors::LrfParams quiet() {
  sensors::LrfParams params;
  params.noise.enabled = false;
  return params;
}

// Distance from (x, y) along angle a to the walls of the [0, 6] x [0, 4] room.
double wallDistance(double x, double y, double a) {
  double best = 1e9;
  const double c = std::cos(a), s = std::sin(a);
  if (c > 1e-12) best = std::min(best, (6 - x) / c);
  if (c < -1e-12) best = std::min(best, -x / c);
  if (s > 1e-12) best = std::min(best, (4 - y) / s);
  if (s < -1e-12) best = std::min(best, -y / s);
  return best;
}

}  // namespace

TEST_CASE("LRF in an empty room returns the exact wall distance on every beam") {
  const auto caster = world::makeRayCaster(world::defaultRayCasterBackend(), room());
  world::Rng rng(1);
  const sensors::Lrf lrf(quiet(), rng);
  for (const double yaw : {0.0, 0.7, -2.0}) {
    const auto scan = lrf.measure(*caster, sensors::planarPose(2.0, 1.5, 0.3, yaw), -1, rng);
    REQUIRE(scan.ranges.size() == 361);
    CHECK(scan.angle_min == Approx(-M_PI / 2));
    CHECK(scan.angle_increment == Approx(M_PI / 360));
    for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
      const double expected =
          std::min(8.0, wallDistance(2.0, 1.5, yaw + scan.angle_min + i * scan.angle_increment));
      INFO("beam " << i << " yaw " << yaw);
      CHECK(scan.ranges[i] == Approx(expected).margin(1e-4));
    }
  }
}

TEST_CASE("LRF sees a solid desk, and only the legs of a table") {
  const std::string desk = "{type: desk, center: [4, 1.5], size: [1.0, 0.6], height: 0.75";
  world::Rng rng(1);
  const sensors::Lrf lrf(quiet(), rng);
  const Eigen::Isometry3d pose = sensors::planarPose(2.0, 1.5, 0.3, 0.0);
  const auto solid_caster =
      world::makeRayCaster(world::defaultRayCasterBackend(), room(desk + "}"));
  const auto solid = lrf.measure(*solid_caster, pose, -1, rng);
  CHECK(solid.ranges[180] == Approx(1.5).margin(1e-4));  // the desk's west face at x = 3.5
  const auto table_caster =
      world::makeRayCaster(world::defaultRayCasterBackend(), room(desk + ", legs: true}"));
  const auto table = lrf.measure(*table_caster, pose, -1, rng);
  CHECK(table.ranges[180] == Approx(4.0).margin(1e-4));  // under the top to the east wall
  // The near legs stand at (3.525, 1.5 +- 0.275): about +-10.2 degrees.
  int leg_beams = 0;  // within +-30 degrees (wider beams reach the side walls)
  for (int i = 120; i <= 240; ++i) leg_beams += table.ranges[static_cast<std::size_t>(i)] < 1.7;
  CHECK(leg_beams >= 2);
  CHECK(leg_beams <= 8);
  CHECK(table.ranges[180 + 20] < 1.7);  // +10 degrees
  CHECK(table.ranges[180 - 20] < 1.7);
}

TEST_CASE("LRF noise has the configured mean and stddev, and a seed fixes it") {
  const auto caster = world::makeRayCaster(world::defaultRayCasterBackend(), room());
  sensors::LrfParams params;
  params.noise.mean = 0.02;
  params.noise.stddev = 0.03;
  world::Rng rng = world::Rng::stream(7, "u", "lrf");
  const sensors::Lrf lrf(params, rng);
  const Eigen::Isometry3d pose = sensors::planarPose(2.0, 1.5, 0.3, 0.0);
  double sum = 0, sum_squares = 0;
  int count = 0;
  for (int scan_index = 0; scan_index < 60; ++scan_index) {
    const auto scan = lrf.measure(*caster, pose, -1, rng);
    for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
      const double ideal = wallDistance(2.0, 1.5, scan.angle_min + i * scan.angle_increment);
      if (ideal > 7.5) continue;
      const double error = scan.ranges[i] - ideal;
      sum += error, sum_squares += error * error, ++count;
    }
  }
  const double mean = sum / count;
  CHECK(mean == Approx(0.02).margin(0.002));
  CHECK(std::sqrt(sum_squares / count - mean * mean) == Approx(0.03).epsilon(0.05));

  world::Rng a = world::Rng::stream(7, "u", "lrf"), b = world::Rng::stream(7, "u", "lrf");
  const sensors::Lrf lrf_a(params, a), lrf_b(params, b);
  CHECK(lrf_a.measure(*caster, pose, -1, a).ranges == lrf_b.measure(*caster, pose, -1, b).ranges);
  // Another sensor's stream, however much it draws, does not change this one.
  world::Rng sonar = world::Rng::stream(7, "m", "sonar");
  for (int i = 0; i < 1000; ++i) sonar.gaussian();
  world::Rng c = world::Rng::stream(7, "u", "lrf");
  const sensors::Lrf lrf_c(params, c);
  world::Rng d = world::Rng::stream(7, "u", "lrf");
  const sensors::Lrf lrf_d(params, d);
  CHECK(lrf_c.measure(*caster, pose, -1, c).ranges == lrf_d.measure(*caster, pose, -1, d).ranges);
}

TEST_CASE("LRF quantisation, dropout, bias and robot hits") {
  const auto caster = world::makeRayCaster(world::defaultRayCasterBackend(), room());
  const Eigen::Isometry3d pose = sensors::planarPose(2.0, 1.5, 0.3, 0.0);
  sensors::LrfParams params;
  params.noise.quantisation = 0.05;
  world::Rng rng(3);
  const sensors::Lrf quantised(params, rng);
  for (const double range : quantised.measure(*caster, pose, -1, rng).ranges) {
    CHECK(std::abs(range / 0.05 - std::round(range / 0.05)) < 1e-6);
  }
  params = {};
  params.noise.dropout = 1.0;
  const sensors::Lrf lossy(params, rng);
  for (const double range : lossy.measure(*caster, pose, -1, rng).ranges) CHECK(range == 8.0);
  params = {};
  params.noise.stddev = 0.0;
  params.noise.bias_mean = 0.1;
  const sensors::Lrf biased(params, rng);
  const auto scan = biased.measure(*caster, pose, -1, rng);
  CHECK(std::abs(scan.ranges[180] - 4.0) == Approx(0.1).margin(1e-4));
  // Another robot 1 m ahead: the beam reports it and says it hit a robot.
  world::RobotBody body;
  body.position = Eigen::Vector2d(3.25, 1.5);
  body.radius = 0.25;
  body.z_max = 0.4;
  caster->setRobotBodies({body});
  const sensors::Lrf clean(quiet(), rng);
  const auto with_robot = clean.measure(*caster, pose, -1, rng);
  CHECK(with_robot.ranges[180] == Approx(1.0).margin(1e-3));
  CHECK(with_robot.robot_hit[180] == 0);
  CHECK(with_robot.robot_hit[0] == -1);
  // Its own body is skipped.
  CHECK(clean.measure(*caster, pose, 0, rng).ranges[180] == Approx(4.0).margin(1e-4));
}

TEST_CASE("LRF parameters are validated") {
  sensors::LrfParams params;
  params.beams = 1;
  CHECK_THROWS_WITH(params.validate(), Catch::Contains("sensors.lrf.beams"));
  params = {};
  params.noise.dropout = 2;
  CHECK_THROWS_WITH(params.validate(), Catch::Contains("sensors.lrf.noise.dropout"));
}
