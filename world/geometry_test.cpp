#include "world/geometry.hpp"

#include <catch2/catch.hpp>

namespace world = ugvmav::world;

TEST_CASE("distance to a solid's surface from outside, inside and above, box and cylinder") {
  world::Solid box;
  box.shape = world::SolidShape::Box;
  box.center = {1.0, 2.0};
  box.yaw = M_PI / 2;  // its x axis along the world's y
  box.half_size = {1.0, 0.5};
  box.z_min = 0.0;
  box.z_max = 0.75;
  CHECK(box.surfaceDistance({1.0, 2.0, 1.0}) == Approx(0.25));  // above the top
  CHECK(box.surfaceDistance({1.0, 2.0, 0.7}) == Approx(0.05));  // inside, under the top
  CHECK(box.surfaceDistance({1.0, 3.3, 0.3}) == Approx(0.3));   // beyond the long side
  CHECK(box.surfaceDistance({1.8, 2.0, 0.3}) == Approx(0.3));   // beyond the short side
  CHECK(box.surfaceDistance({1.8, 3.3, 1.15}) == Approx(std::sqrt(0.09 + 0.09 + 0.16)));
  world::Solid cylinder;
  cylinder.shape = world::SolidShape::Cylinder;
  cylinder.center = {0.0, 0.0};
  cylinder.radius = 0.5;
  cylinder.z_max = 1.0;
  CHECK(cylinder.surfaceDistance({1.0, 0.0, 0.5}) == Approx(0.5));
  CHECK(cylinder.surfaceDistance({0.0, 0.3, 0.5}) == Approx(0.2));
  CHECK(cylinder.surfaceDistance({0.0, 0.0, 1.5}) == Approx(0.5));
  // The floor counts as a surface.
  CHECK(world::distanceToSurfaces({box, cylinder}, {5.0, 5.0, 0.02}) == Approx(0.02));
  CHECK(world::distanceToSurfaces({box, cylinder}, {1.0, 2.0, 0.9}) == Approx(0.15));
}

TEST_CASE("a start is blocked by a solid below the robot's body top within its grown footprint") {
  // Robots start on the floor: a MAV too, so a table top above it does not block it either.
  world::Solid wall;
  wall.center = {0.0, 0.0};
  wall.half_size = {2.0, 0.05};  // along x, its face at y = 0.05
  wall.z_max = 2.5;
  world::Solid top = wall;  // a table top above a UGV's body
  top.center = {0.0, 5.0};
  top.half_size = {1.0, 0.5};
  top.z_min = 0.7;
  top.z_max = 0.74;
  const std::vector<world::Solid> solids = {wall, top};
  const double radius = world::defaultFootprintRadius(world::RobotType::Ugv);
  const Eigen::Vector2d beside(0.0, 0.05 + radius + 0.05);  // 5 cm clear of the wall
  CHECK(world::solidAtStart(solids, beside, world::RobotType::Ugv) == nullptr);
  CHECK(world::solidAtStart(solids, beside, world::RobotType::Ugv, 0.1) == &solids[0]);
  CHECK(world::solidAtStart(solids, {0.0, 0.05 + radius - 0.01}, world::RobotType::Ugv) ==
        &solids[0]);
  CHECK(world::solidAtStart(solids, {0.0, 5.0}, world::RobotType::Ugv) == nullptr);
  CHECK(world::solidAtStart(solids, {0.0, 5.0}, world::RobotType::Mav) == nullptr);
  CHECK(world::solidAtStart(solids, {1.0, 0.1}, world::RobotType::Mav) == &solids[0]);
}

TEST_CASE("a convex quadrilateral holds its inside and edges, in either corner order") {
  std::array<Eigen::Vector2d, 4> quad = {Eigen::Vector2d(0, 0), Eigen::Vector2d(0, 1),
                                         Eigen::Vector2d(2, 1),
                                         Eigen::Vector2d(2, 0)};  // clockwise
  world::makeCounterClockwise(quad);
  CHECK(quad[0] == Eigen::Vector2d(2, 0));
  CHECK(world::convexQuadContains(quad, {1.0, 0.5}));
  CHECK(world::convexQuadContains(quad, {2.0, 0.5}));  // on an edge
  CHECK_FALSE(world::convexQuadContains(quad, {2.1, 0.5}));
  CHECK_FALSE(world::convexQuadContains(quad, {1.0, -0.01}));
  world::makeCounterClockwise(quad);  // already counter-clockwise: unchanged
  CHECK(quad[0] == Eigen::Vector2d(2, 0));
}
