#include "robots/safety.hpp"

#include <catch2/catch.hpp>
#include <cmath>

namespace robots = ugvmav::robots;

namespace {

// A wall of points along x = `x`, from y = -2 to 2, every 2 cm.
std::vector<robots::Obstacle> wallAt(double x) {
  std::vector<robots::Obstacle> wall;
  for (double y = -2.0; y <= 2.0; y += 0.02) wall.push_back({Eigen::Vector2d(x, y), 0.0});
  return wall;
}

}  // namespace

TEST_CASE("a UGV far from everything drives as commanded") {
  const robots::SafetyParams params;
  const robots::SafeDrive drive =
      robots::safeUgvCommand(0.6, 0.3, Eigen::Vector2d::Zero(), 0.0, 0.25, wallAt(5.0), params);
  CHECK(drive.speed == 0.6);
  CHECK(drive.turn_rate == 0.3);
  CHECK_FALSE(drive.stopped);
}

TEST_CASE("a UGV slows down towards a wall and stops short of its margin") {
  const robots::SafetyParams params;
  // Stopping distance at 0.6 m/s: 0.09 + 0.225 m; the hull and margin need 0.31 m more.
  const robots::SafeDrive slow =
      robots::safeUgvCommand(0.6, 0.0, Eigen::Vector2d::Zero(), 0.0, 0.25, wallAt(0.55), params);
  CHECK(slow.speed > 0.0);
  CHECK(slow.speed < 0.6);
  const robots::SafeDrive stop =
      robots::safeUgvCommand(0.6, 0.0, Eigen::Vector2d::Zero(), 0.0, 0.25, wallAt(0.32), params);
  CHECK(stop.speed == 0.0);
  CHECK(stop.stopped);
  // Turning on the spot is always safe for a disc; driving away from the wall is too.
  CHECK_FALSE(robots::safeUgvCommand(0.0, 1.0, Eigen::Vector2d::Zero(), 0.0, 0.25, wallAt(0.3),
                                     params)
                  .stopped);
  CHECK(robots::safeUgvCommand(0.6, 0.0, Eigen::Vector2d::Zero(), M_PI, 0.25, wallAt(0.3), params)
            .speed == 0.6);
  // Along the wall, inside the margin, the robot may go on as long as it gets no closer.
  CHECK(robots::safeUgvCommand(0.4, 0.0, Eigen::Vector2d::Zero(), M_PI / 2, 0.25, wallAt(0.28),
                               params)
            .speed == 0.4);
  // Disabled, the layer changes nothing.
  robots::SafetyParams off;
  off.enabled = false;
  CHECK(robots::safeUgvCommand(0.6, 0.0, Eigen::Vector2d::Zero(), 0.0, 0.25, wallAt(0.3), off)
            .speed == 0.6);
}

TEST_CASE("a UGV stops for another robot's hull ahead, reversing included") {
  const robots::SafetyParams params;
  const std::vector<robots::Obstacle> robot{{Eigen::Vector2d(-0.75, 0.0), 0.25 + 0.2}};
  CHECK(robots::safeUgvCommand(-0.2, 0.0, Eigen::Vector2d::Zero(), 0.0, 0.25, robot, params)
            .stopped);
  CHECK(robots::safeUgvCommand(0.2, 0.0, Eigen::Vector2d::Zero(), 0.0, 0.25, robot, params)
            .speed == 0.2);
}

TEST_CASE("a MAV's velocity towards a sonar echo is capped by the gap, along the wall it is free") {
  const robots::SafetyParams params;
  const std::vector<double> ranges{0.5, 5.0, 5.0, 5.0};
  const std::vector<double> bearings{0.0, M_PI / 2, M_PI, -M_PI / 2};
  const double width = 30.0 * M_PI / 180.0;
  const auto limits = robots::mavVelocityLimits(ranges, bearings, 5.0, width, {},
                                                Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(),
                                                0.26, 0.0, params);
  // One echo caps five directions across its 30 degree beam: the axis, the edges, between.
  REQUIRE(limits.size() == 5);
  // gap 0.5 - 0.26 - 0.12 = 0.12 m; at 1.2/s: 0.144 m/s towards the wall at most.
  for (const auto& limit : limits) CHECK(limit.max_speed == Approx(0.144));
  const Eigen::Vector2d capped = robots::applyVelocityLimits(Eigen::Vector2d(1.0, 0.0), limits);
  CHECK(capped.x() <= 0.144 + 1e-9);
  for (const auto& limit : limits) CHECK(capped.dot(limit.direction) <= 0.144 + 1e-9);
  // Along the wall at 0.5 m/s: its component towards the beam's edge (15 degrees) is 0.13 m/s,
  // within the cap: free.
  const Eigen::Vector2d along = robots::applyVelocityLimits(Eigen::Vector2d(0.0, 0.5), limits);
  CHECK(along.x() == Approx(0.0));
  CHECK(along.y() == Approx(0.5));
  // An obstacle at the beam's edge: flying straight at it (15 degrees off the axis) is capped
  // as hard as flying along the axis.
  const Eigen::Vector2d edge(std::cos(width / 2), std::sin(width / 2));
  CHECK(robots::applyVelocityLimits(edge, limits).dot(edge) <= 0.144 + 1e-9);
  // Uncertainty grows the margin: a MAV that has flown far since its fix stays further off.
  const auto uncertain = robots::mavVelocityLimits(ranges, bearings, 5.0, width, {},
                                                   Eigen::Vector2d::Zero(),
                                                   Eigen::Vector2d::Zero(), 0.26, 0.1, params);
  CHECK(uncertain[0].max_speed < limits[0].max_speed);
  // Too close: it is asked to back away.
  const auto close = robots::mavVelocityLimits({0.3}, {0.0}, 5.0, width, {},
                                               Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(),
                                               0.26, 0.0, params);
  CHECK(robots::applyVelocityLimits(Eigen::Vector2d::Zero(), close).x() < 0.0);
}

TEST_CASE("two MAVs flying at each other are capped towards each other") {
  const robots::SafetyParams params;
  const std::vector<robots::Obstacle> other{{Eigen::Vector2d(1.2, 0.0), 0.26}};
  const auto limits = robots::mavVelocityLimits({}, {}, 5.0, 0.0, other, Eigen::Vector2d::Zero(),
                                                Eigen::Vector2d(1.0, 0.0), 0.26, 0.0, params);
  REQUIRE(limits.size() == 1);
  const Eigen::Vector2d capped = robots::applyVelocityLimits(Eigen::Vector2d(1.0, 0.0), limits);
  CHECK(capped.x() == Approx(1.2 * (1.2 - 0.26 - 0.26 - 0.12 - 0.2 - 0.15)));
}
