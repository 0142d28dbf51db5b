#include "robots/cylinder_body.hpp"
#include "world/numeric.hpp"

#include <btBulletDynamicsCommon.h>

#include <cmath>

namespace ugvmav::robots {

CylinderBody::CylinderBody(world::World& world, double radius, double height, double mass,
                           double friction, const Eigen::Vector2d& position, double yaw,
                           int robot_index)
    : world_(world) {
  const auto half_height = static_cast<btScalar>(0.5 * height);
  const auto r = static_cast<btScalar>(radius);
  shape_ = std::make_unique<btCylinderShapeZ>(btVector3(r, r, half_height));
  btTransform start;
  start.setIdentity();
  start.setOrigin(btVector3(static_cast<btScalar>(position.x()),
                            static_cast<btScalar>(position.y()), half_height));
  start.setRotation(btQuaternion(btVector3(0, 0, 1), static_cast<btScalar>(yaw)));
  motion_state_ = std::make_unique<btDefaultMotionState>(start);
  btVector3 inertia(0, 0, 0);
  shape_->calculateLocalInertia(static_cast<btScalar>(mass), inertia);
  inertia_ = Eigen::Vector3d(inertia.x(), inertia.y(), inertia.z());
  btRigidBody::btRigidBodyConstructionInfo info(static_cast<btScalar>(mass), motion_state_.get(),
                                                shape_.get(), inertia);
  info.m_friction = static_cast<btScalar>(friction);
  info.m_restitution = 0.0f;
  body_ = std::make_unique<btRigidBody>(info);
  body_->setActivationState(DISABLE_DEACTIVATION);
  body_->setUserIndex(static_cast<int>(world::BodyKind::Robot));
  body_->setUserIndex2(robot_index);
  world_.dynamics().addRigidBody(body_.get());
}

CylinderBody::~CylinderBody() { world_.dynamics().removeRigidBody(body_.get()); }

world::RobotBody rayBody(world::RobotType type, const Eigen::Isometry3d& X_WB, double radius,
                         double height) {
  world::RobotBody body;
  body.position = X_WB.translation().head<2>();
  body.yaw = world::yawOf(X_WB);
  body.radius = radius;
  body.z_min = type == world::RobotType::Ugv ? X_WB.translation().z()
                                             : X_WB.translation().z() - 0.5 * height;
  body.z_max = body.z_min + height;
  return body;
}

}  // namespace ugvmav::robots
