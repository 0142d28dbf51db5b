#include "robots/safety.hpp"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <random>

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

TEST_CASE(
    "a ring's blind sectors lie between its beams, and mapped points there cap without "
    "pushing") {
  // Eight beams 30 degrees wide about 0, 45, ..., 315 degrees: gaps of 15 degrees between them.
  std::vector<double> bearings;
  for (int k = 0; k < 8; ++k) bearings.push_back(k * M_PI / 4.0);
  const double width = 30.0 * M_PI / 180.0;
  const auto caps = robots::sonarCapDirections(bearings, width);
  auto at = [](double degrees) {
    return Eigen::Vector2d(std::cos(degrees * M_PI / 180.0), std::sin(degrees * M_PI / 180.0));
  };
  CHECK_FALSE(robots::inBlindSector(at(0.0), caps, width));
  CHECK_FALSE(robots::inBlindSector(at(14.0), caps, width));
  CHECK(robots::inBlindSector(at(22.5), caps, width));
  CHECK(robots::inBlindSector(0.4 * at(-67.5), caps, width));
  CHECK_FALSE(robots::inBlindSector(at(31.0), caps, width));
  CHECK_FALSE(robots::inBlindSector(at(22.5), {}, width));  // no reading: nothing is known
  // A mapped point 0.5 m ahead caps the approach to it by its gap; one inside the margin only
  // stops the approach (it never pushes the MAV back).
  const robots::SafetyParams params;
  const std::vector<double> no_echo(8, 5.0);
  const auto ahead = robots::mavVelocityLimits(no_echo, caps, 5.0, {}, Eigen::Vector2d::Zero(),
                                               Eigen::Vector2d::Zero(), 0.26, 0.0, params,
                                               {Eigen::Vector2d(0.5, 0.0)});
  REQUIRE(ahead.size() == 1);
  CHECK(ahead[0].max_speed == Approx(1.2 * (0.5 - 0.26 - 0.12)));
  const auto inside = robots::mavVelocityLimits(no_echo, caps, 5.0, {}, Eigen::Vector2d::Zero(),
                                                Eigen::Vector2d::Zero(), 0.26, 0.0, params,
                                                {Eigen::Vector2d(0.3, 0.0)});
  REQUIRE(inside.size() == 1);
  CHECK(inside[0].max_speed == 0.0);
}

TEST_CASE(
    "mapped cells of a wall the MAV is inside its margin of stop it moving at the wall, not "
    "along it") {
  // A wall's cells 0.3 m east of the MAV (inside hull 0.26 + margin 0.12), every 5 cm from 1 m
  // south to 1 m north: those at oblique bearings must not hold it in place.
  const robots::SafetyParams params;
  std::vector<Eigen::Vector2d> wall;
  for (int k = -20; k <= 20; ++k) wall.emplace_back(0.3, 0.05 * k);
  const auto limits = robots::mavVelocityLimits({}, {}, 5.0, {}, Eigen::Vector2d::Zero(),
                                                Eigen::Vector2d::Zero(), 0.26, 0.0, params, wall);
  // Along the wall (north, south): unchanged; straight at it: stopped; slanting at it: slides
  // along it; away: unchanged.
  for (const double north : {1.0, -1.0}) {
    const Eigen::Vector2d along = robots::applyVelocityLimits(Eigen::Vector2d(0.0, north), limits);
    CHECK(along.x() == Approx(0.0).margin(1e-12));
    CHECK(along.y() == Approx(north));
  }
  CHECK(robots::applyVelocityLimits(Eigen::Vector2d(1.0, 0.0), limits).norm() ==
        Approx(0.0).margin(1e-9));
  const Eigen::Vector2d slanting = robots::applyVelocityLimits(Eigen::Vector2d(0.5, 0.5), limits);
  CHECK(slanting.x() <= 1e-9);
  CHECK(slanting.y() > 0.2);
  CHECK(robots::applyVelocityLimits(Eigen::Vector2d(-1.0, 0.3), limits)
            .isApprox(Eigen::Vector2d(-1.0, 0.3)));
  // In a corner, inside its margin of a south wall too (0.3 m off): it may still leave along
  // either wall, and it may move at neither.
  std::vector<Eigen::Vector2d> corner;
  for (int k = -6; k <= 20; ++k) corner.emplace_back(0.3, 0.05 * k);
  for (int k = -20; k < 6; ++k) corner.emplace_back(0.05 * k, -0.3);
  const auto in_corner = robots::mavVelocityLimits(
      {}, {}, 5.0, {}, Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), 0.26, 0.0, params, corner);
  CHECK(robots::applyVelocityLimits(Eigen::Vector2d(0.0, 1.0), in_corner)
            .isApprox(Eigen::Vector2d(0.0, 1.0)));
  CHECK(robots::applyVelocityLimits(Eigen::Vector2d(-1.0, 0.0), in_corner)
            .isApprox(Eigen::Vector2d(-1.0, 0.0)));
  CHECK(robots::applyVelocityLimits(Eigen::Vector2d(0.7, -0.7), in_corner).norm() ==
        Approx(0.0).margin(1e-9));
  // A post in front of the line of a nearer wall cell the MAV is inside its margin of, 40
  // degrees off it, still caps the approach to itself (left out, the MAV would slide along the
  // wall's cap into it).
  const Eigen::Vector2d post =
      0.42 * Eigen::Vector2d(std::cos(40.0 * M_PI / 180.0), std::sin(40.0 * M_PI / 180.0));
  const auto with_post =
      robots::mavVelocityLimits({}, {}, 5.0, {}, Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(),
                                0.26, 0.0, params, {Eigen::Vector2d(0.35, 0.0), post});
  REQUIRE(with_post.size() == 2);
  CHECK(robots::applyVelocityLimits(post.normalized(), with_post).dot(post.normalized()) <=
        1.2 * (0.42 - 0.26 - 0.12) + 1e-9);
  // Outside its margin of every cell (a wall 0.5 m off), every cell caps.
  std::vector<Eigen::Vector2d> far_wall;
  for (int k = -20; k <= 20; ++k) far_wall.emplace_back(0.5, 0.05 * k);
  CHECK(robots::mavVelocityLimits({}, {}, 5.0, {}, Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(),
                                  0.26, 0.0, params, far_wall)
            .size() == far_wall.size());
}

namespace {

// The dynamic window written plainly (every obstacle, every step, no index or bounds): what the
// indexed safeUgvCommand must reproduce exactly.
robots::SafeDrive plainSafeUgvCommand(double speed, double turn_rate,
                                      const Eigen::Vector2d& position, double yaw, double radius,
                                      const std::vector<robots::Obstacle>& obstacles,
                                      const robots::SafetyParams& params, double max_turn_rate) {
  robots::SafeDrive drive{speed, turn_rate, false};
  if (!params.enabled || speed == 0.0) return drive;
  const double full = std::abs(speed);
  const double reach = full * params.reaction_time + full * full / (2.0 * params.ugv_deceleration) +
                       radius + params.ugv_margin + 0.1;
  std::vector<const robots::Obstacle*> near;
  for (const robots::Obstacle& obstacle : obstacles) {
    if ((obstacle.centre - position).norm() - obstacle.radius <= reach) near.push_back(&obstacle);
  }
  if (near.empty()) return drive;
  auto clearance = [&](const Eigen::Vector2d& point) {
    double best = std::numeric_limits<double>::infinity();
    for (const robots::Obstacle* obstacle : near)
      best = std::min(best, (point - obstacle->centre).norm() - obstacle->radius - radius);
    return best;
  };
  const double now = clearance(position);
  auto admissible = [&](double v, double w) {
    const double stop =
        std::abs(v) * params.reaction_time + v * v / (2.0 * params.ugv_deceleration) + 0.02;
    const int steps = std::max(1, static_cast<int>(std::ceil(stop / 0.025)));
    const double dt = stop / steps / std::abs(v);
    Eigen::Vector2d point = position;
    double heading = yaw;
    for (int k = 0; k < steps; ++k) {
      point += v * dt * Eigen::Vector2d(std::cos(heading), std::sin(heading));
      heading += w * dt;
      const double c = clearance(point);
      if (c < params.ugv_margin && c < now - 1e-3) return false;
    }
    return true;
  };
  for (const double fraction : {1.0, 0.7, 0.45, 0.25}) {
    if (admissible(speed * fraction, turn_rate)) {
      drive.speed = speed * fraction;
      return drive;
    }
  }
  const robots::Obstacle* nearest = near.front();
  for (const robots::Obstacle* obstacle : near) {
    if ((obstacle->centre - position).norm() - obstacle->radius <
        (nearest->centre - position).norm() - nearest->radius)
      nearest = obstacle;
  }
  const Eigen::Vector2d offset_to = nearest->centre - position;
  const double side = std::cos(yaw) * offset_to.y() - std::sin(yaw) * offset_to.x();
  const double away = side > 0.0 ? -1.0 : 1.0;
  if (speed > 0.0) {
    for (const double magnitude : {0.3, 0.6, 0.9}) {
      const double w = std::clamp(turn_rate + away * magnitude, -max_turn_rate, max_turn_rate);
      if (w == turn_rate) continue;
      for (const double fraction : {0.7, 0.45, 0.25}) {
        if (admissible(speed * fraction, w)) {
          drive.speed = speed * fraction;
          drive.turn_rate = w;
          return drive;
        }
      }
    }
  }
  if (admissible(speed * 0.12, turn_rate)) {
    drive.speed = speed * 0.12;
    return drive;
  }
  drive.speed = 0.0;
  drive.turn_rate = speed > 0.0 ? away * 0.5 * max_turn_rate : 0.0;
  drive.stopped = true;
  return drive;
}

}  // namespace

TEST_CASE("the indexed dynamic window decides exactly as the plain one over every obstacle") {
  std::mt19937 engine(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const robots::SafetyParams params;
  int held = 0, turned = 0, slowed = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    // Walls of noisy points at random places round the robot (some within its margin), repeated
    // as a robot's recent scans repeat them, some exactly; and a few robot hulls.
    std::vector<std::vector<robots::Obstacle>> lists(1 + trial % 3);
    const Eigen::Vector2d position(20.0 * unit(engine) - 10.0, 20.0 * unit(engine) - 10.0);
    for (int wall = 0; wall < 3; ++wall) {
      const double angle = 2.0 * M_PI * unit(engine), distance = 0.2 + 1.2 * unit(engine);
      const Eigen::Vector2d normal(std::cos(angle), std::sin(angle)),
          along(-normal.y(), normal.x());
      for (int scan = 0; scan < 4; ++scan) {
        auto& list = lists[static_cast<std::size_t>(scan) % lists.size()];
        for (double s = -1.5; s <= 1.5; s += 0.03) {
          const double noise = scan == 3 ? 0.0 : 0.01 * (unit(engine) - 0.5);
          list.push_back({position + (distance + noise) * normal + s * along, 0.0});
        }
      }
    }
    for (int robot = 0; robot < 2; ++robot) {
      const double angle = 2.0 * M_PI * unit(engine);
      lists.front().push_back(
          {position + (0.4 + unit(engine)) * Eigen::Vector2d(std::cos(angle), std::sin(angle)),
           0.25 + 0.2 * unit(engine)});
    }
    std::vector<robots::Obstacle> all;
    std::vector<robots::ObstacleIndex> indexes;
    for (const auto& list : lists) {
      all.insert(all.end(), list.begin(), list.end());
      indexes.emplace_back(list);
    }
    std::vector<const robots::ObstacleIndex*> sets;
    for (const auto& index : indexes) sets.push_back(&index);
    const double speed = unit(engine) < 0.2 ? -0.2 : 0.1 + 0.5 * unit(engine);
    const double turn_rate = 3.0 * unit(engine) - 1.5, yaw = 2.0 * M_PI * unit(engine);
    const robots::SafeDrive plain =
        plainSafeUgvCommand(speed, turn_rate, position, yaw, 0.25, all, params, 1.5);
    const robots::SafeDrive indexed =
        robots::safeUgvCommand(speed, turn_rate, position, yaw, 0.25, sets, params, 1.5);
    REQUIRE(indexed.speed == plain.speed);
    REQUIRE(indexed.turn_rate == plain.turn_rate);
    REQUIRE(indexed.stopped == plain.stopped);
    held += plain.stopped;
    turned += !plain.stopped && plain.turn_rate != turn_rate;
    slowed += !plain.stopped && plain.speed != speed;
  }
  // The trials reach every branch of the window.
  CHECK(held > 50);
  CHECK(turned > 8);
  CHECK(slowed > 50);
}
