#include "world/world.hpp"

#include <btBulletDynamicsCommon.h>

#include <catch2/catch.hpp>

namespace world = ugvmav::world;

namespace {

const std::string kScene = R"(name: physics
world:
  size: [6, 4]
  walls:
    - [[3, 0], [3, 2]]
  objects:
    - {type: desk, center: [1.5, 3.0], size: [1.0, 0.6], height: 0.75}
    - {type: desk, center: [4.5, 3.0], size: [1.2, 0.6], height: 0.72, legs: true}
    - {type: cylinder, center: [5.3, 1.0], radius: 0.2, height: 0.9}
robots: [{name: u, type: ugv, pose: [1, 1, 0]}]
)";

// Drops a sphere of radius 0.1 m from 1.5 m at (x, y) and returns its height after 2 s.
double restingHeight(world::World& world, double x, double y) {
  btSphereShape shape(0.1f);
  btVector3 inertia(0, 0, 0);
  shape.calculateLocalInertia(1.0f, inertia);
  btTransform start;
  start.setIdentity();
  start.setOrigin(btVector3(static_cast<btScalar>(x), static_cast<btScalar>(y), 1.5f));
  btDefaultMotionState motion(start);
  btRigidBody body(btRigidBody::btRigidBodyConstructionInfo(1.0f, &motion, &shape, inertia));
  body.setActivationState(DISABLE_DEACTIVATION);
  world.dynamics().addRigidBody(&body);
  world.step(400);
  const double z = body.getWorldTransform().getOrigin().z();
  world.dynamics().removeRigidBody(&body);
  return z;
}

// Distance along a ray from `from` towards `to` to the first static hit, or -1.
double rayDistance(world::World& world, const btVector3& from, const btVector3& to) {
  btCollisionWorld::ClosestRayResultCallback callback(from, to);
  world.dynamics().rayTest(from, to, callback);
  if (!callback.hasHit()) return -1.0;
  return (callback.m_hitPointWorld - from).length();
}

}  // namespace

TEST_CASE("the Bullet world holds the floor, the walls and every object part") {
  world::World world(world::parseScene(kScene, "physics.yaml", "."));
  // floor + 4 outer walls + 1 inner wall + desk + table (top and 4 legs) + cylinder
  CHECK(world.staticObjectCount() == 1 + 4 + 1 + 1 + 5 + 1);
  CHECK(world.solids().size() == 12);
  world.step(200);
  CHECK(world.simTime() == 1.0);
  CHECK(world.stepCount() == 200);
}

TEST_CASE("bodies fall onto the floor and onto desk tops") {
  world::World world(world::parseScene(kScene, "physics.yaml", "."));
  CHECK(restingHeight(world, 2.0, 1.0) == Approx(0.1).margin(0.01));
  CHECK(restingHeight(world, 1.5, 3.0) == Approx(0.85).margin(0.01));
  CHECK(restingHeight(world, 4.5, 3.0) == Approx(0.82).margin(0.01));
  CHECK(restingHeight(world, 5.3, 1.0) == Approx(1.0).margin(0.01));
}

TEST_CASE("rays hit walls at their faces and pass under a table between its legs") {
  world::World world(world::parseScene(kScene, "physics.yaml", "."));
  // From (1, 1, 0.3) east: the inner wall's west face is at x = 2.95.
  CHECK(rayDistance(world, btVector3(1, 1, 0.3f), btVector3(10, 1, 0.3f)) ==
        Approx(1.95).margin(0.005));
  // From (1, 1, 0.3) west: the outer wall's inner face is at x = 0.
  CHECK(rayDistance(world, btVector3(1, 1, 0.3f), btVector3(-10, 1, 0.3f)) ==
        Approx(1.0).margin(0.005));
  // At laser height under the table, between its legs, to the north outer wall at y = 4.
  CHECK(rayDistance(world, btVector3(4.5f, 2.0f, 0.3f), btVector3(4.5f, 10.0f, 0.3f)) ==
        Approx(2.0).margin(0.005));
  // The solid desk blocks the same ray at x = 1.5: its south face is at y = 2.7.
  CHECK(rayDistance(world, btVector3(1.5f, 2.0f, 0.3f), btVector3(1.5f, 10.0f, 0.3f)) ==
        Approx(0.7).margin(0.005));
  // Looking down onto the table top from 1.5 m.
  CHECK(rayDistance(world, btVector3(4.5f, 3.0f, 1.5f), btVector3(4.5f, 3.0f, -1.0f)) ==
        Approx(1.5 - 0.72).margin(0.005));
}

TEST_CASE("physics parameters are validated") {
  world::WorldParams params;
  params.physics_rate = 0.0;
  CHECK_THROWS_WITH(params.validate(), Catch::Contains("physics_rate"));
}
