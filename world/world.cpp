#include "world/world.hpp"

#include <btBulletDynamicsCommon.h>
#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

namespace ugvmav::world {

void WorldParams::validate() const {
  if (!std::isfinite(physics_rate) || physics_rate < 10.0 || physics_rate > 10000.0) {
    throw std::invalid_argument(
        fmt::format("world: physics_rate must lie in [10, 10000] Hz ({})", physics_rate));
  }
  if (!std::isfinite(gravity) || gravity < 0.0) {
    throw std::invalid_argument(
        fmt::format("world: gravity must be a non-negative acceleration in m/s² ({})", gravity));
  }
}

struct World::Bullet {
  btDefaultCollisionConfiguration configuration;
  btCollisionDispatcher dispatcher{&configuration};
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btDiscreteDynamicsWorld dynamics{&dispatcher, &broadphase, &solver, &configuration};
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btDefaultMotionState>> motion_states;
  std::vector<std::unique_ptr<btRigidBody>> bodies;

  ~Bullet() {
    for (auto& body : bodies) dynamics.removeRigidBody(body.get());
  }

  void addStatic(std::unique_ptr<btCollisionShape> shape, const btTransform& transform,
                 BodyKind kind, int index) {
    auto motion_state = std::make_unique<btDefaultMotionState>(transform);
    btRigidBody::btRigidBodyConstructionInfo info(0.0, motion_state.get(), shape.get());
    info.m_friction = 0.8;
    auto body = std::make_unique<btRigidBody>(info);
    body->setUserIndex(static_cast<int>(kind));
    body->setUserIndex2(index);
    dynamics.addRigidBody(body.get());
    shapes.push_back(std::move(shape));
    motion_states.push_back(std::move(motion_state));
    bodies.push_back(std::move(body));
  }
};

World::World(const Scene& scene, const WorldParams& params)
    : scene_(scene),
      params_(params),
      solids_(sceneSolids(scene)),
      bullet_(std::make_unique<Bullet>()) {
  params_.validate();
  bullet_->dynamics.setGravity(btVector3(0, 0, static_cast<btScalar>(-params_.gravity)));
  // Floor: a slab whose top is z = 0, one wall thickness wider than the world on every side.
  const Eigen::Vector2d middle = 0.5 * (scene.bounds_min + scene.bounds_max);
  const Eigen::Vector2d half =
      0.5 * scene.size() + Eigen::Vector2d::Constant(scene.wall_thickness + 1.0);
  constexpr double kFloorHalfThickness = 0.5;
  btTransform floor_transform;
  floor_transform.setIdentity();
  floor_transform.setOrigin(btVector3(middle.x(), middle.y(), -kFloorHalfThickness));
  bullet_->addStatic(
      std::make_unique<btBoxShape>(btVector3(half.x(), half.y(), kFloorHalfThickness)),
      floor_transform, BodyKind::Floor, -1);
  for (std::size_t i = 0; i < solids_.size(); ++i) {
    const Solid& solid = solids_[i];
    const double half_height = 0.5 * (solid.z_max - solid.z_min);
    btTransform transform;
    transform.setIdentity();
    transform.setOrigin(btVector3(solid.center.x(), solid.center.y(), solid.z_min + half_height));
    std::unique_ptr<btCollisionShape> shape;
    if (solid.shape == SolidShape::Cylinder) {
      shape =
          std::make_unique<btCylinderShapeZ>(btVector3(solid.radius, solid.radius, half_height));
    } else {
      transform.setRotation(btQuaternion(btVector3(0, 0, 1), static_cast<btScalar>(solid.yaw)));
      shape = std::make_unique<btBoxShape>(
          btVector3(solid.half_size.x(), solid.half_size.y(), half_height));
    }
    bullet_->addStatic(std::move(shape), transform, BodyKind::StaticSolid, static_cast<int>(i));
  }
}

World::~World() = default;

btDiscreteDynamicsWorld& World::dynamics() { return bullet_->dynamics; }

int World::staticObjectCount() const { return static_cast<int>(bullet_->bodies.size()); }

void World::step(int steps) {
  const btScalar fixed_step = static_cast<btScalar>(1.0 / params_.physics_rate);
  for (int i = 0; i < steps; ++i) {
    bullet_->dynamics.stepSimulation(fixed_step, 1, fixed_step);
    ++step_count_;
  }
}

double World::simTime() const { return static_cast<double>(step_count_) / params_.physics_rate; }

}  // namespace ugvmav::world
