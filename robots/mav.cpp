#include "robots/mav.hpp"

#include <btBulletDynamicsCommon.h>
#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

#include "world/numeric.hpp"

namespace ugvmav::robots {
namespace {

Eigen::Vector3d toEigen(const btVector3& v) { return Eigen::Vector3d(v.x(), v.y(), v.z()); }
btVector3 toBullet(const Eigen::Vector3d& v) {
  return btVector3(static_cast<btScalar>(v.x()), static_cast<btScalar>(v.y()),
                   static_cast<btScalar>(v.z()));
}

// Limits the horizontal and vertical parts of a velocity separately.
Eigen::Vector3d clampVelocity(Eigen::Vector3d v, double horizontal, double vertical) {
  const double planar = v.head<2>().norm();
  if (planar > horizontal) v.head<2>() *= horizontal / planar;
  v.z() = std::clamp(v.z(), -vertical, vertical);
  return v;
}

}  // namespace

const world::KeyTable<MavParams>& mavKeys() {
  using K = world::KeyMaker<MavParams>;
  using world::Range;
  static const world::KeyTable<MavParams> keys = {
      K::number("max_speed", Range::open(0, 20), "m/s", "largest horizontal speed",
                [](auto& s) -> auto& { return s.max_speed; }),
      K::number("max_vertical_speed", Range::open(0, 10), "m/s", "largest vertical speed",
                [](auto& s) -> auto& { return s.max_vertical_speed; }),
      K::angle("max_tilt_deg", Range::open(0, 60), "deg", "largest tilt from level",
               [](auto& s) -> auto& { return s.max_tilt; }),
      K::number("max_thrust_ratio", Range::open(1, 10), "", "largest thrust / weight",
                [](auto& s) -> auto& { return s.max_thrust_ratio; }),
      K::number("drag", Range::atLeast(0), "N/(m/s)", "linear drag",
                [](auto& s) -> auto& { return s.drag; }),
      K::number("position_gain", Range::above(0), "1/s",
                "velocity wanted per m of position error",
                [](auto& s) -> auto& { return s.position_gain; }),
      K::number("velocity_gain", Range::above(0), "1/s",
                "acceleration wanted per m/s of velocity error",
                [](auto& s) -> auto& { return s.velocity_gain; }),
      K::number("attitude_bandwidth", Range::open(0, 100), "rad/s", "of the attitude loop",
                [](auto& s) -> auto& { return s.attitude_bandwidth; }),
      K::number("thrust_noise", Range::closedOpen(0, 1), "",
                "relative stddev of the thrust each physics step (0 = off)",
                [](auto& s) -> auto& { return s.thrust_noise; }),
      K::number("wind_x", Range::any(), "N", "constant wind force along world x",
                [](auto& s) -> auto& { return s.wind.x(); }),
      K::number("wind_y", Range::any(), "N", "constant wind force along world y",
                [](auto& s) -> auto& { return s.wind.y(); }),
      K::number("wind_z", Range::any(), "N", "constant wind force along world z (up)",
                [](auto& s) -> auto& { return s.wind.z(); }),
  };
  return keys;
}

void MavParams::validate() const {
  using world::checkRange;
  using world::Range;
  checkRange("robots.mav.flight_altitude", flight_altitude, Range::open(0, 20));
  world::checkKeyRanges(mavKeys(), *this, "robots.mav");
}

MavBody::MavBody(world::World& world, const MavParams& params, const Eigen::Vector2d& position,
                 double yaw, int robot_index, world::Rng rng)
    : world_(world),
      params_((params.validate(), params)),
      robot_index_(robot_index),
      rng_(rng),
      rigid_(world, dimensions().radius, dimensions().height, dimensions().mass, 0.5, position, yaw,
             robot_index),
      body_(rigid_.body()),
      inertia_(rigid_.inertia()) {
  target_ = Eigen::Vector3d(position.x(), position.y(), 0.5 * dimensions().height);
  target_yaw_ = yaw;
}

void MavBody::setTarget(const Eigen::Vector3d& position, double yaw) {
  target_ = position;
  target_yaw_ = yaw;
}

void MavBody::stop() {
  // Stop where it is: hover at the current position (the controller brakes to it).
  target_ = pose().translation();
}

void MavBody::place(const Eigen::Isometry3d& pose) {
  const double yaw = world::yawOf(pose);
  btTransform transform;
  transform.setOrigin(toBullet(pose.translation()));
  transform.setRotation(btQuaternion(btVector3(0, 0, 1), static_cast<btScalar>(yaw)));
  body_->setWorldTransform(transform);
  if (body_->getMotionState() != nullptr) body_->getMotionState()->setWorldTransform(transform);
  body_->setLinearVelocity(btVector3(0, 0, 0));
  body_->setAngularVelocity(btVector3(0, 0, 0));
  target_ = pose.translation();
  target_yaw_ = yaw;
}

Eigen::Isometry3d MavBody::pose() const {
  const btTransform& transform = body_->getWorldTransform();
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  const btQuaternion q = transform.getRotation();
  pose.linear() = Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()).toRotationMatrix();
  pose.translation() = toEigen(transform.getOrigin());
  return pose;
}

Eigen::Vector3d MavBody::velocity() const { return toEigen(body_->getLinearVelocity()); }

void MavBody::applyControl(double /*dt*/) {
  const Eigen::Vector3d velocity = this->velocity();
  // Linear drag and wind act whether or not the rotors turn.
  body_->applyCentralForce(toBullet(-params_.drag * velocity + params_.wind));
  const double gravity = world_.params().gravity;
  const Eigen::Isometry3d X_WB = pose();
  const Eigen::Matrix3d R = X_WB.linear();
  // Position -> velocity -> acceleration; the thrust vector also carries weight and drag.
  Eigen::Vector3d wanted_velocity =
      clampVelocity(params_.position_gain * (target_ - X_WB.translation()), params_.max_speed,
                    params_.max_vertical_speed);
  held_back_ = false;
  if (!limits_.empty()) {
    const Eigen::Vector2d wanted = wanted_velocity.head<2>();
    const Eigen::Vector2d safe = applyVelocityLimits(wanted, limits_);
    held_back_ = wanted.norm() > 0.1 && safe.dot(wanted) < 0.5 * wanted.squaredNorm();
    wanted_velocity.head<2>() = safe;
  }
  const Eigen::Vector3d wanted_acceleration = params_.velocity_gain * (wanted_velocity - velocity);
  Eigen::Vector3d thrust =
      dimensions().mass * (wanted_acceleration + Eigen::Vector3d(0, 0, gravity)) +
      params_.drag * velocity;
  thrust.z() = std::max(thrust.z(), 0.1 * dimensions().mass * gravity);
  // Attitude wanted: body z along the thrust, tilted at most max_tilt; heading target_yaw.
  Eigen::Vector3d z_wanted = thrust.normalized();
  const double tilt = std::acos(std::clamp(z_wanted.z(), -1.0, 1.0));
  if (tilt > params_.max_tilt) {
    const Eigen::Vector2d planar = z_wanted.head<2>().normalized() * std::sin(params_.max_tilt);
    z_wanted = Eigen::Vector3d(planar.x(), planar.y(), std::cos(params_.max_tilt));
  }
  const Eigen::Vector3d heading(std::cos(target_yaw_), std::sin(target_yaw_), 0.0);
  const Eigen::Vector3d y_wanted = z_wanted.cross(heading).normalized();
  Eigen::Matrix3d R_wanted;
  R_wanted.col(0) = y_wanted.cross(z_wanted);
  R_wanted.col(1) = y_wanted;
  R_wanted.col(2) = z_wanted;
  // Geometric attitude control (Lee, Leok, McClamroch 2010) in the body frame.
  const Eigen::Matrix3d error_matrix = 0.5 * (R_wanted.transpose() * R - R.transpose() * R_wanted);
  const Eigen::Vector3d rotation_error(error_matrix(2, 1), error_matrix(0, 2), error_matrix(1, 0));
  const Eigen::Vector3d body_rate = R.transpose() * toEigen(body_->getAngularVelocity());
  const double w = params_.attitude_bandwidth;
  const Eigen::Vector3d torque_body =
      inertia_.cwiseProduct(-w * w * rotation_error - 2.0 * 0.9 * w * body_rate);
  double magnitude =
      std::clamp(thrust.dot(R.col(2)), 0.0, params_.max_thrust_ratio * dimensions().mass * gravity);
  if (params_.thrust_noise > 0.0) magnitude *= 1.0 + rng_.gaussian(0.0, params_.thrust_noise);
  body_->applyCentralForce(toBullet(magnitude * R.col(2)));
  body_->applyTorque(toBullet(R * torque_body));
}

}  // namespace ugvmav::robots
