#include "robots/ugv.hpp"

#include <btBulletDynamicsCommon.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ugvmav::robots {
namespace {

double towards(double current, double target, double step) {
  return current + std::clamp(target - current, -step, step);
}

}  // namespace

const world::KeyTable<UgvParams>& ugvKeys() {
  using K = world::KeyMaker<UgvParams>;
  using world::Range;
  static const world::KeyTable<UgvParams> keys = {
      K::number("max_speed", Range::open(0, 10), "m/s", "largest forward speed",
                [](auto& s) -> auto& { return s.max_speed; }),
      K::angle("max_turn_rate_deg", Range::open(0, 1000), "deg/s", "largest turn rate",
               [](auto& s) -> auto& { return s.max_turn_rate; }),
      K::number("max_acceleration", Range::above(0), "m/s^2", "largest forward acceleration",
                [](auto& s) -> auto& { return s.max_acceleration; }),
      K::angle("max_angular_acceleration_deg", Range::above(0), "deg/s^2",
               "largest angular acceleration",
               [](auto& s) -> auto& { return s.max_angular_acceleration; }),
  };
  return keys;
}

void UgvParams::validate() const {
  world::checkKeyRanges(ugvKeys(), *this, "robots.ugv");
}

UgvBody::UgvBody(world::World& world, const UgvParams& params, const Eigen::Vector2d& position,
                 double yaw, int robot_index)
    : params_((params.validate(), params)),
      robot_index_(robot_index),
      // The drive sets the velocity: floor friction would only fight it.
      rigid_(world, dimensions().radius, dimensions().height, dimensions().mass, 0.0, position, yaw,
             robot_index),
      body_(rigid_.body()) {
  body_->setAngularFactor(btVector3(0, 0, 1));  // a differential drive does not tip over
}

void UgvBody::command(double speed, double turn_rate) {
  desired_speed_ = std::clamp(speed, -params_.max_speed, params_.max_speed);
  desired_turn_rate_ = std::clamp(turn_rate, -params_.max_turn_rate, params_.max_turn_rate);
}

void UgvBody::stop() {
  desired_speed_ = desired_turn_rate_ = speed_ = turn_rate_ = 0.0;
  body_->setLinearVelocity(btVector3(0, 0, body_->getLinearVelocity().z()));
  body_->setAngularVelocity(btVector3(0, 0, 0));
}

void UgvBody::place(const Eigen::Vector2d& position, double yaw) {
  stop();
  btTransform transform = body_->getWorldTransform();
  transform.setOrigin(btVector3(static_cast<btScalar>(position.x()),
                                static_cast<btScalar>(position.y()), transform.getOrigin().z()));
  transform.setRotation(btQuaternion(btVector3(0, 0, 1), static_cast<btScalar>(yaw)));
  body_->setWorldTransform(transform);
  if (body_->getMotionState() != nullptr) body_->getMotionState()->setWorldTransform(transform);
  body_->setLinearVelocity(btVector3(0, 0, 0));
}

void UgvBody::applyControl(double dt) {
  speed_ = towards(speed_, desired_speed_, params_.max_acceleration * dt);
  turn_rate_ = towards(turn_rate_, desired_turn_rate_, params_.max_angular_acceleration * dt);
  const double heading = yaw();
  const btScalar vertical = body_->getLinearVelocity().z();
  body_->setLinearVelocity(btVector3(static_cast<btScalar>(speed_ * std::cos(heading)),
                                     static_cast<btScalar>(speed_ * std::sin(heading)), vertical));
  body_->setAngularVelocity(btVector3(0, 0, static_cast<btScalar>(turn_rate_)));
}

Eigen::Isometry3d UgvBody::pose() const {
  const btVector3 origin = body_->getWorldTransform().getOrigin();
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translate(Eigen::Vector3d(origin.x(), origin.y(), origin.z() - 0.5 * dimensions().height));
  pose.rotate(Eigen::AngleAxisd(yaw(), Eigen::Vector3d::UnitZ()));
  return pose;
}

Eigen::Vector2d UgvBody::position() const {
  const btVector3 origin = body_->getWorldTransform().getOrigin();
  return Eigen::Vector2d(origin.x(), origin.y());
}

double UgvBody::yaw() const {
  btScalar yaw_angle, pitch, roll;
  body_->getWorldTransform().getBasis().getEulerZYX(yaw_angle, pitch, roll);
  return yaw_angle;
}

std::vector<Contact> robotContacts(world::World& world) {
  std::vector<Contact> contacts;
  btDispatcher* dispatcher = world.dynamics().getDispatcher();
  for (int m = 0; m < dispatcher->getNumManifolds(); ++m) {
    const btPersistentManifold* manifold = dispatcher->getManifoldByIndexInternal(m);
    bool touching = false;
    for (int c = 0; c < manifold->getNumContacts(); ++c) {
      if (manifold->getContactPoint(c).getDistance() < 0.001f) touching = true;
    }
    if (!touching) continue;
    const btCollisionObject* a = manifold->getBody0();
    const btCollisionObject* b = manifold->getBody1();
    const int robot_kind = static_cast<int>(world::BodyKind::Robot);
    const int floor_kind = static_cast<int>(world::BodyKind::Floor);
    for (const auto& [self, other] : {std::pair{a, b}, std::pair{b, a}}) {
      if (self->getUserIndex() != robot_kind || other->getUserIndex() == floor_kind) continue;
      Contact contact;
      contact.robot = self->getUserIndex2();
      if (other->getUserIndex() == robot_kind) {
        contact.other_robot = other->getUserIndex2();
      } else {
        contact.solid = other->getUserIndex2();
      }
      contacts.push_back(contact);
    }
  }
  return contacts;
}

}  // namespace ugvmav::robots
