#include "robots/mav.hpp"

#include <btBulletDynamicsCommon.h>
#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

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

void MavParams::validate() const {
  auto check = [](bool ok, const char* name, double value) {
    if (!ok)
      throw std::invalid_argument(fmt::format("robots.mav.{}: out of range ({})", name, value));
  };
  check(flight_altitude > 0.0 && flight_altitude < 20.0, "flight_altitude", flight_altitude);
  check(max_speed > 0.0 && max_speed < 20.0, "max_speed", max_speed);
  check(max_vertical_speed > 0.0 && max_vertical_speed < 10.0, "max_vertical_speed",
        max_vertical_speed);
  check(max_tilt > 0.0 && max_tilt < 1.2, "max_tilt", max_tilt);
  check(max_thrust_ratio > 1.0 && max_thrust_ratio < 10.0, "max_thrust_ratio", max_thrust_ratio);
  check(drag >= 0.0 && std::isfinite(drag), "drag", drag);
  check(position_gain > 0.0 && std::isfinite(position_gain), "position_gain", position_gain);
  check(velocity_gain > 0.0 && std::isfinite(velocity_gain), "velocity_gain", velocity_gain);
  check(attitude_bandwidth > 0.0 && attitude_bandwidth < 100.0, "attitude_bandwidth",
        attitude_bandwidth);
  check(thrust_noise >= 0.0 && thrust_noise < 1.0, "thrust_noise", thrust_noise);
  check(wind.allFinite(), "wind", wind.norm());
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
  const Eigen::Vector3d wanted_velocity =
      clampVelocity(params_.position_gain * (target_ - X_WB.translation()), params_.max_speed,
                    params_.max_vertical_speed);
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
