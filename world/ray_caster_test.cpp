#include "world/ray_caster.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "world/scene.hpp"

namespace world = ugvmav::world;

namespace {

const std::vector<world::RayCasterBackend> kBackends = [] {
  std::vector<world::RayCasterBackend> backends = {world::RayCasterBackend::Bullet};
  if (world::embreeAvailable()) backends.push_back(world::RayCasterBackend::Embree);
  return backends;
}();

const std::string kRoom = R"(name: room
world:
  size: [6, 4]
  walls:
    - [[3, 0], [3, 2]]
  objects:
    - {type: desk, center: [4.5, 3.0], size: [1.2, 0.6], height: 0.72, legs: true}
robots:
  - {name: u1, type: ugv, pose: [1, 1, 0]}
  - {name: u2, type: ugv, pose: [1, 3, 0]}
)";

world::Ray ray(Eigen::Vector3f origin, Eigen::Vector3f direction, float range_max = 20.0f) {
  world::Ray r;
  r.origin = origin;
  r.direction = direction.normalized();
  r.range_max = range_max;
  return r;
}

// Robot bodies at the scene's start poses: UGVs on the floor, MAVs at flight altitude.
std::vector<world::RobotBody> startBodies(const world::Scene& scene) {
  std::vector<world::RobotBody> bodies;
  for (const world::RobotSpec& robot : scene.robots) {
    world::RobotBody body;
    body.position = robot.position;
    body.yaw = robot.yaw;
    body.radius = world::defaultFootprintRadius(robot.type);
    body.z_min = robot.type == world::RobotType::Ugv ? 0.0 : 1.45;
    body.z_max = robot.type == world::RobotType::Ugv ? 0.4 : 1.55;
    bodies.push_back(body);
  }
  return bodies;
}

}  // namespace

TEST_CASE("both backends agree on 10,000 random rays in every shipped scene") {
  REQUIRE(world::embreeAvailable());
  for (const char* name : {"office_1", "office_2", "office_3", "eb_room_with_corner"}) {
    DYNAMIC_SECTION(name) {
      const world::Scene scene = world::loadScene(std::filesystem::path(UGVMAV_SOURCE_DIR) /
                                                  "assets/scenes" / (std::string(name) + ".yaml"));
      auto bullet = world::makeRayCaster(world::RayCasterBackend::Bullet, scene);
      auto embree = world::makeRayCaster(world::RayCasterBackend::Embree, scene);
      const auto bodies = startBodies(scene);
      bullet->setRobotBodies(bodies);
      embree->setRobotBodies(bodies);
      std::mt19937_64 random(12345);
      std::uniform_real_distribution<float> x(static_cast<float>(scene.bounds_min.x()),
                                              static_cast<float>(scene.bounds_max.x()));
      std::uniform_real_distribution<float> y(static_cast<float>(scene.bounds_min.y()),
                                              static_cast<float>(scene.bounds_max.y()));
      std::uniform_real_distribution<float> z(0.05f, 2.45f);
      std::normal_distribution<float> gaussian;
      std::vector<world::Ray> rays;
      for (int i = 0; i < 10000; ++i) {
        Eigen::Vector3f direction(gaussian(random), gaussian(random), gaussian(random));
        rays.push_back(ray({x(random), y(random), z(random)}, direction, 30.0f));
      }
      std::vector<world::RayHit> a, b;
      bullet->cast(rays, a);
      embree->cast(rays, b);
      int hits = 0, robot_hits = 0, disagreements = 0;
      for (std::size_t i = 0; i < rays.size(); ++i) {
        const bool same =
            a[i].kind == b[i].kind &&
            (a[i].kind == world::HitKind::Miss || std::abs(a[i].range - b[i].range) <= 1e-3f) &&
            (a[i].kind != world::HitKind::Robot || a[i].index == b[i].index);
        if (!same) {
          ++disagreements;
          UNSCOPED_INFO("ray " << i << ": bullet kind " << int(a[i].kind) << " range " << a[i].range
                               << ", embree kind " << int(b[i].kind) << " range " << b[i].range);
        }
        hits += a[i].kind != world::HitKind::Miss;
        robot_hits += a[i].kind == world::HitKind::Robot;
      }
      CHECK(disagreements == 0);
      CHECK(hits > 5000);  // upward rays escape through the open ceiling
      CHECK(robot_hits > 0);
    }
  }
}

TEST_CASE("rays report the exact distance, point, normal and what they hit") {
  const world::Scene scene = world::parseScene(kRoom, "room.yaml", ".");
  for (const auto backend : kBackends) {
    DYNAMIC_SECTION(world::toString(backend)) {
      auto caster = world::makeRayCaster(backend, scene);
      std::vector<world::Ray> rays = {
          ray({1, 1, 0.3f}, {1, 0, 0}),       // to the inner wall's west face at x = 2.95
          ray({1, 1, 0.3f}, {-1, 0, 0}),      // to the outer wall at x = 0
          ray({4.5f, 2, 0.3f}, {0, 1, 0}),    // under the table between its legs, to y = 4
          ray({4.5f, 3, 1.5f}, {0, 0, -1}),   // down onto the table top at 0.72 m
          ray({1, 1, 0.3f}, {0, 0, 1}),       // up: no ceiling
          ray({1, 1, 0.3f}, {1, 0, 0}, 1.0f)  // too short to reach the wall
      };
      std::vector<world::RayHit> hits;
      caster->cast(rays, hits);
      REQUIRE(hits.size() == rays.size());
      CHECK(hits[0].kind == world::HitKind::Static);
      CHECK(hits[0].range == Approx(1.95).margin(1e-5));
      CHECK(hits[0].point.x() == Approx(2.95).margin(1e-5));
      CHECK(hits[0].normal.x() == Approx(-1.0).margin(1e-5));
      CHECK(hits[0].index == 4);  // sceneSolids: 4 outer walls, then the inner wall
      CHECK(hits[1].range == Approx(1.0).margin(1e-5));
      CHECK(hits[2].range == Approx(2.0).margin(1e-5));
      CHECK(hits[3].range == Approx(1.5 - 0.72).margin(1e-5));
      CHECK(hits[3].normal.z() == Approx(1.0).margin(1e-5));
      CHECK(hits[4].kind == world::HitKind::Miss);
      CHECK(hits[5].kind == world::HitKind::Miss);
      // Straight down onto the floor: index -1.
      caster->cast({ray({2, 3, 1}, {0, 0, -1})}, hits);
      CHECK(hits[0].index == -1);
      CHECK(hits[0].range == Approx(1.0).margin(1e-5));
    }
  }
}

TEST_CASE("robots see each other, skip their own body and move") {
  const world::Scene scene = world::parseScene(kRoom, "room.yaml", ".");
  for (const auto backend : kBackends) {
    DYNAMIC_SECTION(world::toString(backend)) {
      auto caster = world::makeRayCaster(backend, scene);
      caster->setRobotBodies(startBodies(scene));
      // From inside u1's body (at 1, 1) north towards u2 (at 1, 3, radius 0.25).
      const std::vector<world::Ray> rays = {ray({1, 1, 0.2f}, {0, 1, 0})};
      std::vector<world::RayHit> hits;
      caster->cast(rays, hits);
      CHECK(hits[0].kind == world::HitKind::Robot);
      CHECK(hits[0].index == 0);  // its own body first
      caster->cast(rays, hits, 0);
      CHECK(hits[0].kind == world::HitKind::Robot);
      CHECK(hits[0].index == 1);
      CHECK(hits[0].range == Approx(1.75).margin(1e-3));
      caster->cast(rays, hits, 1);
      CHECK(hits[0].index == 0);
      // u2 moves away east: the ray now reaches the north wall.
      auto bodies = startBodies(scene);
      bodies[1].position = Eigen::Vector2d(2.0, 3.0);
      caster->setRobotBodies(bodies);
      caster->cast(rays, hits, 0);
      CHECK(hits[0].kind == world::HitKind::Static);
      CHECK(hits[0].range == Approx(3.0).margin(1e-5));
      // Rays pass over a UGV body (0.4 m high).
      caster->cast({ray({1, 2, 0.5f}, {0, 1, 0})}, hits);
      CHECK(hits[0].kind == world::HitKind::Static);
    }
  }
}

TEST_CASE("backend names parse") {
  CHECK(world::parseRayCasterBackend("bullet") == world::RayCasterBackend::Bullet);
  CHECK_THROWS_WITH(world::parseRayCasterBackend("optix"), Catch::Contains("bullet or embree"));
  CHECK(world::toString(world::defaultRayCasterBackend()) ==
        (world::embreeAvailable() ? "embree" : "bullet"));
}
